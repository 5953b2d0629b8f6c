"""The dtm stage: score every placement of the zenith render on the satellite tile (over
rotations and a few scales), keep the best and the next peaks."""

import logging
import time
from pathlib import Path

import cv2
import numpy as np
from tqdm import tqdm

from ..errors import StageError
from ..io import atomic_path, read_json, write_json
from ..metric.footprint import sat_per_zenith_px
from ..scene import load_satellite
from ..zenith.png import read_rgba_png
from .images import resample_tile
from .ncc import MODES, ncc_score_maps
from .orientation import manhattan_rotations
from .peaks import confidence, find_peaks
from .picture import heatmap_picture
from .settings import DtmSettings
from .window import apply_prior, pooled_heatmap

log = logging.getLogger(__name__)


def score_maps(backend, tile, rgba, base_scale, rotations, factors, settings: DtmSettings, progress):
    if backend in MODES:
        return ncc_score_maps(tile, rgba, base_scale, rotations, factors, backend, progress), {}
    if backend == "dtm":
        from .matcher import dtm_score_maps  # torch only when the learned matcher runs
        return dtm_score_maps(tile, rgba, base_scale, rotations, factors, settings, progress)
    raise ValueError(f"unknown dtm backend {backend!r}")


def locate(sat_rgb, grid, rgba, sat_per_zen: float, sat_gsd_m: float, settings: DtmSettings):
    """Score maps and peaks of one render on one tile (satellite pixels in the peaks)."""
    work_per_sat = sat_gsd_m / settings.work_gsd_m
    tile = resample_tile(sat_rgb, work_per_sat)
    rotations, orientation = None, {"used": False}
    if settings.rotation_prior == "manhattan":
        rotations, orientation = manhattan_rotations(rgba[..., :3].astype(np.float32) / 255,
                                                     (rgba[..., 3] > 127).astype(np.float32), tile,
                                                     settings.prior_half_width_deg, settings.prior_step_deg,
                                                     settings.prior_min_coherence)
    if rotations is None:
        rotations = np.arange(settings.rotations) * 360.0 / settings.rotations
    factors = np.asarray(settings.scales, float)
    with tqdm(total=len(rotations) * len(factors), desc=f"dtm {settings.backend}", unit="template",
              mininterval=5, disable=None) as progress:
        maps, training = score_maps(settings.backend, tile, rgba, sat_per_zen * work_per_sat, rotations, factors,
                                    settings, progress)
    searched = apply_prior(maps, grid, work_per_sat, settings.prior)
    radius = 0.5 * min(rgba.shape[:2]) * sat_per_zen * work_per_sat
    peaks = find_peaks(maps, work_per_sat, sat_per_zen, (rgba.shape[1], rgba.shape[0]), settings.peaks, radius)
    return maps, peaks, {"work_per_sat_px": work_per_sat, "searched_centres": searched,
                         "rotation_prior": {"kind": settings.rotation_prior, **orientation}, **training}


def run_dtm(zenith_png, footprint_json, satellite, heatmap_npy, heatmap_png, dtm_json, settings: DtmSettings) -> dict:
    t0 = time.perf_counter()
    rgba = read_rgba_png(zenith_png)
    if (rgba[..., 3] > 127).sum() < 64:
        raise StageError(f"{zenith_png}: the zenith render covers almost no ground; nothing to match")
    sat = load_satellite(satellite)
    gsd = float(np.mean(sat.grid.ground_sampling_distance_m()))
    sat_per_zen = sat_per_zenith_px(read_json(footprint_json), (rgba.shape[1], rgba.shape[0]), footprint_json)
    maps, peaks, info = locate(sat.rgb, sat.grid, rgba, sat_per_zen, gsd, settings)
    heat = pooled_heatmap(maps, info["work_per_sat_px"], sat.rgb.shape[:2], settings.heatmap_stride_px)
    with atomic_path(heatmap_npy) as tmp:
        np.save(tmp, heat)
    with atomic_path(heatmap_png) as tmp:
        if not cv2.imwrite(str(tmp), heatmap_picture(sat.rgb, heat.max(axis=(0, 1)), peaks)):
            raise OSError(f"could not write {heatmap_png}")
    best = peaks[0]
    others = [{**p.as_dict(), "distance_m": float(np.hypot(*np.subtract(p.placement.centre_px,
                                                                         best.placement.centre_px)) * gsd)}
              for p in peaks[1:]]
    report = {"backend": settings.backend, "best": best.as_dict(), "peaks": others, "confidence": confidence(peaks),
              "satellite_gsd_m": gsd, "sat_per_zenith_px": sat_per_zen,
              "heatmap": {"file": Path(heatmap_npy).name, "shape": list(heat.shape),
                          "stride_px": settings.heatmap_stride_px,
                          "axes": "scale, rotation, row cell, column cell",
                          "rotations_deg": maps.rotations_deg, "scale_factors": maps.scale_factors},
              "prior": settings.prior, **info, "seconds": time.perf_counter() - t0}
    write_json(dtm_json, report)
    log.info("dtm %s: best at satellite px (%.1f, %.1f), %.1f deg, x%.2f, score %.3f (next %.3f, %.1f m away), %.0f s",
             settings.backend, *best.placement.centre_px, best.placement.rotation_deg, best.scale_factor, best.score,
             peaks[1].score if len(peaks) > 1 else float("nan"), others[0]["distance_m"] if others else float("nan"),
             report["seconds"])
    return report
