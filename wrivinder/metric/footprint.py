"""The metric stage: scale the zenith view to metres and express its footprint in
satellite pixels (ground sampling distance measured on the ellipsoid, so EPSG:3857
tiles away from the equator come out right)."""

import logging
from pathlib import Path

import cv2
import numpy as np

from ..handoff.footprint_json import FootprintJson
from ..handoff.zenith_json import ZenithJson
from ..scale import camera_height_prior, scale_from_camera_heights, scale_from_known
from .settings import MetricSettings

log = logging.getLogger(__name__)


def _known_scale(camera_heights, settings: MetricSettings, sparse_dir, images_dir, scene_json):
    return scale_from_known(settings.known_metres_per_unit)


def _mono_depth_scale(camera_heights, settings: MetricSettings, sparse_dir, images_dir, scene_json):
    from .depth import scale_from_mono_depth  # transformers only here

    return scale_from_mono_depth(sparse_dir, images_dir, settings)


def _camera_height_scale(camera_heights, settings: MetricSettings, sparse_dir, images_dir, scene_json):
    heights = np.asarray(camera_heights, float)
    prior_m, source = camera_height_prior(settings.camera_height_m, scene_json)
    log.info("metric: cameras %.2f m above the ground (%s)", prior_m, source)
    estimate = scale_from_camera_heights(heights, prior_m, settings.height_tolerance)
    estimate.details = {"camera_height_m": prior_m, "camera_height_source": source}
    return estimate


# metric.backend -> its scale: the camera-height prior (the default), a known scale, or
# monocular metric depth (local weights; it also reads the SfM model and photos)
SCALERS = {"camera_height": _camera_height_scale, "known": _known_scale, "mono_depth": _mono_depth_scale}
BACKENDS = tuple(SCALERS)


def estimate_scale(camera_heights, settings: MetricSettings, sparse_dir=None, images_dir=None, scene_json=None):
    """The configured backend's scale of the model, in metres per unit (``camera_heights``: the
    cameras' heights above the ground, model units, for the camera-height prior)."""
    if settings.backend not in SCALERS:
        raise ValueError(f"metric.backend must be one of {BACKENDS}, got {settings.backend!r}")
    return SCALERS[settings.backend](camera_heights, settings, sparse_dir, images_dir, scene_json)


def coverage_box(alpha: np.ndarray, threshold: float = 0.5):
    """Oriented (here axis-aligned in the zenith frame) box of the covered pixels: x0, y0, x1, y1."""
    ys, xs = np.nonzero(alpha > threshold)
    if xs.size == 0:
        return None
    return [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1]


def run_metric(zenith_json, zenith_png, satellite, footprint_out, settings: MetricSettings, sparse_dir=None,
               images_dir=None, scene_json=None) -> dict:
    zenith = ZenithJson.read(zenith_json)
    frame = zenith.frame
    scale = estimate_scale(zenith.camera_heights_units, settings, sparse_dir, images_dir, scene_json)
    metres_per_px = frame.units_per_pixel * scale.metres_per_unit
    alpha = cv2.imread(str(zenith_png), cv2.IMREAD_UNCHANGED)[..., 3].astype(np.float32) / 255
    box = coverage_box(alpha)
    footprint = FootprintJson(metres_per_px, (frame.width, frame.height), frame.width * metres_per_px,
                              frame.height * metres_per_px)
    if satellite is not None and Path(satellite).is_file():
        footprint = footprint.in_tile_pixels(satellite)
    report = footprint.write(footprint_out, {
        "scale": scale.as_dict(), "covered_box_px": box,
        "covered_W_m": None if box is None else (box[2] - box[0]) * metres_per_px,
        "covered_H_m": None if box is None else (box[3] - box[1]) * metres_per_px})
    log.info("metric: %.4g m per model unit (%s), zenith %.1f x %.1f m", scale.metres_per_unit, scale.method,
             footprint.width_m, footprint.height_m)
    return report
