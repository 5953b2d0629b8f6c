"""The dtm stage: score every placement of the zenith render on the satellite tile (over
rotations and a few scales), keep the best and the next peaks."""

import logging
import time
from pathlib import Path

import cv2
import numpy as np

from ..errors import StageError
from ..handoff.dtm_json import DtmJson
from ..handoff.footprint_json import FootprintJson
from ..io import atomic_path
from ..placement import Placement, placement_error
from ..progress import Progress
from ..satellite import load_satellite
from ..zenith.png import read_rgba_png
from .heatmap import Pooler, heatmap_picture, pooled_heatmap
from .images import fill_off_ground, ground_extent, resample_tile
from .ncc import MODES, ncc_reduced_search, ncc_score_maps
from .orientation import manhattan_rotations
from .peaks import confidence, find_peaks, refine_between_nodes
from .scale_check import judge_profile, scale_profile, wide_scales
from .scores import ScoreMaps, apply_prior, prior_mask
from .settings import DtmSettings

log = logging.getLogger(__name__)


def heatmap_stride(sat_shape, maps: int, settings: DtmSettings) -> int:
    """The heatmap's satellite-pixel cell: the configured one, coarser where (scales x
    rotations) maps of it would pass ``max_heatmap_mb``."""
    cells = settings.max_heatmap_mb * 2 ** 20 / 4 / maps
    return max(settings.heatmap_stride_px, int(np.ceil(np.sqrt(sat_shape[0] * sat_shape[1] / cells))))


def _ncc_maps(tile, rgba, base_scale, rotations, factors, pooler, inside, settings: DtmSettings, progress,
              tile_valid=None):
    """Every map kept, or where the maps would pass ``max_score_mb``, reduced as they come."""
    volume_mb = len(rotations) * len(factors) * (tile.shape[0] + 1) * (tile.shape[1] + 1) * 4 / 2 ** 20
    if volume_mb > settings.max_score_mb:
        log.info("dtm: %.0f MB of score maps; reduced as they are computed (max_score_mb %d)", volume_mb,
                 settings.max_score_mb)
        return ncc_reduced_search(tile, rgba, base_scale, rotations, factors, pooler, inside, settings.backend,
                                  progress, tile_valid), {"reduced_search": True}
    return ncc_score_maps(tile, rgba, base_scale, rotations, factors, settings.backend, progress,
                          tile_valid=tile_valid), {}


def _learned_maps(tile, rgba, base_scale, rotations, factors, pooler, inside, settings: DtmSettings, progress,
                  tile_valid=None):
    from .matcher import dtm_score_maps  # torch only when the learned matcher runs
    return dtm_score_maps(tile, rgba, base_scale, rotations, factors, settings, progress)


# dtm.backend -> how the score maps are made: an NCC channel set (ncc.MODES), or the learned
# Deep Template Matcher (the paper's)
SCORERS = {**dict.fromkeys(MODES, _ncc_maps), "dtm": _learned_maps}
BACKENDS = tuple(SCORERS)


def score_maps(tile, rgba, base_scale, rotations, factors, pooler, inside, settings: DtmSettings, progress,
               tile_valid=None):
    if settings.backend not in SCORERS:
        raise ValueError(f"dtm.backend must be one of {BACKENDS}, got {settings.backend!r}")
    return SCORERS[settings.backend](tile, rgba, base_scale, rotations, factors, pooler, inside, settings, progress,
                                     tile_valid)


