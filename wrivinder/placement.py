"""Where the zenith render lies on the satellite tile: a 2D similarity from zenith pixels
to satellite pixels, and the true one of a scene with ground truth.

Pixel coordinates are continuous raster coordinates (rasterio's convention: (0, 0) is the
top-left corner of the top-left pixel, its centre is (0.5, 0.5)); x = column, y = row.
A placement maps a zenith pixel z to ``centre + scale * R(rotation) (z - zenith_centre)``
with ``R(t) = [[cos t, -sin t], [sin t, cos t]]`` acting on (x, y) with y down, so a
positive rotation turns the render clockwise on screen.
"""

from dataclasses import dataclass

import numpy as np


def rotation_2d(degrees: float) -> np.ndarray:
    t = np.radians(degrees)
    return np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])


def wrap_degrees(angle) -> np.ndarray:
    """Angle(s) into [-180, 180)."""
    return (np.asarray(angle, float) + 180.0) % 360.0 - 180.0


@dataclass(frozen=True)
class Placement:
    """The zenith render on the tile: its centre in satellite pixels, rotation, and
    satellite pixels per zenith pixel."""

    centre_px: tuple[float, float]
    rotation_deg: float
    scale: float  # satellite pixels per zenith pixel
    zenith_size: tuple[int, int]  # width, height of the zenith render

    @property
    def zenith_centre(self) -> np.ndarray:
        return np.array(self.zenith_size, float) / 2

    def matrix(self) -> np.ndarray:
        """2x3 affine: satellite (x, y) = M @ (zx, zy, 1)."""
        A = self.scale * rotation_2d(self.rotation_deg)
        t = np.asarray(self.centre_px, float) - A @ self.zenith_centre
        return np.column_stack([A, t])

    def matrix_index(self) -> np.ndarray:
        """The same map between array indices (pixel centres at integers), as cv2.warpAffine wants."""
        M = self.matrix()
        return np.column_stack([M[:, :2], M[:, 2] + M[:, :2] @ [0.5, 0.5] - 0.5])

    def zenith_to_satellite(self, pixels) -> np.ndarray:
        pixels = np.atleast_2d(np.asarray(pixels, float))
        M = self.matrix()
        return pixels @ M[:, :2].T + M[:, 2]

    def satellite_to_zenith(self, pixels) -> np.ndarray:
        pixels = np.atleast_2d(np.asarray(pixels, float))
        A = self.scale * rotation_2d(self.rotation_deg)
        return (pixels - np.asarray(self.centre_px, float)) @ np.linalg.inv(A).T + self.zenith_centre

    def outline(self) -> np.ndarray:
        """(4, 2) satellite pixels of the render's corners (clockwise from top-left)."""
        w, h = self.zenith_size
        return self.zenith_to_satellite([[0, 0], [w, 0], [w, h], [0, h]])

    def as_dict(self) -> dict:
        return {"centre_px": [float(v) for v in self.centre_px], "rotation_deg": float(self.rotation_deg),
                "scale": float(self.scale), "zenith_size": [int(v) for v in self.zenith_size],
                "matrix_zenith_to_satellite": self.matrix().tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> "Placement":
        return cls(tuple(float(v) for v in d["centre_px"]), float(d["rotation_deg"]), float(d["scale"]),
                   tuple(int(v) for v in d["zenith_size"]))

    @classmethod
    def from_matrix(cls, M, zenith_size) -> "Placement":
        """The similarity closest to a 2x3 affine (its rotation and mean scale)."""
        M = np.asarray(M, float)
        A = M[:, :2]
        U, S, Vt = np.linalg.svd(A)
        R = U @ Vt
        if np.linalg.det(R) < 0:
            raise ValueError("the affine mirrors the render; a placement is a proper similarity")
        centre = A @ (np.array(zenith_size, float) / 2) + M[:, 2]
        return cls(tuple(centre), float(np.degrees(np.arctan2(R[1, 0], R[0, 0]))), float(S.mean()),
                   tuple(int(v) for v in zenith_size))


def fit_similarity_2d(src, dst, weights=None) -> np.ndarray:
    """Least-squares 2D similarity dst ~ s R src + t (Umeyama); returns the 2x3 matrix."""
    src, dst = np.asarray(src, float), np.asarray(dst, float)
    if len(src) < 2:
        raise ValueError(f"a 2D similarity needs 2 or more correspondences, got {len(src)}")
    w = np.ones(len(src)) if weights is None else np.asarray(weights, float)
    w = w / w.sum()
    mu_s, mu_d = w @ src, w @ dst
    s0, d0 = src - mu_s, dst - mu_d
    cov = (d0 * w[:, None]).T @ s0
    U, S, Vt = np.linalg.svd(cov)
    D = np.diag([1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    var = w @ (s0 ** 2).sum(1)
    scale = float(np.trace(np.diag(S) @ D) / var)
    return np.column_stack([scale * R, mu_d - scale * R @ mu_s])


def placement_error(estimate: Placement, truth: Placement, metres_per_sat_px: float) -> dict:
    """Centre distance (m) and rotation difference (degrees) of two placements."""
    d = np.subtract(estimate.centre_px, truth.centre_px)
    return {"centre_error_m": float(np.hypot(*d) * metres_per_sat_px),
            "rotation_error_deg": float(abs(wrap_degrees(estimate.rotation_deg - truth.rotation_deg))),
            "scale_ratio": float(estimate.scale / truth.scale)}
