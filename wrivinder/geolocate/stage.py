"""The geolocate stage: verify and refine the placement search's candidates on the
satellite, judge how far to trust the one kept, tie the model to the world through its
render, and put every registered camera in WGS84.

dtm.json + zenith.png + zenith_ortho.png + zenith.json + footprint.json + sparse/ + splat.ply
+ satellite.tif -> cameras_model.csv (this model's cameras), geolocate.json
"""

import logging
import time
from pathlib import Path

import numpy as np

from ..errors import StageError
from ..handoff.dtm_json import DtmJson
from ..handoff.footprint_json import FootprintJson
from ..handoff.zenith_json import ZenithJson
from ..io import write_json
from ..satellite import load_satellite
from ..sfm.model import load_reconstruction, sparse_points
from ..splat.ply import read_ply
from ..world2model import camera_centres, camera_rotations
from ..zenith.png import read_rgba_png
from .cameras import (
    cameras_to_wgs84,
    fit_model_to_world,
    residual_stats,
    write_cameras_csv,
)
from .correspond import (
    Correspondences,
    ground_correspondences,
    metres_per_model_unit,
    placement_frame,
    sfm_correspondences,
)
from .fine.learned import KeypointMatcher
from .georaster import write_zenith_geotiff
from .settings import GeolocateSettings
from .verify import (
    candidates_from_dtm,
    candidates_from_scale_checks,
    cross_candidates,
    judge,
    refine_candidates,
    scale_evidence,
)

log = logging.getLogger(__name__)


