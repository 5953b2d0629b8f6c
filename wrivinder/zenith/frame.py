"""The zenith camera: an orthographic view straight down the vertical, and the exact map
between zenith pixels and the model frame (and back)."""

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial import cKDTree


@dataclass
class ZenithFrame:
    """x = largest-variance ground axis, y = up x x, z = up; pixels: column along x, row
    along -y, centre pixel at the centroid."""

    rotation: np.ndarray  # (3, 3) rows x, y, up in model coordinates
    centre: np.ndarray  # (3,) model point on the ground plane under the image centre
    units_per_pixel: float  # model units per zenith pixel
    width: int
    height: int

    def model_to_pixel(self, points) -> np.ndarray:
        """(N, 3) model points -> (N, 3): column, row (continuous, 0.5 = first pixel centre), height above ground."""
        local = (np.atleast_2d(points) - self.centre) @ self.rotation.T
        col = local[:, 0] / self.units_per_pixel + self.width / 2
        row = -local[:, 1] / self.units_per_pixel + self.height / 2
        return np.column_stack([col, row, local[:, 2]])

    def pixel_to_model(self, pixels, height=0.0) -> np.ndarray:
        """(N, 2) column, row (+ optional height above ground, model units) -> (N, 3) model points."""
        pixels = np.atleast_2d(pixels)
        h = pixels[:, 2] if pixels.shape[1] > 2 else np.full(len(pixels), height)
        local = np.column_stack([(pixels[:, 0] - self.width / 2) * self.units_per_pixel,
                                 -(pixels[:, 1] - self.height / 2) * self.units_per_pixel, h])
        return local @ self.rotation + self.centre

    def viewmat_and_K(self, eye_height: float):
        """world->camera 4x4 and the ortho intrinsics for the rasterizer (camera z looks down)."""
        cam_rot = np.array([self.rotation[0], -self.rotation[1], -self.rotation[2]])
        eye = self.centre + eye_height * self.rotation[2]
        viewmat = np.eye(4)
        viewmat[:3, :3] = cam_rot
        viewmat[:3, 3] = -cam_rot @ eye
        f = 1.0 / self.units_per_pixel
        K = np.array([[f, 0, self.width / 2], [0, f, self.height / 2], [0, 0, 1.0]])
        return viewmat, K

    def as_dict(self) -> dict:
        return {"rotation_rows_x_y_up": self.rotation, "centre_model": self.centre,
                "model_units_per_pixel": self.units_per_pixel, "width": self.width, "height": self.height}

    @classmethod
    def from_dict(cls, d) -> "ZenithFrame":
        return cls(np.asarray(d["rotation_rows_x_y_up"], float), np.asarray(d["centre_model"], float),
                   float(d["model_units_per_pixel"]), int(d["width"]), int(d["height"]))


MIN_POINTS_PER_CELL = 3  # a plan cell with fewer ground points is a stray point, not ground seen


def _seen_cells(xy: np.ndarray, cell: float) -> np.ndarray:
    """(K, 2) integer indices of the ``cell``-sided squares holding MIN_POINTS_PER_CELL of the (N, 2) ``xy``."""
    cells, counts = np.unique(np.floor(xy / cell).astype(np.int64), axis=0, return_counts=True)
    return cells[counts >= MIN_POINTS_PER_CELL]


def make_frame(up, ground_offset, ground_points, centres, units_per_pixel, cell_units, radius_pct=98.0,
               margin=1.1) -> ZenithFrame:
    """Frame over the ground the points show; extent from the ``radius_pct`` radius of the
    plan cells (``cell_units`` a side) that hold at least MIN_POINTS_PER_CELL ground points.

    Cells, not points, so that the extent follows where the ground is seen and not where it
    is most textured: an SfM model with more points on a flower bed than on the plain paving
    round it would otherwise frame the bed and cut the plaza's ends off (synth_density_04 with
    affine-adapted features: 16 m instead of 21.5 m, and a scale the search could not pin).
    The cameras' plan positions count too, as before."""
    up = up / np.linalg.norm(up)
    plan_basis = np.linalg.svd(np.eye(3) - np.outer(up, up))[0][:, :2]  # two unit vectors across up
    cells = _seen_cells(np.asarray(ground_points, float).reshape(-1, 3) @ plan_basis, cell_units)
    seen = np.vstack([(cells + 0.5) * cell_units @ plan_basis.T,
                      np.asarray(centres, float).reshape(-1, 3) @ plan_basis @ plan_basis.T])  # on the plane through 0
    centroid = seen.mean(0) + ground_offset * up
    rel = seen - seen.mean(0)
    values, vectors = np.linalg.eigh(np.cov(rel.T))
    x = vectors[:, -1] - (vectors[:, -1] @ up) * up
    x /= np.linalg.norm(x)
    y = np.cross(up, x)
    radius = float(np.percentile(np.linalg.norm(rel, axis=1), radius_pct)) * margin
    size = int(np.ceil(2 * radius / units_per_pixel))
    return ZenithFrame(np.stack([x, y, up]), centroid, units_per_pixel, size, size)


def seen_ground_mask(frame: ZenithFrame, ground_points, cell_units: float) -> np.ndarray:
    """(H, W) bool: zenith pixels in or next to a plan cell (``cell_units`` a side) holding at
    least MIN_POINTS_PER_CELL ground points. Splats elsewhere are guessed, not seen: the
    floaters and far trees a top-down render shows there matched the tile in wrong places."""
    cell_px = cell_units / frame.units_per_pixel
    shape = (int(np.ceil(frame.height / cell_px)) + 1, int(np.ceil(frame.width / cell_px)) + 1)
    col, row = _seen_cells(frame.model_to_pixel(np.asarray(ground_points, float).reshape(-1, 3))[:, :2], cell_px).T
    inside = (col >= 0) & (col < shape[1]) & (row >= 0) & (row < shape[0])
    occupied = np.zeros(shape, np.uint8)
    occupied[row[inside], col[inside]] = 1
    near = cv2.dilate(occupied, np.ones((3, 3), np.uint8)) > 0
    rows = ((np.arange(frame.height) + 0.5) / cell_px).astype(np.int64)
    cols = ((np.arange(frame.width) + 0.5) / cell_px).astype(np.int64)
    return near[np.ix_(rows, cols)]


def near_cameras(points, centres, up, radius: float) -> np.ndarray:
    """(N,) bool: points within ``radius`` (model units, in plan) of the nearest camera. Far
    facades and ground seen down a street would otherwise stretch the frame far past where
    the photos see the ground well."""
    up = up / np.linalg.norm(up)

    def plan(x):
        return x - np.outer(x @ up, up)

    dist, _ = cKDTree(plan(np.asarray(centres, float))).query(plan(np.asarray(points, float)))
    return dist < radius
