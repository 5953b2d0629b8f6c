"""The model -> world similarity from the correspondences, and every registered camera in WGS84.

The similarity is a robust 3-D fit (LO-RANSAC over 3-point samples, Umeyama refinement:
``world2model.robust_similarity``) from model points to the local metric frame. The ground
correspondences are coplanar (model: the zenith ground plane; local: z = 0), and COLMAP's
estimator refuses exactly coplanar sets (its check is on the whole set, not only on the
samples). The vertical is known, though: it is the zenith frame's up, and the placement
gives the metric scale. So every ground correspondence gets a twin ``lift_m`` metres above
it (model: + lift_m / metres_per_unit along up; local: z = lift_m). The twins state only
what the zenith frame already says, so the problem is well-posed without changing its
answer; the ground points still fix the in-plane rotation, the translation and the scale.
The fit must keep the zenith vertical as local up (``max_up_error_deg``): a mirrored or
tilted fit is an error, not a result.

Heights: the satellite has none, so the local frame's z = 0 is the ground plane of the
zenith stage. ``height_above_ground_m`` is z; ``alt`` (ellipsoidal metres) is z plus
``ground_altitude_m`` where config gives the ground's altitude, and blank otherwise.
Orientation: ``heading_deg`` is where the optical axis points, clockwise from north
(from the image's top for a camera looking straight down), ``pitch_deg`` its angle above
the horizon (negative: looking down), ``roll_deg`` the turn about it (positive: the right
side down).
"""

import json
import logging
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import StageError
from ..geodesy import LocalFrame
from ..io import atomic_path
from ..world2model import Similarity, robust_similarity
from .correspond import Correspondences

log = logging.getLogger(__name__)

POSE_COLUMNS = ("height_above_ground_m", "heading_deg", "pitch_deg", "roll_deg")
# what a merged camera table carries beside image,lat,lon,alt and the pose (geolocate/merge.py);
# posed_by: "mapper" (COLMAP registered the photo), "ground" (posed after it, sfm/ground_resection.py)
# or "top_down" (posed on top-down views of its neighbours' ground, sfm/top_down.py)
PER_CAMERA_COLUMNS = ("model", "posed_by", "verdict", "confidence")


@dataclass
class ModelToWorld:
    similarity: Similarity  # model -> local frame
    frame: LocalFrame
    inliers: np.ndarray  # (N,) bool over the correspondences
    residuals_m: np.ndarray  # (N,)
    up_error_deg: float

    def as_dict(self) -> dict:
        R = self.similarity.rotation
        return {"scale_m_per_unit": self.similarity.scale, "rotation": R, "translation_m": self.similarity.translation,
                "maps": "local = scale * rotation @ model + translation",
                "local_frame": {"lat0": self.frame.lat0, "lon0": self.frame.lon0, "alt0": self.frame.alt0,
                                "axes": "x east, y north, z up (m); transverse Mercator at (lat0, lon0)"},
                "up_error_deg": self.up_error_deg}


def residual_stats(residuals) -> dict:
    r = np.asarray(residuals, float)
    if r.size == 0:
        return {"n": 0}
    return {"n": int(r.size), "median_m": float(np.median(r)), "p90_m": float(np.percentile(r, 90)),
            "rmse_m": float(np.sqrt(np.mean(r ** 2))), "max_m": float(r.max())}


def lifted_twins(corr: Correspondences, up_model, metres_per_unit: float, lift_m: float) -> Correspondences:
    """The ground correspondences moved ``lift_m`` metres up, in both frames."""
    ground = corr.kind == "ground"
    up = np.asarray(up_model, float) / np.linalg.norm(up_model)
    model = corr.model[ground] + up * (lift_m / metres_per_unit)
    local = corr.local[ground] + [0.0, 0.0, lift_m]
    return Correspondences(model, local, corr.zenith_px[ground], np.full(int(ground.sum()), "up"))


