"""Model units -> metres. Backends: the camera-height prior (default, no weights), a
user-given scale or known distance, and monocular metric depth (only with local weights)."""

from dataclasses import dataclass

import numpy as np


@dataclass
class ScaleEstimate:
    metres_per_unit: float
    method: str
    spread: float  # relative (MAD / median) spread of the per-camera estimates
    inliers: int
    total: int
    notes: str = ""

    def as_dict(self) -> dict:
        return {"metres_per_unit": self.metres_per_unit, "method": self.method, "spread": self.spread,
                "inliers": self.inliers, "total": self.total, "notes": self.notes}


def scale_from_camera_heights(heights_units, prior_m: float, tolerance: float = 0.25) -> ScaleEstimate:
    """Photos are taken about ``prior_m`` above the ground: scale = prior / robust camera height.

    Cameras whose height is more than ``tolerance`` off the median (a person on steps, a
    bad pose) are left out of the final mean."""
    h = np.asarray(heights_units, float)
    h = h[np.isfinite(h) & (h > 0)]
    if len(h) < 3:
        raise ValueError(f"only {len(h)} cameras stand above the ground plane; cannot use the camera-height prior")
    med = float(np.median(h))
    inliers = np.abs(h / med - 1) <= tolerance
    height = float(np.mean(h[inliers]))
    spread = float(np.median(np.abs(h - med)) / med)
    return ScaleEstimate(prior_m / height, "camera_height_prior", spread, int(inliers.sum()), len(h),
                         f"prior {prior_m} m above ground; median camera height {med:.4g} model units")


def scale_from_known(metres_per_unit: float | None = None, distance_m: float | None = None,
                     distance_units: float | None = None) -> ScaleEstimate:
    """A scale the user knows: directly, or a distance known both in metres and model units."""
    if metres_per_unit is None:
        if not (distance_m and distance_units):
            raise ValueError("a known scale needs metres_per_unit, or distance_m with distance_units")
        metres_per_unit = distance_m / distance_units
    return ScaleEstimate(float(metres_per_unit), "known", 0.0, 1, 1, "given in config")
