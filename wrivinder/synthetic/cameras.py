"""Ground camera placements (Image Density arcs, Reconstructed Area walks) and pinhole rays.

Poses follow COLMAP: x right, y down, z forward; x_cam = R (X - C)."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PinholeCamera:
    width: int
    height: int
    focal_px: float

    def rays(self, R: np.ndarray, C: np.ndarray, supersample: int = 1):
        """Unit world directions through pixel sub-samples (row-major), and the angular pixel size."""
        n = supersample
        offs = (np.arange(n) + 0.5) / n
        us = (np.arange(self.width)[:, None] + offs[None]).ravel()
        vs = (np.arange(self.height)[:, None] + offs[None]).ravel()
        uu, vv = np.meshgrid(us, vs)
        d_cam = np.stack([(uu - self.width / 2) / self.focal_px, (vv - self.height / 2) / self.focal_px,
                          np.ones_like(uu)], -1).reshape(-1, 3)
        d = d_cam @ R  # R^T d_cam for each row
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        origins = np.broadcast_to(C, d.shape)
        return np.ascontiguousarray(origins), d, 1.0 / (self.focal_px * n)


def look_at(C, target) -> np.ndarray:
    forward = np.asarray(target, float) - C
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    return np.stack([right, down, forward])


@dataclass(frozen=True)
class Pose:
    name: str
    R: np.ndarray
    C: np.ndarray


def image_density_poses(plan, n: int, rng: np.random.Generator, radii=(5.0, 7.5, 10.0, 13.0),
                        spread_deg=75.0) -> list[Pose]:
    """Arcs in front of the main entrance, neighbouring views a few degrees apart, aimed at
    the door with jitter and tilted down to see the plaza."""
    E, normal = plan.entrance_xy, plan.entrance_normal
    tangent = np.array([-normal[1], normal[0]])
    per_ring = np.diff(np.round(np.linspace(0, n, len(radii) + 1)).astype(int))
    poses = []
    for ring, (r, k) in enumerate(zip(radii, per_ring)):
        angles = np.radians(np.linspace(-spread_deg, spread_deg, k))
        if ring % 2:
            angles = angles[::-1]  # walk the arcs back and forth like a person would
        for a in angles:
            xy = E + r * (np.cos(a) * normal + np.sin(a) * tangent) + rng.normal(0, 0.25, 2)
            C = np.array([xy[0], xy[1], rng.uniform(1.4, 1.9)])
            aim = E + tangent * rng.normal(0, 2.0) + normal * rng.uniform(0, 1.5)
            target = np.array([aim[0], aim[1], rng.uniform(0.2, 1.4)])
            poses.append(Pose(f"IMG_{len(poses) + 1:04d}.jpg", look_at(C, target), C))
    return poses


def _resample_closed(path: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    closed = np.vstack([path, path[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = np.linspace(0, cum[-1], n, endpoint=False)
    pts = np.stack([np.interp(s, cum, closed[:, i]) for i in range(2)], -1)
    ahead = np.stack([np.interp((s + 1.0) % cum[-1], cum, closed[:, i]) for i in range(2)], -1)
    heading = ahead - pts
    return pts, heading / np.linalg.norm(heading, axis=1, keepdims=True)


def reconstructed_area_poses(plan, n: int, rng: np.random.Generator, inward_deg=55.0) -> list[Pose]:
    """A walk around the central block on the sidewalk, looking diagonally ahead into the block."""
    pts, heading = _resample_closed(plan.loop_path, n)
    poses = []
    for i, (p, h) in enumerate(zip(pts, heading)):
        a = np.radians(inward_deg + rng.normal(0, 6))
        left = np.array([-h[1], h[0]])
        view = np.cos(a) * h + np.sin(a) * left
        C = np.array([p[0] + rng.normal(0, 0.15), p[1] + rng.normal(0, 0.15), rng.uniform(1.4, 1.9)])
        target = np.array([C[0] + 10 * view[0], C[1] + 10 * view[1], rng.uniform(0.0, 1.5)])
        poses.append(Pose(f"walk_{i + 1:04d}.jpg", look_at(C, target), C))
    return poses