def locate(sat_rgb, grid, rgba, sat_per_zen: float, sat_gsd_m: float, settings: DtmSettings, sat_valid=None):
    """Score maps and peaks of one render on one tile (satellite pixels in the peaks);
    ``sat_valid``: the tile's ground mask (None: every pixel)."""
    work_per_sat = sat_gsd_m / settings.work_gsd_m
    tile = resample_tile(sat_rgb, work_per_sat)
    tile_valid = None if sat_valid is None else resample_tile(sat_valid.astype(np.uint8) * 255, work_per_sat) > 0.5
    tile = fill_off_ground(tile, tile_valid)
    rotations, orientation = None, {"used": False}
    if settings.rotation_prior == "manhattan":
        rotations, orientation = manhattan_rotations(rgba[..., :3].astype(np.float32) / 255,
                                                     (rgba[..., 3] > 127).astype(np.float32), tile,
                                                     settings.prior_half_width_deg, settings.prior_step_deg,
                                                     settings.prior_min_coherence)
    if rotations is None:
        rotations = np.arange(settings.rotations) * 360.0 / settings.rotations
    factors = np.asarray(settings.scales, float)
    map_shape = (tile.shape[0] + 1, tile.shape[1] + 1)  # the NCC grid: every working pixel corner
    stride = heatmap_stride(sat_rgb.shape[:2], len(rotations) * len(factors), settings)
    inside = prior_mask(map_shape, 1.0, grid, work_per_sat, settings.prior)
    with Progress(f"placement search ({settings.backend})", len(rotations) * len(factors), "templates") as progress:
        maps, training = score_maps(tile, rgba, sat_per_zen * work_per_sat, rotations, factors,
                                    Pooler(map_shape, 1.0, work_per_sat, sat_rgb.shape[:2], stride), inside,
                                    settings, progress, tile_valid)
    searched = apply_prior(maps, grid, work_per_sat, settings.prior) if isinstance(maps, ScoreMaps) \
        else int(np.isfinite(maps.best).sum())
    radius = 0.5 * min(rgba.shape[:2]) * sat_per_zen * work_per_sat
    size = (rgba.shape[1], rgba.shape[0])
    pool = find_peaks(maps, work_per_sat, sat_per_zen, size, 2 * settings.peaks + 1, radius)  # some merge when moved
    peaks = refine_between_nodes(pool, maps, work_per_sat, sat_per_zen, size, settings.peaks, radius)
    return maps, peaks, {"work_per_sat_px": work_per_sat, "searched_centres": searched, "heatmap_stride_px": stride,
                         "rotation_prior": {"kind": settings.rotation_prior, **orientation}, **training}


def _source_result(name, rgba, sat, gsd, sat_per_zen, settings: DtmSettings) -> dict:
    """One render searched: its peaks (satellite pixels), pooled heatmap and report."""
    maps, peaks, info = locate(sat.rgb, sat.grid, rgba, sat_per_zen, gsd, settings, sat.valid)
    heat = pooled_heatmap(maps, info["work_per_sat_px"], sat.rgb.shape[:2], info["heatmap_stride_px"])
    best = peaks[0]
    others = [{**p.as_dict(), "distance_m": float(np.hypot(*np.subtract(p.placement.centre_px,
                                                                         best.placement.centre_px)) * gsd)}
              for p in peaks[1:]]
    report = {"source": name, "best": best.as_dict(), "peaks": others, "confidence": confidence(peaks),
              "coverage": float((rgba[..., 3] > 127).mean()),
              "rotations_deg": maps.rotations_deg, "scale_factors": maps.scale_factors, **info}
    if settings.scale_check_steps > 0:
        report["scale_check"] = check_scale(name, rgba, sat, gsd, sat_per_zen, maps.rotations_deg, settings)
    return {"peaks": peaks, "heat": heat, "report": report}


def check_gsd(rgba, metres_per_zenith_px: float, settings: DtmSettings) -> float:
    """The check's pixel: ``scale_check_gsd_m``, coarser where the render's ground would span
    more than ``scale_check_max_px`` of them (the check needs its layout, not its detail)."""
    width, height, _ = ground_extent(rgba)
    extent_m = max(width, height) * metres_per_zenith_px
    return max(settings.scale_check_gsd_m, extent_m / settings.scale_check_max_px)


def check_scale(name, rgba, sat, gsd, sat_per_zen, rotations_deg, settings: DtmSettings) -> dict:
    """The coarse wide-scale search of one render (:mod:`.scale_check`), logged."""
    t0 = time.perf_counter()
    factors = wide_scales(*settings.scale_check_range, settings.scale_check_steps)
    backend = settings.backend if settings.backend in MODES else "ncc_auto"  # coarse: NCC for every matcher
    work_gsd = check_gsd(rgba, sat_per_zen * gsd, settings)
    with Progress(f"scale check ({name})", len(factors) * len(rotations_deg), "templates") as progress:
        profile = scale_profile(sat.rgb, sat.valid, rgba, sat_per_zen, gsd, factors, rotations_deg, work_gsd,
                                backend, progress)
    check = {**judge_profile(profile, settings.scales, gsd), "work_gsd_m": work_gsd,
             "seconds": time.perf_counter() - t0}
    if check["checked"]:
        out, band = check["outside_best"], check["band_best"]
        log.info("dtm scale check on the %s render: best outside the searched scales x%.2f (score %.3f, z %.1f), "
                 "within them x%.2f (score %.3f, z %.1f), %.0f m apart", name, out["scale_factor"], out["score"],
                 out["z"], band["scale_factor"], band["score"], band["z"], check["apart_m"])
    return check


