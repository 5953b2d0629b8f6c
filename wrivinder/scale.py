"""Model units -> metres: the camera-height prior (default, no weights) and a user-given scale
or known distance (monocular metric depth, which needs local weights, is ``metric.depth``).

The zenith stage uses it for a provisional scale (its pixel size), the metric stage for the
footprint: it sits beside both, so neither stage imports the other."""

from dataclasses import dataclass

import numpy as np

from .handoff.scene_json import camera_height


@dataclass
class ScaleEstimate:
    metres_per_unit: float
    method: str
    spread: float  # relative (MAD / median) spread of the per-camera estimates
    inliers: int
    total: int
    notes: str = ""
    details: dict | None = None  # backend-specific (mono_depth: the per-photo scales)

    def as_dict(self) -> dict:
        out = {"metres_per_unit": self.metres_per_unit, "method": self.method, "spread": self.spread,
               "inliers": self.inliers, "total": self.total, "notes": self.notes}
        if self.details is not None:
            out["details"] = self.details
        return out


def camera_height_prior(config_m: float, scene_json=None) -> tuple[float, str]:
    """Metres the cameras stood above the ground, and where that comes from: what the scene
    says (scene.yaml or the photos' XMP, in the scene check's scene.json) before config's."""
    return camera_height(scene_json) or (config_m, "config metric.camera_height_m")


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


def _relative_residual(z, d, s):
    return np.abs(d - s * z) / (s * z)


def _photo_scale(z, d, rng, threshold, iterations):
    """RANSAC over one photo's depth pairs: a hypothesis is one pair's ratio d / z, the one
    with most pairs within ``threshold`` is refined by least squares on its inliers."""
    picks = rng.choice(len(z), size=min(iterations, len(z)), replace=False)
    best, best_count = None, -1
    for k in picks:
        count = int(np.sum(_relative_residual(z, d, d[k] / z[k]) < threshold))
        if count > best_count:
            best, best_count = d[k] / z[k], count
    s = best
    for _ in range(3):  # least squares on the inliers, then their set again
        inliers = _relative_residual(z, d, s) < threshold
        if not inliers.any():
            break
        s = float(z[inliers] @ d[inliers] / (z[inliers] @ z[inliers]))
    return s, int(np.sum(_relative_residual(z, d, s) < threshold))


def scale_from_depth_pairs(pairs, rng, threshold: float = 0.15, iterations: int = 200,
                           min_pairs: int = 20) -> ScaleEstimate:
    """Metres per model unit from (photo, SfM depth z, predicted metric depth d) triples.

    The paper's Metric Mapper: per photo, the least-squares scale s_i = sum z d / sum z^2
    (reported) refined by RANSAC over the depth pairs (d ~ s z); among the photos, the s_i
    with the lowest reconstruction error over all pairs of all photos (median |log(d / s z)|)
    is the global scale. Pure numpy: the depths can come from any model."""
    photos, zs, ds = [], [], []
    for name, z, d in pairs:
        z, d = np.asarray(z, float), np.asarray(d, float)
        ok = np.isfinite(z) & np.isfinite(d) & (z > 0) & (d > 0)
        z, d = z[ok], d[ok]
        if len(z) < min_pairs:
            continue
        s, inliers = _photo_scale(z, d, rng, threshold, iterations)
        photos.append({"image": name, "scale": s, "least_squares_scale": float(z @ d / (z @ z)),
                       "inliers": inliers, "pairs": len(z)})
        zs.append(z)
        ds.append(d)
    if not photos:
        raise ValueError(f"no photo has {min_pairs} SfM points with a valid predicted depth; "
                         "cannot use the monocular-depth scale")
    z, d = np.concatenate(zs), np.concatenate(ds)
    for photo in photos:
        photo["error"] = float(np.median(np.abs(np.log(d / (photo["scale"] * z)))))
    chosen = min(photos, key=lambda p: p["error"])
    s = chosen["scale"]
    scales = np.array([p["scale"] for p in photos])
    med = float(np.median(scales))
    spread = float(np.median(np.abs(scales - med)) / med)
    inliers = int(np.sum(_relative_residual(z, d, s) < threshold))
    return ScaleEstimate(s, "mono_depth", spread, inliers, len(z),
                         f"scale of photo {chosen['image']} (lowest median |log(d / s z)| = {chosen['error']:.3g} "
                         f"over {len(z)} depth pairs of {len(photos)} photos)",
                         {"chosen_image": chosen["image"], "error": chosen["error"], "threshold": threshold,
                          "photos": photos})
