"""wrivinder: geolocate ground photos on a geo-registered satellite tile, zero-shot.

The library knows nothing of Snakemake: every stage is a function of (settings, input
paths, output paths) that the thin scripts in ``workflow_scripts/`` call.

cv2 is imported here, before anything can import pycolmap: the other order breaks cv2's PNG
writes. Importing any part of the package sets the order once for every caller.
"""

import cv2  # noqa: F401

__version__ = "0.1.0"