def source_agreement(a: dict, b: dict, gsd: float) -> dict:
    """How far apart two renders' best placements are (metres, degrees)."""
    error = placement_error(Placement.from_dict(a["best"]), Placement.from_dict(b["best"]), gsd)
    return {"sources": [a["source"], b["source"]], "distance_m": error["centre_error_m"],
            "rotation_deg": error["rotation_error_deg"]}


def unusable_reason(rgba, sat_per_zen: float, tile_shape) -> str | None:
    """Why a render cannot be searched on this tile, or None: too little coverage, or what
    it covers is larger than the tile (the tile does not cover the scene)."""
    width, height, pixels = ground_extent(rgba)
    if pixels < 64:
        return "the render covers almost no ground"
    w, h = width * sat_per_zen, height * sat_per_zen
    if w > tile_shape[1] or h > tile_shape[0]:
        return (f"the ground it covers spans {w:.0f} x {h:.0f} satellite px, more than the tile's "
                f"{tile_shape[1]} x {tile_shape[0]}: the tile does not cover the scene")
    return None


def run_dtm(renders: dict, footprint_json, satellite, heatmap_npy, heatmap_png, dtm_json,
            settings: DtmSettings) -> dict:
    """``renders``: source name -> RGBA PNG in the zenith frame (``splat``: zenith.png,
    ``ortho``: zenith_ortho.png); each of ``settings.sources`` given is searched."""
    t0 = time.perf_counter()
    sat = load_satellite(satellite)
    gsd = float(np.mean(sat.grid.ground_sampling_distance_m()))
    footprint = FootprintJson.read(footprint_json)
    results, skipped = {}, {}
    for name in settings.sources:
        if name not in renders:
            continue
        rgba = read_rgba_png(renders[name])
        sat_per_zen = footprint.satellite_scale()
        why = unusable_reason(rgba, sat_per_zen, sat.rgb.shape[:2])
        if why:
            skipped[name] = why
            log.warning("dtm: %s render %s not searched: %s", name, renders[name], why)
            continue
        results[name] = _source_result(name, rgba, sat, gsd, sat_per_zen, settings)
        r = results[name]["report"]
        log.info("dtm %s on the %s render: best at satellite px (%.1f, %.1f), %.1f deg, x%.2f, score %.3f "
                 "(peak/second %.3f)", settings.backend, name, *r["best"]["centre_px"], r["best"]["rotation_deg"],
                 r["best"]["scale_factor"], r["best"]["score"], r["confidence"]["peak_to_second"])
    if not results:
        raise StageError(f"{satellite}: no zenith render can be searched on this tile "
                         f"({'; '.join(f'{k}: {v}' for k, v in skipped.items()) or 'none given'})")
    # the lead source: the one whose best stands out most over its own next peak
    lead = max(results, key=lambda n: results[n]["report"]["confidence"]["peak_to_second"])
    chosen = results[lead]
    with atomic_path(heatmap_npy) as tmp:
        np.save(tmp, chosen["heat"])
    with atomic_path(heatmap_png) as tmp:
        if not cv2.imwrite(str(tmp), heatmap_picture(sat.rgb, chosen["heat"].max(axis=(0, 1)), chosen["peaks"])):
            raise OSError(f"could not write {heatmap_png}")
    names = list(results)
    agreement = [source_agreement(results[a]["report"], results[b]["report"], gsd)
                 for i, a in enumerate(names) for b in names[i + 1:]]
    lead_report = chosen["report"]
    report = {"version": 2, "backend": settings.backend, "source": lead, "best": lead_report["best"],
              "peaks": lead_report["peaks"], "confidence": lead_report["confidence"],
              "sources": {n: results[n]["report"] for n in names}, "skipped_sources": skipped,
              "agreement": agreement, "satellite_gsd_m": gsd,
              "heatmap": {"file": Path(heatmap_npy).name, "source": lead, "shape": list(chosen["heat"].shape),
                          "stride_px": lead_report["heatmap_stride_px"],
                          "axes": "scale, rotation, row cell, column cell",
                          "rotations_deg": lead_report["rotations_deg"], "scale_factors": lead_report["scale_factors"]},
              "prior": settings.prior, "seconds": time.perf_counter() - t0}
    DtmJson.write(dtm_json, report)
    for a in agreement:
        log.info("dtm: %s and %s renders' best placements are %.1f m and %.1f deg apart", *a["sources"],
                 a["distance_m"], a["rotation_deg"])
    return report