def run_geolocate(dtm_json, renders: dict, zenith_json, footprint_json, sparse_dir, splat_ply, satellite,
                  cameras_csv, report_json, settings: GeolocateSettings, zenith_geo_tif=None) -> dict:
    """``renders``: source name -> RGBA PNG in the zenith frame (``splat``: zenith.png,
    ``ortho``: zenith_ortho.png), the renders the placement search ran on. ``zenith_geo_tif``:
    where the chosen render, placed, is written as a GeoTIFF on the tile's grid."""
    t0 = time.perf_counter()
    zenith = ZenithJson.read(zenith_json)
    frame = zenith.frame
    up_model = np.asarray(frame.rotation[2], float)
    dtm = DtmJson.read(dtm_json, (frame.width, frame.height))
    scale_range, disputed = scale_evidence(dtm, settings.verdict.scale_dispute_ratio)
    candidates = candidates_from_dtm(dtm, settings.verdict.candidates_per_source) \
        + candidates_from_scale_checks(disputed)
    images = {name: read_rgba_png(renders[name], (frame.width, frame.height))
              for name in {c.source for c in candidates}}
    sat = load_satellite(satellite)
    best = candidates[0].search
    gsd = float(np.mean(sat.grid.ground_sampling_distance_m(*best.centre_px)))

    footprint = FootprintJson.read(footprint_json) if footprint_json and Path(footprint_json).is_file() else None
    footprint_scale = footprint.satellite_px_per_zenith_px if footprint else None
    matcher = KeypointMatcher(settings.fine.learned_weights) \
        if settings.fine.backend == "learned" and settings.fine.learned_weights else None
    sat_rgba = sat.rgba()
    ranked = refine_candidates(candidates, images, sat_rgba, settings.fine, gsd, footprint_scale, matcher)
    crossed = refine_candidates(cross_candidates(ranked, gsd, settings.verdict), images, sat_rgba, settings.fine,
                                gsd, footprint_scale, matcher)
    ranked = sorted(ranked + crossed, key=lambda c: c.objective, reverse=True)
    chosen, verdict = judge(ranked, gsd, scale_range, settings.verdict, disputed)
    fine, placement, rgba = chosen.fine, chosen.placement, images[chosen.source]

    alpha = rgba[..., 3].astype(np.float32) / 255
    world = placement_frame(placement, sat.grid, settings.ground_altitude_m or 0.0)
    thr = settings.fine.alpha_threshold
    parts = [ground_correspondences(frame, placement, alpha, sat.grid, world, thr, settings.grid_step_px,
                                    settings.max_correspondences, settings.seed)]
    rec = load_reconstruction(sparse_dir)
    if settings.use_sfm_points:
        xyz, _ = sparse_points(rec)
        band = zenith.ground_band_units
        means = read_ply(splat_ply).means
        parts.append(sfm_correspondences(xyz, means, frame, placement, alpha, sat.grid, world, band, thr,
                                         settings.nearest_splat_px, settings.max_correspondences, settings.seed))
    corr = Correspondences.join(*parts)
    if corr.count("ground") < 3:
        raise StageError(f"{renders[chosen.source]}: only {corr.count('ground')} covered render pixels; cannot tie "
                         f"the model "
                         f"to the satellite")
    mpu = metres_per_model_unit(placement, sat.grid, frame)
    fit = fit_model_to_world(corr, world, up_model, mpu, settings.ransac_max_error_m, settings.max_up_error_deg,
                             settings.seed)
    centres = camera_centres(rec)
    table = cameras_to_wgs84(centres, fit, camera_rotations(rec), settings.ground_altitude_m)

    footprint_mpu = footprint.metres_per_unit if footprint else None
    residuals = {"all": residual_stats(fit.residuals_m), "inliers": residual_stats(fit.residuals_m[fit.inliers])}
    for kind in ("ground", "sfm"):
        residuals[f"{kind}_inliers"] = residual_stats(fit.residuals_m[fit.inliers & (corr.kind == kind)])
    report = {
        "version": 2,
        "verdict": verdict["verdict"],
        "confidence": verdict["confidence"],
        "placement_check": verdict,
        "source": chosen.source,
        "fine_alignment": fine.as_dict(),
        "placement": placement.as_dict(),
        "placement_dtm": chosen.search.as_dict(),
        "satellite_gsd_m": gsd,
        "correspondences": {"total": len(corr), "ground": corr.count("ground"), "sfm": corr.count("sfm"),
                            "inliers": int(fit.inliers.sum()),
                            "ground_inliers": int((fit.inliers & (corr.kind == "ground")).sum()),
                            "sfm_inliers": int((fit.inliers & (corr.kind == "sfm")).sum()),
                            "ransac_max_error_m": settings.ransac_max_error_m,
                            "sfm_points_via": "nearest rendered splat (3-D), its zenith pixel and height",
                            "vertical": "each ground pair also enters lifted 1 m along the zenith up (coplanar "
                                        "pairs alone leave COLMAP's estimator degenerate)"},
        "similarity": fit.as_dict(),
        "residuals": residuals,
        "scale_check": {"similarity_m_per_unit": fit.similarity.scale,
                        "placement_m_per_unit": mpu,
                        "footprint_m_per_unit": footprint_mpu,
                        "ratio_to_footprint": (fit.similarity.scale / footprint_mpu) if footprint_mpu else None},
        "altitude": {"ground_altitude_m": settings.ground_altitude_m,
                     "meaning": "height_above_ground_m: above the zenith ground plane; alt (ellipsoidal m) = "
                                "that + ground_altitude_m, blank where it is not configured (the satellite "
                                "gives no altitude)"},
        "cameras": int(len(table)),
        "seconds": time.perf_counter() - t0,
    }
    if zenith_geo_tif:
        report["zenith_geo"] = {"path": str(zenith_geo_tif), "render": chosen.source,
                                **write_zenith_geotiff(rgba, placement, sat.grid, zenith_geo_tif)}
    write_cameras_csv(table, cameras_csv)
    write_json(report_json, report)
    log.info("geolocate: fine %s (%s), %d correspondences (%d ground, %d sfm), %d inliers, median residual %.3f m, "
             "%d cameras, %.1f s", fine.backend, "accepted" if fine.accepted else "DTM kept", len(corr),
             corr.count("ground"), corr.count("sfm"), fit.inliers.sum(), residuals["inliers"].get("median_m", np.nan),
             len(table), report["seconds"])
    if verdict["verdict"] == "placed":
        log.info("geolocate: PLACED from the %s render, confidence %.2f", chosen.source, verdict["confidence"])
    else:
        log.warning("geolocate: AMBIGUOUS placement (confidence %.2f < %.2f): the cameras written are a best guess "
                    "that may be far off. %s", verdict["confidence"], settings.verdict.min_confidence,
                    "; ".join(verdict["doubts"]))
    return report
