"""The search window (the whole tile, or a prior region around a known rough position) and
the heatmap kept on disk (max-pooled onto a coarse satellite-pixel grid)."""

import numpy as np

from ..geodesy import GeoGrid, geodesic_distance_m
from .scores import ScoreMaps


def apply_prior(maps: ScoreMaps, grid: GeoGrid, work_per_sat: float, prior: dict | None) -> int:
    """Candidates outside ``prior`` ({lat, lon, radius_m}) score -inf; returns how many remain."""
    if prior is None:
        return int(np.isfinite(maps.scores[0, 0]).sum())
    H, W = maps.scores.shape[2:]
    cols = np.arange(W) * maps.stride / work_per_sat
    rows = np.arange(H) * maps.stride / work_per_sat
    cc, rr = np.meshgrid(cols, rows)
    lon, lat = grid.pixel_to_lonlat(cc.ravel(), rr.ravel())
    dist = geodesic_distance_m(lat, lon, prior["lat"], prior["lon"]).reshape(H, W)
    inside = dist <= prior["radius_m"]
    if not inside.any():
        raise ValueError(f"the prior region ({prior['lat']}, {prior['lon']}, {prior['radius_m']} m) "
                         "does not overlap the satellite tile")
    maps.scores[:, :, ~inside] = -np.inf
    return int(inside.sum())


def pooled_heatmap(maps: ScoreMaps, work_per_sat: float, sat_shape, stride_px: int) -> np.ndarray:
    """(S, R, ceil(H/stride), ceil(W/stride)) float32: cell (y, x) holds the best score of the
    centres inside satellite pixels [x*stride, (x+1)*stride) x [y*stride, (y+1)*stride)."""
    H, W = maps.scores.shape[2:]
    out_h, out_w = -(-sat_shape[0] // stride_px), -(-sat_shape[1] // stride_px)
    cell_x = np.minimum((np.arange(W) * maps.stride / work_per_sat // stride_px).astype(int), out_w - 1)
    cell_y = np.minimum((np.arange(H) * maps.stride / work_per_sat // stride_px).astype(int), out_h - 1)
    out = np.full(maps.scores.shape[:2] + (out_h, out_w), -np.inf, np.float32)
    starts_x = np.searchsorted(cell_x, np.arange(out_w))
    starts_y = np.searchsorted(cell_y, np.arange(out_h))
    keep_x, keep_y = starts_x < W, starts_y < H  # cells no candidate centre falls in stay -inf
    cols = np.maximum.reduceat(maps.scores, starts_x[keep_x], axis=3)
    both = np.maximum.reduceat(cols, starts_y[keep_y], axis=2)
    out[:, :, np.flatnonzero(keep_y)[:, None], np.flatnonzero(keep_x)[None, :]] = both
    return out
