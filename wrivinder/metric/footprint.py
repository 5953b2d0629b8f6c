"""The metric stage: scale the zenith view to metres and express its footprint in
satellite pixels (ground sampling distance measured on the ellipsoid, so EPSG:3857
tiles away from the equator come out right)."""

import logging
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError
from ..io import read_json, write_json
from ..satellite import read_tile_grid
from ..scale import camera_height_prior, scale_from_camera_heights, scale_from_known
from ..zenith.frame import ZenithFrame
from .settings import MetricSettings

log = logging.getLogger(__name__)


def sat_per_zenith_px(footprint: dict, zenith_size, path) -> float:
    """Satellite pixels per zenith pixel from the metric stage's footprint."""
    if "W_px" not in footprint:
        raise InputError(path, "footprint has no satellite size (W_px, H_px): the metric stage ran without a tile")
    return float(np.mean([footprint["W_px"] / zenith_size[0], footprint["H_px"] / zenith_size[1]]))


def _known_scale(zenith, settings: MetricSettings, sparse_dir, images_dir, scene_json):
    return scale_from_known(settings.known_metres_per_unit)


def _mono_depth_scale(zenith, settings: MetricSettings, sparse_dir, images_dir, scene_json):
    from .depth import scale_from_mono_depth  # transformers only here

    return scale_from_mono_depth(sparse_dir, images_dir, settings)


def _camera_height_scale(zenith, settings: MetricSettings, sparse_dir, images_dir, scene_json):
    heights = np.asarray(zenith["camera_heights_units"], float)
    prior_m, source = camera_height_prior(settings.camera_height_m, scene_json)
    log.info("metric: cameras %.2f m above the ground (%s)", prior_m, source)
    estimate = scale_from_camera_heights(heights, prior_m, settings.height_tolerance)
    estimate.details = {"camera_height_m": prior_m, "camera_height_source": source}
    return estimate


# metric.backend -> its scale: the camera-height prior (the default), a known scale, or
# monocular metric depth (local weights; it also reads the SfM model and photos)
SCALERS = {"camera_height": _camera_height_scale, "known": _known_scale, "mono_depth": _mono_depth_scale}
BACKENDS = tuple(SCALERS)


def estimate_scale(zenith: dict, settings: MetricSettings, sparse_dir=None, images_dir=None, scene_json=None):
    """The configured backend's scale of the model, in metres per unit."""
    if settings.backend not in SCALERS:
        raise ValueError(f"metric.backend must be one of {BACKENDS}, got {settings.backend!r}")
    return SCALERS[settings.backend](zenith, settings, sparse_dir, images_dir, scene_json)


def coverage_box(alpha: np.ndarray, threshold: float = 0.5):
    """Oriented (here axis-aligned in the zenith frame) box of the covered pixels: x0, y0, x1, y1."""
    ys, xs = np.nonzero(alpha > threshold)
    if xs.size == 0:
        return None
    return [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1]


def in_tile_pixels(footprint: dict, satellite) -> dict:
    """The footprint with its size in the pixels of a tile (and that tile's ground sampling)."""
    gsd = read_tile_grid(satellite).ground_sampling_distance_m()
    return {**footprint, "satellite_gsd_m": list(gsd), "W_px": footprint["W_m"] / gsd[0],
            "H_px": footprint["H_m"] / gsd[1]}


def run_metric(zenith_json, zenith_png, satellite, footprint_out, settings: MetricSettings, sparse_dir=None,
               images_dir=None, scene_json=None) -> dict:
    zenith = read_json(zenith_json)
    frame = ZenithFrame.from_dict(zenith["zenith"])
    scale = estimate_scale(zenith, settings, sparse_dir, images_dir, scene_json)
    metres_per_px = frame.units_per_pixel * scale.metres_per_unit
    alpha = cv2.imread(str(zenith_png), cv2.IMREAD_UNCHANGED)[..., 3].astype(np.float32) / 255
    box = coverage_box(alpha)
    report = {"scale": scale.as_dict(), "metres_per_zenith_px": metres_per_px,
              "W_m": frame.width * metres_per_px, "H_m": frame.height * metres_per_px,
              "covered_box_px": box,
              "covered_W_m": None if box is None else (box[2] - box[0]) * metres_per_px,
              "covered_H_m": None if box is None else (box[3] - box[1]) * metres_per_px}
    if satellite is not None and Path(satellite).is_file():
        report = in_tile_pixels(report, satellite)
    write_json(footprint_out, report)
    log.info("metric: %.4g m per model unit (%s), zenith %.1f x %.1f m", scale.metres_per_unit, scale.method,
             report["W_m"], report["H_m"])
    return report
