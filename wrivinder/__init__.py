"""wrivinder: geolocate ground photos on a geo-registered satellite tile, zero-shot.

The library knows nothing of Snakemake: every stage is a function of (settings, input
paths, output paths) that the thin scripts in ``workflow_scripts/`` call.
"""

__version__ = "0.1.0"
