"""The placed zenith render as a GeoTIFF on the satellite tile's CRS and pixel grid, so
that GIS tools (QGIS, GDAL) show it over the tile where the placement put it."""

import cv2
import numpy as np
import rasterio
from rasterio.enums import ColorInterp
from rasterio.windows import Window
from rasterio.windows import transform as window_transform

from ..geodesy import GeoGrid
from ..io import atomic_path
from ..placement import Placement


def placed_window(placement: Placement, grid: GeoGrid) -> Window | None:
    """The tile pixels the placed render covers (its outline's box, clipped to the tile)."""
    outline = placement.outline()
    col0, row0 = np.floor(outline.min(axis=0)).astype(int)
    col1, row1 = np.ceil(outline.max(axis=0)).astype(int)
    col0, row0 = max(col0, 0), max(row0, 0)
    col1, row1 = min(col1, grid.width), min(row1, grid.height)
    if col1 <= col0 or row1 <= row0:
        return None
    return Window(col0, row0, col1 - col0, row1 - row0)


def render_on_tile_grid(rgba: np.ndarray, placement: Placement, window: Window) -> np.ndarray:
    """(h, w, 4) uint8: the render resampled into the window's tile pixels; colour is warped
    premultiplied by alpha, so the edges of the covered ground do not darken."""
    M = placement.matrix_index()
    M = np.column_stack([M[:, :2], M[:, 2] - [window.col_off, window.row_off]])
    alpha = rgba[..., 3:].astype(np.float32) / 255
    premultiplied = np.concatenate([rgba[..., :3].astype(np.float32) * alpha, alpha], axis=2)
    size = (int(window.width), int(window.height))
    warped = cv2.warpAffine(premultiplied, M, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
    a = warped[..., 3:]
    rgb = np.where(a > 1e-3, warped[..., :3] / np.maximum(a, 1e-3), 0)
    return np.concatenate([np.clip(rgb, 0, 255), np.clip(a * 255, 0, 255)], axis=2).round().astype(np.uint8)


def write_zenith_geotiff(rgba: np.ndarray, placement: Placement, grid: GeoGrid, path) -> dict:
    """Write the placed render as an RGBA GeoTIFF (alpha 0 off the covered ground); return
    what ``geolocate.json`` records of it."""
    window = placed_window(placement, grid)
    if window is None:
        raise ValueError("the placed render lies off the tile")
    pixels = render_on_tile_grid(rgba, placement, window)
    profile = {"driver": "GTiff", "width": int(window.width), "height": int(window.height), "count": 4,
               "dtype": "uint8", "crs": grid.crs, "transform": window_transform(window, grid.transform),
               "photometric": "RGB", "alpha": "YES", "compress": "deflate", "tiled": True}
    with atomic_path(path) as tmp:
        with rasterio.open(tmp, "w", **profile) as ds:
            ds.write(np.moveaxis(pixels, -1, 0))
            ds.colorinterp = [ColorInterp.red, ColorInterp.green, ColorInterp.blue, ColorInterp.alpha]
    return {"crs": grid.crs.to_string(), "window_px": [int(window.col_off), int(window.row_off), int(window.width),
                                                       int(window.height)],
            "covered_fraction": float((pixels[..., 3] > 127).mean())}