def fit_model_to_world(corr: Correspondences, frame: LocalFrame, up_model, metres_per_unit: float,
                       max_error_m: float, max_up_error_deg: float, seed: int = 0,
                       lift_m: float = 1.0) -> ModelToWorld:
    """Robust similarity model -> local. ``up_model``: the zenith frame's vertical;
    ``metres_per_unit``: the placement's metric scale (only for the lifted twins)."""
    if len(corr) < 3:
        raise StageError(f"only {len(corr)} model-world correspondences (the render covers too little of "
                         f"itself); a similarity needs 3")
    twins = lifted_twins(corr, up_model, metres_per_unit, lift_m)
    both = Correspondences.join(corr, twins)
    try:
        sim, _ = robust_similarity(both.model, both.local, max_error_m, seed)
    except ValueError as err:
        raise StageError(f"model -> world similarity: {err}") from err
    residuals = np.linalg.norm(sim.apply(corr.model) - corr.local, axis=1)
    up = np.asarray(up_model, float)
    up_local = sim.rotation @ (up / np.linalg.norm(up))
    up_error = float(np.degrees(np.arccos(np.clip(up_local[2], -1.0, 1.0))))
    if up_error > max_up_error_deg:
        raise StageError(f"the model -> world similarity turns the zenith vertical {up_error:.1f} deg away from "
                         f"local up (max_up_error_deg {max_up_error_deg}); the correspondences are degenerate "
                         f"or the placement is mirrored")
    return ModelToWorld(sim, frame, residuals <= max_error_m, residuals, up_error)


def camera_angles(world_from_cam: np.ndarray) -> tuple[float, float, float]:
    """(heading, pitch, roll) in degrees of a camera whose axes (COLMAP: x right, y down, z
    forward) are the columns of ``world_from_cam`` in an east-north-up frame."""
    right, down, forward = (world_from_cam[:, i] for i in range(3))
    up = np.array([0.0, 0.0, 1.0])
    pitch = float(np.degrees(np.arcsin(np.clip(forward[2], -1.0, 1.0))))
    towards = forward if np.hypot(forward[0], forward[1]) > 1e-3 else -down  # nadir: the image's top
    heading = float(np.degrees(np.arctan2(towards[0], towards[1])) % 360.0)
    level_right = np.cross(forward, up)
    if np.linalg.norm(level_right) < 1e-6:
        return heading, pitch, 0.0
    level_right /= np.linalg.norm(level_right)
    roll = float(np.degrees(np.arctan2(np.dot(np.cross(level_right, right), forward), np.dot(level_right, right))))
    return heading, pitch, roll


def cameras_to_wgs84(centres: dict, fit: ModelToWorld, cam_from_model: dict | None = None,
                     ground_altitude_m: float | None = None) -> pd.DataFrame:
    """image name -> model camera centre (and rotation ``cam_from_model``)  ==>
    image,lat,lon,alt + the pose columns, sorted by image."""
    names = sorted(centres)
    if not names:
        return pd.DataFrame(columns=["image", "lat", "lon", "alt", *POSE_COLUMNS])
    local = fit.similarity.apply(np.array([centres[n] for n in names], float))
    lat, lon, _ = fit.frame.to_wgs84(local)
    height = local[:, 2]
    alt = height + ground_altitude_m if ground_altitude_m is not None else np.full(len(names), np.nan)
    table = pd.DataFrame({"image": names, "lat": lat, "lon": lon, "alt": alt, "height_above_ground_m": height})
    angles = [camera_angles(fit.similarity.rotation @ np.asarray(cam_from_model[n]).T) if cam_from_model
              else (np.nan, np.nan, np.nan) for n in names]
    table[["heading_deg", "pitch_deg", "roll_deg"]] = np.array(angles, float).reshape(len(names), 3)
    return table


def write_cameras_csv(table: pd.DataFrame, path) -> None:
    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=False, float_format="%.9f")


def cameras_geojson(table: pd.DataFrame, scene: dict | None = None) -> dict:
    """A FeatureCollection of Points ([lon, lat] order, as GeoJSON wants), properties image
    and alt, and ``scene`` (the verdict and confidence) on the collection and on every point,
    so a point copied out of the file still says how far to trust it. A point's own model,
    verdict and confidence (columns of ``table``) replace the scene's."""
    scene = scene or {}
    own = [c for c in ("alt", *POSE_COLUMNS, *PER_CAMERA_COLUMNS) if c in table.columns]
    return {"type": "FeatureCollection", **({"properties": scene} if scene else {}),
            "features": [{"type": "Feature",
                          "geometry": {"type": "Point",
                                       "coordinates": [round(float(r["lon"]), 9), round(float(r["lat"]), 9)]},
                          "properties": {"image": str(r["image"]), **scene, **{c: _plain(r[c]) for c in own}}}
                         for _, r in table.iterrows()]}


def _plain(value):
    """A JSON value: numbers rounded to 4 decimals, NaN as null."""
    value = value.item() if isinstance(value, np.generic) else value
    if isinstance(value, float):
        return round(value, 4) if np.isfinite(value) else None
    return value


def write_cameras_geojson(table: pd.DataFrame, path, scene: dict | None = None) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(cameras_geojson(table, scene), indent=1) + "\n")
