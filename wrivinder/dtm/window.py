"""The search window (the whole tile, or a prior region around a known rough position) and
the heatmap kept on disk (max-pooled onto a coarse satellite-pixel grid)."""

import numpy as np

from ..geodesy import GeoGrid, geodesic_distance_m
from .scores import ScoreMaps


def prior_mask(shape, stride: float, grid: GeoGrid, work_per_sat: float, prior: dict | None):
    """(H, W) bool: the candidate centres inside ``prior`` ({lat, lon, radius_m}); None
    without a prior (every centre is searched)."""
    if prior is None:
        return None
    H, W = shape
    cols = np.arange(W) * stride / work_per_sat
    rows = np.arange(H) * stride / work_per_sat
    cc, rr = np.meshgrid(cols, rows)
    lon, lat = grid.pixel_to_lonlat(cc.ravel(), rr.ravel())
    inside = geodesic_distance_m(lat, lon, prior["lat"], prior["lon"]).reshape(H, W) <= prior["radius_m"]
    if not inside.any():
        raise ValueError(f"the prior region ({prior['lat']}, {prior['lon']}, {prior['radius_m']} m) "
                         "does not overlap the satellite tile")
    return inside


def apply_prior(maps: ScoreMaps, grid: GeoGrid, work_per_sat: float, prior: dict | None) -> int:
    """Candidates outside ``prior`` ({lat, lon, radius_m}) score -inf; returns how many remain."""
    inside = prior_mask(maps.shape[2:], maps.stride, grid, work_per_sat, prior)
    if inside is None:
        return int(np.isfinite(maps.scores[0, 0]).sum())
    maps.scores[:, :, ~inside] = -np.inf
    return int(inside.sum())


class Pooler:
    """Max-pools score maps of one grid onto a coarse satellite-pixel grid: cell (y, x)
    holds the best score of the centres inside satellite pixels [x*stride, (x+1)*stride) x
    [y*stride, (y+1)*stride); cells no candidate centre falls in stay -inf."""

    def __init__(self, map_shape, map_stride: float, work_per_sat: float, sat_shape, stride_px: int):
        H, W = map_shape
        self.out_shape = (-(-sat_shape[0] // stride_px), -(-sat_shape[1] // stride_px))
        out_h, out_w = self.out_shape
        cell_x = np.minimum((np.arange(W) * map_stride / work_per_sat // stride_px).astype(int), out_w - 1)
        cell_y = np.minimum((np.arange(H) * map_stride / work_per_sat // stride_px).astype(int), out_h - 1)
        starts_x, starts_y = np.searchsorted(cell_x, np.arange(out_w)), np.searchsorted(cell_y, np.arange(out_h))
        self.keep_x, self.keep_y = np.flatnonzero(starts_x < W), np.flatnonzero(starts_y < H)
        self.starts_x, self.starts_y = starts_x[self.keep_x], starts_y[self.keep_y]

    def __call__(self, scores: np.ndarray) -> np.ndarray:
        """(..., H, W) -> (..., h, w) float32."""
        out = np.full(scores.shape[:-2] + self.out_shape, -np.inf, np.float32)
        cols = np.maximum.reduceat(scores, self.starts_x, axis=-1)
        both = np.maximum.reduceat(cols, self.starts_y, axis=-2)
        out[..., self.keep_y[:, None], self.keep_x[None, :]] = both
        return out


def pooled_heatmap(maps, work_per_sat: float, sat_shape, stride_px: int) -> np.ndarray:
    """(S, R, ceil(H/stride), ceil(W/stride)) float32 heatmap of ``maps`` (kept whole, or
    the one a reduced search pooled as it ran)."""
    if isinstance(maps, ScoreMaps):
        return Pooler(maps.shape[2:], maps.stride, work_per_sat, sat_shape, stride_px)(maps.scores)
    return maps.heat
