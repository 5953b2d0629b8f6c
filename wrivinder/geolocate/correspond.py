"""Model <-> world correspondences through the placed zenith render.

A covered zenith pixel is a point on the model's ground plane (the zenith frame maps it
back exactly); the placement puts it on a satellite pixel, whose CRS coordinates go to
WGS84 and then into a local metric frame (x east, y north, z up) centred on the
placement. The satellite gives no height, so these ground points get local z = 0: the
vertical comes from the zenith frame, and the ground plane is the local z = 0 plane.

SfM points take their world coordinates from their nearest rendered splat (the paper's
"each SfM point inherits geographic coordinates from its nearest 3DGS neighbour"): an
SfM point of the ground band finds the closest splat mean that the zenith render drew
(same ground band) within ``nearest_splat_px`` zenith pixels in 3-D; that splat's zenith
pixel, when covered, gives x, y through the placement, and its height above the ground
plane, scaled to metres by the placement, gives z. The SfM points bring real, slightly
non-planar structure (and errors of their own, which the RANSAC may reject).
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..geodesy import GeoGrid, LocalFrame
from ..placement import Placement
from ..zenith.frame import ZenithFrame


@dataclass
class Correspondences:
    model: np.ndarray  # (N, 3) model frame
    local: np.ndarray  # (N, 3) local metric frame
    zenith_px: np.ndarray  # (N, 2) the zenith pixel each came through
    kind: np.ndarray  # (N,) "ground" | "sfm"

    def __len__(self) -> int:
        return len(self.model)

    def count(self, kind: str) -> int:
        return int((self.kind == kind).sum())

    @classmethod
    def join(cls, *parts: "Correspondences") -> "Correspondences":
        return cls(*(np.concatenate([getattr(p, f) for p in parts]) for f in ("model", "local", "zenith_px", "kind")))

    @classmethod
    def empty(cls) -> "Correspondences":
        return cls(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 2)), np.zeros(0, dtype="<U6"))


def placement_frame(placement: Placement, grid: GeoGrid, ground_altitude_m: float = 0.0) -> LocalFrame:
    """The local metric frame centred on the placed render's centre, z = 0 at the ground."""
    lon, lat = grid.pixel_to_lonlat([placement.centre_px[0]], [placement.centre_px[1]])
    return LocalFrame(float(lat[0]), float(lon[0]), float(ground_altitude_m))


def satellite_to_local(sat_px, grid: GeoGrid, frame: LocalFrame, height_m=0.0) -> np.ndarray:
    """(N, 2) satellite pixels (continuous col, row) -> (N, 3) local xyz, z = ``height_m``."""
    sat_px = np.atleast_2d(np.asarray(sat_px, float))
    lon, lat = grid.pixel_to_lonlat(sat_px[:, 0], sat_px[:, 1])
    return frame.from_wgs84(lat, lon, frame.alt0 + np.broadcast_to(np.asarray(height_m, float), lat.shape))


def metres_per_model_unit(placement: Placement, grid: GeoGrid, zenith: ZenithFrame) -> float:
    """The placement's metric scale: satellite px per zenith px x ground metres per satellite px
    (at the placement, on the ellipsoid) / model units per zenith px."""
    gsd = np.mean(grid.ground_sampling_distance_m(*placement.centre_px))
    return float(placement.scale * gsd / zenith.units_per_pixel)


def covered_grid(alpha: np.ndarray, threshold: float, step: float, max_points: int, seed: int = 0) -> np.ndarray:
    """(N, 2) continuous zenith pixels on a regular grid (spacing ``step``) where alpha > threshold;
    thinned at random (seeded) to ``max_points``."""
    h, w = alpha.shape
    step = max(float(step), 1.0)
    cols = np.arange(step / 2, w, step)
    rows = np.arange(step / 2, h, step)
    c, r = np.meshgrid(cols, rows)
    px = np.column_stack([c.ravel(), r.ravel()])
    ok = alpha[np.minimum(px[:, 1].astype(int), h - 1), np.minimum(px[:, 0].astype(int), w - 1)] > threshold
    px = px[ok]
    if len(px) > max_points:
        keep = np.sort(np.random.default_rng(seed).choice(len(px), max_points, replace=False))
        px = px[keep]
    return px


def ground_correspondences(zenith: ZenithFrame, placement: Placement, alpha: np.ndarray, grid: GeoGrid,
                           frame: LocalFrame, threshold: float, step: float, max_points: int,
                           seed: int = 0) -> Correspondences:
    """Covered zenith pixels: model points on the ground plane <-> local points at z = 0."""
    px = covered_grid(alpha, threshold, step, max_points, seed)
    model = zenith.pixel_to_model(px, height=0.0) if len(px) else np.zeros((0, 3))
    local = satellite_to_local(placement.zenith_to_satellite(px), grid, frame) if len(px) else np.zeros((0, 3))
    return Correspondences(model, local, px, np.full(len(px), "ground"))


def sfm_correspondences(points: np.ndarray, splat_means: np.ndarray, zenith: ZenithFrame, placement: Placement,
                        alpha: np.ndarray, grid: GeoGrid, frame: LocalFrame, band_units: float, threshold: float,
                        nearest_px: float, max_points: int, seed: int = 0) -> Correspondences:
    """SfM points of the ground band <-> the world position of their nearest rendered splat."""
    points = np.asarray(points, float).reshape(-1, 3)
    means = np.asarray(splat_means, float).reshape(-1, 3)
    if len(points) == 0 or len(means) == 0:
        return Correspondences.empty()
    splat_pix = zenith.model_to_pixel(means)
    rendered = np.abs(splat_pix[:, 2]) < band_units  # what the zenith stage drew
    means, splat_pix = means[rendered], splat_pix[rendered]
    point_pix = zenith.model_to_pixel(points)
    points = points[np.abs(point_pix[:, 2]) < band_units]
    if len(points) == 0 or len(means) == 0:
        return Correspondences.empty()
    dist, idx = cKDTree(means).query(points, distance_upper_bound=nearest_px * zenith.units_per_pixel)
    found = np.isfinite(dist)
    points, pix = points[found], splat_pix[idx[found]]
    h, w = alpha.shape
    inside = (pix[:, 0] >= 0) & (pix[:, 0] < w) & (pix[:, 1] >= 0) & (pix[:, 1] < h)
    points, pix = points[inside], pix[inside]
    covered = alpha[pix[:, 1].astype(int), pix[:, 0].astype(int)] > threshold
    points, pix = points[covered], pix[covered]
    if len(points) > max_points:
        keep = np.sort(np.random.default_rng(seed + 1).choice(len(points), max_points, replace=False))
        points, pix = points[keep], pix[keep]
    if len(points) == 0:
        return Correspondences.empty()
    height_m = pix[:, 2] * metres_per_model_unit(placement, grid, zenith)
    local = satellite_to_local(placement.zenith_to_satellite(pix[:, :2]), grid, frame, height_m)
    return Correspondences(points, local, pix[:, :2], np.full(len(points), "sfm"))
