"""The zenith camera: an orthographic view straight down the vertical, and the exact map
between zenith pixels and the model frame (and back)."""

from dataclasses import dataclass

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


def make_frame(up, ground_offset, ground_points, centres, units_per_pixel, radius_pct=98.0, margin=1.1) -> ZenithFrame:
    """Frame over the ground points and cameras; extent from the ``radius_pct`` radius."""
    up = up / np.linalg.norm(up)
    pts = np.vstack([ground_points, centres])
    flat = pts - np.outer(pts @ up, up)
    centroid = flat.mean(0) + ground_offset * up
    rel = flat - flat.mean(0)
    values, vectors = np.linalg.eigh(np.cov(rel.T))
    x = vectors[:, -1] - (vectors[:, -1] @ up) * up
    x /= np.linalg.norm(x)
    y = np.cross(up, x)
    radius = float(np.percentile(np.linalg.norm(rel, axis=1), radius_pct)) * margin
    size = int(np.ceil(2 * radius / units_per_pixel))
    return ZenithFrame(np.stack([x, y, up]), centroid, units_per_pixel, size, size)


def near_cameras(points, centres, up, radius: float) -> np.ndarray:
    """(N,) bool: points within ``radius`` (model units, in plan) of the nearest camera. Far
    facades and ground seen down a street would otherwise stretch the frame far past where
    the photos see the ground well."""
    up = up / np.linalg.norm(up)

    def plan(x):
        return x - np.outer(x @ up, up)

    dist, _ = cKDTree(plan(np.asarray(centres, float))).query(plan(np.asarray(points, float)))
    return dist < radius
