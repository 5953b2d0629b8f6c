"""A scene's evaluation: geolocation errors of the predicted cameras, World2Model and run time.

The paper's metrics ("Metrics", Table 2): the mean and the 67th percentile of the per-camera
geolocation error, and the centroid error (predicted against true camera centroid, the
large-scale drift), all horizontal ground distances in metres; World2Model of the SfM model
(67th percentile, NaN when fewer than 67 % of the photos registered); run time.

Per-camera errors are geodesic distances on the WGS84 ellipsoid (``pyproj.Geod``, what the
paper calls haversine). The centroids are means in a local metric frame centred on the
true cameras (never means of degrees), and the centroid error is their horizontal distance.
Percentiles are numpy's linear interpolation between order statistics, as in World2Model.
"""

import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pycolmap

from .errors import InputError
from .geodesy import LocalFrame, geodesic_distance_m
from .geolocate.cameras import POSE_COLUMNS
from .ground_truth import scene_ground_truth
from .handoff.geolocate_json import GeolocateJson
from .handoff.sfm_json import SfmJson
from .io import write_json
from .scene import list_images, load_ground_truth, read_camera_table
from .world2model import MIN_REGISTERED_FRACTION, camera_centres, world2model
from .world2model_settings import World2ModelSettings

log = logging.getLogger(__name__)

PERCENTILE = 67.0
# stages that evaluate or report a run rather than compute it: not part of its run time
REPORTING_STAGES = frozenset({"metrics", "overlay", "results_table"})


def load_predictions(path) -> pd.DataFrame:
    """cameras_gps.csv: image,lat,lon,alt (blank where no ground altitude is configured) and
    the pose columns, for every registered camera."""
    path = Path(path)
    table = read_camera_table(path, POSE_COLUMNS)
    for col in ("lat", "lon", "alt", *[c for c in POSE_COLUMNS if c in table.columns]):
        table[col] = pd.to_numeric(table[col], errors="coerce").astype(float)
    bad = table.loc[~np.isfinite(table[["lat", "lon"]]).all(axis=1), "image"].tolist()
    if bad:
        raise InputError(path, f"lat/lon not finite numbers for {bad[:5]}")
    return table


def percentile67(values) -> float:
    values = np.asarray(values, float)
    return float(np.percentile(values, PERCENTILE)) if values.size else float("nan")


def geolocation_errors(predicted: pd.DataFrame, truth: pd.DataFrame) -> dict:
    """Errors of the predicted cameras that have ground truth (both image,lat,lon,alt)."""
    both = predicted.merge(truth, on="image", suffixes=("_pred", "_gt"))
    if both.empty:
        raise ValueError("no predicted camera has ground truth (no image names in common)")
    err = geodesic_distance_m(both["lat_gt"], both["lon_gt"], both["lat_pred"], both["lon_pred"])
    frame = LocalFrame.centred_on(both["lat_gt"], both["lon_gt"], both["alt_gt"])
    alt_pred = both["alt_pred"].fillna(both["alt_gt"])  # a missing altitude must not move the centroid
    pred_xyz = frame.from_wgs84(both["lat_pred"], both["lon_pred"], alt_pred)
    gt_xyz = frame.from_wgs84(both["lat_gt"], both["lon_gt"], both["alt_gt"])
    shift = pred_xyz.mean(axis=0) - gt_xyz.mean(axis=0)
    dz = (both["alt_pred"] - both["alt_gt"]).to_numpy()
    c_lat, c_lon, _ = frame.to_wgs84(pred_xyz.mean(axis=0))
    g_lat, g_lon, _ = frame.to_wgs84(gt_xyz.mean(axis=0))
    per_image = [{"image": name, "error_m": float(e), "alt_error_m": float(z) if np.isfinite(z) else None}
                 for name, e, z in zip(both["image"], err, dz)]
    return {
        "evaluated": int(len(both)),
        "mean_m": float(np.mean(err)),
        "p67_m": percentile67(err),
        "median_m": float(np.median(err)),
        "max_m": float(np.max(err)),
        "centroid_m": float(np.hypot(shift[0], shift[1])),
        "centroid_offset_east_north_m": [float(shift[0]), float(shift[1])],
        "centroid_predicted_lat_lon": [float(c_lat[0]), float(c_lon[0])],
        "centroid_true_lat_lon": [float(g_lat[0]), float(g_lon[0])],
        "altitude_mean_abs_error_m": float(np.nanmean(np.abs(dz))) if np.isfinite(dz).any() else None,
        "per_image": per_image,
    }


