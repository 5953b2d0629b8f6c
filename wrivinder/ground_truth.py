"""Ground-truth camera positions of a scene: its cameras_gt.csv, or else the photos' EXIF GPS.

The method never uses photo GPS; evaluation may (real scenes such as Lund carry no CSV)."""

from pathlib import Path

import pandas as pd

from .exif import read_gps
from .scene import SceneLayout, list_images, load_ground_truth


def scene_ground_truth(root) -> tuple[pd.DataFrame | None, str]:
    """(image,lat,lon,alt table or None, where it came from)."""
    layout = SceneLayout(Path(root))
    names = list_images(layout.images_dir)
    if layout.ground_truth.is_file():
        return load_ground_truth(layout.ground_truth, names), "cameras_gt.csv"
    rows = [(name, *fix) for name in names if (fix := read_gps(layout.images_dir / name)) is not None]
    if len(rows) < 3:
        return None, "none"
    return pd.DataFrame(rows, columns=["image", "lat", "lon", "alt"]), "exif_gps"
