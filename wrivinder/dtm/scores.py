"""What every matcher returns: a score per candidate centre, rotation and scale, either
kept whole (``ScoreMaps``) or reduced as it is computed (``ReducedScores``: the best over
rotations and scales per centre, the pooled heatmap, and the neighbourhood of any peak
recomputed on demand), so that a large tile is searched in bounded memory. A matcher that
can score any placement near a grid centre (NCC) passes that as ``rescore``, so peaks can
be refined between the grid's angles and scales. A prior region (a known rough position)
masks the candidates outside it."""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..geodesy import GeoGrid, geodesic_distance_m


@dataclass
class ScoreMaps:
    """``scores[s, r, y, x]`` rates the render centred at working-resolution continuous
    pixel (x * stride, y * stride), turned by ``rotations_deg[r]``, scaled by
    ``scale_factors[s]``; -inf where no placement is possible."""

    scores: np.ndarray  # (S, R, H, W) float32
    stride: float  # working pixels per grid cell
    rotations_deg: np.ndarray  # (R,)
    scale_factors: np.ndarray  # (S,)
    rescore: Callable | None = None  # (rotation_deg, factor, y, x, radius) -> (score, y, x), or None

    def centre_of(self, x, y) -> np.ndarray:
        return np.array([x * self.stride, y * self.stride], float)

    @property
    def shape(self) -> tuple:
        return self.scores.shape

    def best_and_arg(self) -> tuple[np.ndarray, np.ndarray]:
        """(H, W) best score over scales and rotations, and its flat (scale, rotation) index."""
        sc = self.scores
        return sc.max(axis=(0, 1)), sc.reshape(-1, *sc.shape[2:]).argmax(0)

    def map_maxima(self) -> np.ndarray:
        """(S, R, 3): each (scale, rotation) map's best (score, y, x)."""
        S, R, _, W = self.scores.shape
        flat = self.scores.reshape(S, R, -1)
        arg = flat.argmax(-1)
        return np.stack([flat.max(-1), arg // W, arg % W], -1)

    def neighbourhood(self, s: int, r: int, y: int, x: int) -> np.ndarray:
        """(3, 3, 3, 3) scores at (s, r, y, x) +- 1 each (rotations wrap; NaN off the grid)."""
        S, R, H, W = self.scores.shape
        out = np.full((3, 3, 3, 3), np.nan, np.float32)
        for i, ss in enumerate(range(s - 1, s + 2)):
            if not 0 <= ss < S:
                continue
            for j, rr in enumerate(range(r - 1, r + 2)):
                for k, yy in enumerate(range(y - 1, y + 2)):
                    for m, xx in enumerate(range(x - 1, x + 2)):
                        if 0 <= yy < H and 0 <= xx < W:
                            out[i, j, k, m] = self.scores[ss, rr % R, yy, xx]
        return out


@dataclass
class ReducedScores:
    """The search reduced as it ran: memory O(H W) instead of O(S R H W)."""

    best: np.ndarray  # (H, W) best score over scales and rotations (-inf: not searched)
    arg: np.ndarray  # (H, W) flat (scale, rotation) index of the best
    heat: np.ndarray  # (S, R, h, w) pooled heatmap, made while searching
    stride: float
    rotations_deg: np.ndarray
    scale_factors: np.ndarray
    local: Callable[[int, int, int, int], np.ndarray]  # (s, r, y, x) -> its (3, 3, 3, 3) neighbourhood
    maxima: np.ndarray  # (S, R, 3) each map's best (score, y, x), kept while searching
    rescore: Callable | None = None  # as ScoreMaps.rescore

    def map_maxima(self) -> np.ndarray:
        return self.maxima

    def centre_of(self, x, y) -> np.ndarray:
        return np.array([x * self.stride, y * self.stride], float)

    @property
    def shape(self) -> tuple:
        return (len(self.scale_factors), len(self.rotations_deg)) + self.best.shape

    def best_and_arg(self) -> tuple[np.ndarray, np.ndarray]:
        return self.best, self.arg

    def neighbourhood(self, s: int, r: int, y: int, x: int) -> np.ndarray:
        return self.local(s, r, y, x)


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