def stage_seconds(benchmark_dir) -> dict:
    """stage -> wall seconds from every Snakemake benchmark TSV (the ``s`` column; the mean
    when a rule was benchmarked with repeats), the reporting stages left out. The stages of
    the scene's other SfM models (``../models/<k>/benchmarks``) add to the same stage."""
    seconds = {}
    if not benchmark_dir:
        return seconds
    scene_dir = Path(benchmark_dir).parent
    for tsv in sorted(Path(benchmark_dir).glob("*.tsv")) + sorted(scene_dir.glob("models/*/benchmarks/*.tsv")):
        if tsv.stem in REPORTING_STAGES:
            continue
        try:
            column = pd.read_csv(tsv, sep="\t")["s"]
        except (KeyError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
            log.warning("%s: not a Snakemake benchmark file (%s); left out of the run time", tsv, err)
            continue
        value = pd.to_numeric(column, errors="coerce").mean()
        if np.isfinite(value):
            seconds[tsv.stem] = seconds.get(tsv.stem, 0.0) + float(value)
    return seconds


def load_scene_ground_truth(scene_root, ground_truth_csv=None) -> tuple[pd.DataFrame | None, str]:
    """The scene's cameras_gt.csv when given, else what ``scene_ground_truth`` finds (EXIF GPS)."""
    if ground_truth_csv:
        root = Path(ground_truth_csv).parent if scene_root is None else Path(scene_root)
        names = list_images(root / "images")
        return load_ground_truth(ground_truth_csv, names), "cameras_gt.csv"
    return scene_ground_truth(scene_root)


def _world2model_section(sparse_dir, truth, images_given, settings: World2ModelSettings) -> dict:
    if truth is None:
        return {"p67_m": None, "reason": "no ground truth"}
    rec = pycolmap.Reconstruction(str(sparse_dir))
    try:
        result = world2model(camera_centres(rec), truth, images_given, settings.ransac_max_error_m, settings.seed)
    except ValueError as err:
        return {"p67_m": None, "reason": str(err)}
    section = result.as_dict()
    section["p67_m"] = section.pop("world2model_p67_m")
    if not math.isfinite(result.p67_m):
        section["below_registration_rule"] = True
        section["reason"] = (f"{result.registered_fraction:.0%} of the photos registered, "
                             f"under the {MIN_REGISTERED_FRACTION:.0%} the metric needs (reported as NaN)")
    return section


def _group_errors(rows: pd.DataFrame, truth: pd.DataFrame) -> dict:
    try:
        errors = geolocation_errors(rows[["image", "lat", "lon", "alt"]], truth)
    except ValueError as err:
        return {"reason": str(err)}
    return {key: errors[key] for key in ("evaluated", "mean_m", "p67_m", "centroid_m")}


def _camera_table(cameras_gps) -> pd.DataFrame:
    table = pd.read_csv(cameras_gps)
    table["image"] = table["image"].astype(str)
    return table


def per_model_errors(cameras_gps, truth: pd.DataFrame) -> list[dict]:
    """The errors of each SfM model's cameras on their own (cameras_gps.csv's ``model`` column)."""
    table = _camera_table(cameras_gps)
    if "model" not in table.columns:
        return []
    return [{"model": int(k), "cameras": int(len(rows)), "verdict": str(rows["verdict"].iloc[0]),
             "confidence": float(rows["confidence"].iloc[0]) if "confidence" in rows else None,
             **_group_errors(rows, truth)} for k, rows in table.groupby("model")]


def errors_by_posing(cameras_gps, truth: pd.DataFrame) -> dict:
    """The errors of the photos SfM's mapper registered and of those posed after it on their
    neighbours' ground, apart (cameras_gps.csv's ``posed_by`` column)."""
    table = _camera_table(cameras_gps)
    if "posed_by" not in table.columns:
        return {}
    return {str(how): {"cameras": int(len(rows)), **_group_errors(rows, truth)}
            for how, rows in table.groupby("posed_by")}


def scene_metrics(scene: str, sfm_json, sparse_dir, scene_root, cameras_gps=None, ground_truth_csv=None,
                  models_json=None, benchmark_dir=None,
                  world2model_settings: World2ModelSettings = World2ModelSettings()) -> dict:
    """metrics.json's content. ``cameras_gps`` is None for a scene without a satellite tile
    (geolocation was not possible); the ground truth is ``ground_truth_csv`` or EXIF GPS;
    ``models_json`` is the merge of the scene's geolocated SfM models (verdict, coverage)."""
    sfm = SfmJson.read(sfm_json)
    given, registered = sfm.images_given, sfm.images_registered
    truth, truth_source = load_scene_ground_truth(scene_root, ground_truth_csv)
    out = {"scene": scene, "ground_truth": truth is not None, "ground_truth_source": truth_source,
           "images_given": given, "images_registered": registered,
           "registered_fraction": registered / given if given else 0.0}

    geo = {"possible": cameras_gps is not None, "predicted": None, "evaluated": 0,
           "mean_m": None, "p67_m": None, "centroid_m": None, "reason": None}
    if cameras_gps is None:
        geo["reason"] = "no satellite tile: geolocation was not possible (World2Model only)"
    else:
        predicted = load_predictions(cameras_gps)
        geo["predicted"] = int(len(predicted))
        if truth is None:
            geo["reason"] = "no ground truth: errors cannot be measured"
        else:
            try:
                geo.update(geolocation_errors(predicted, truth))
                geo["per_model"] = per_model_errors(cameras_gps, truth)
                geo["by_posing"] = errors_by_posing(cameras_gps, truth)
            except ValueError as err:
                geo["reason"] = str(err)
        if models_json and Path(models_json).is_file():
            located = GeolocateJson.read(models_json, "merge_models")
            if located.placement is not None:
                geo["placement"] = located.as_dict()["placement"]
            geo["verdict"] = located.verdict
            geo["confidence"] = located.confidence
            geo["render_source"] = located.source
            out["coverage"] = located.coverage
    out["geolocation"] = geo
    out["world2model"] = _world2model_section(sparse_dir, truth, given, world2model_settings)

    seconds = stage_seconds(benchmark_dir)
    total = float(sum(seconds.values()))
    out["seconds"] = seconds
    out["seconds_total"] = total
    out["run_time_min"] = total / 60.0

    # Table 2's figures, flat (null when not available)
    out["summary"] = {"world2model_m": out["world2model"]["p67_m"], "p67_m": geo["p67_m"], "mean_m": geo["mean_m"],
                      "centroid_m": geo["centroid_m"], "run_time_min": out["run_time_min"],
                      "verdict": geo.get("verdict"), "confidence": geo.get("confidence"),
                      "coverage": (out.get("coverage") or {}).get("fraction_written")}
    return out


def run_metrics(out_json, **kwargs) -> dict:
    metrics = scene_metrics(**kwargs)
    s = metrics["summary"]
    coverage = metrics.get("coverage")
    if coverage:
        log.info("%s: %d of %d photos have a position (%d in placed models), from %d SfM model(s)",
                 metrics["scene"], coverage["cameras_written"], coverage["images_given"], coverage["cameras_placed"],
                 len([m for m in coverage["models_found"] if m]))
    log.info("%s: registered %d/%d, World2Model p67 %s m, geolocation mean %s / p67 %s / centroid %s m, "
             "run time %.1f min", metrics["scene"], metrics["images_registered"], metrics["images_given"],
             _fmt(s["world2model_m"]), _fmt(s["mean_m"]), _fmt(s["p67_m"]), _fmt(s["centroid_m"]), s["run_time_min"])
    if metrics["geolocation"]["reason"]:
        log.info("geolocation: %s", metrics["geolocation"]["reason"])
    if s["verdict"] == "ambiguous":
        log.warning("%s: the placement is AMBIGUOUS (confidence %.2f): these camera positions are a best guess",
                    metrics["scene"], s["confidence"])
    elif s["verdict"]:
        log.info("%s: placed, confidence %.2f", metrics["scene"], s["confidence"])
    write_json(out_json, metrics)
    return metrics


def _fmt(value) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{value:.3f}"
