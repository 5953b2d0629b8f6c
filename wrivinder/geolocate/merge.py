"""One scene's cameras from every SfM model geolocated on its own, with how far to trust each.

SfM may split a walk into several models; each is placed on the satellite on its own
(splat, renders, search, fine alignment, verdict). A photo registered in two models must
come out at one place, and the photos of a pair verified across two models with many
inliers (``link_min_inliers``; weak pairs across models are mostly look-alikes, see
``sfm.models``) see the same ground, so they must come out close: the median of these
distances decides whether two models agree (``agree_m``). A photo in several models is written once, from the
most trusted. Each model's confidence c is read as the probability that its
placement is right:

- agree:    c_a' = 1 - (1 - c_a)(1 - c_b). Searched on different photos, two wrong
  placements would have to pick the same wrong place of the tile, which is improbable, so
  the placements are taken as independent: wrong only if both are wrong.
- disagree: c_a' = min(c_a, 1 - c_b). They cannot both be right, so a is right at most as
  often as b is wrong. This bound holds without the independence (Bayes under independence
  would keep a 0.9 model that a 0.8 one contradicts at 0.64, still "placed"); a confident
  wrong answer is the worst output, so the conservative bound is used.

applied in turn over the linked pairs, each with the other model's own confidence. A model
with no verified pair to another keeps its own. The verdict follows the confidence
(``min_confidence``); models linked by no pair neither confirm nor contradict each other.

sfm.json + each model's geolocate.json and cameras_model.csv
-> cameras_gps.csv (image,lat,lon,alt,pose,model,posed_by,verdict,confidence), cameras.geojson, models.json
"""

import logging

import numpy as np
import pandas as pd

from ..errors import InputError
from ..evaluation import load_predictions
from ..geodesy import geodesic_distance_m
from ..handoff.geolocate_json import GeolocateJson
from ..handoff.sfm_json import SfmJson
from ..io import write_json
from .cameras import PER_CAMERA_COLUMNS, POSE_COLUMNS, write_cameras_csv, write_cameras_geojson
from .settings import MergeSettings

log = logging.getLogger(__name__)


def confirmed(c_a: float, c_b: float) -> float:
    return 1.0 - (1.0 - c_a) * (1.0 - c_b)


def contradicted(c_a: float, c_b: float) -> float:
    return min(c_a, 1.0 - c_b)


def link_distances(cross_pairs: list[dict], cameras: dict[int, pd.DataFrame],
                   min_inliers: int) -> dict[tuple, list[float]]:
    """(model a, model b) -> placed distances (m) of the photos that link them: a photo in
    both, or a pair verified across them with ``min_inliers`` or more."""
    where = {k: table.set_index("image")[["lat", "lon"]] for k, table in cameras.items()}
    links: dict[tuple, list[float]] = {}
    for pair in cross_pairs:
        (ka, kb), (a, b) = pair["models"], pair["images"]
        if not pair.get("shared") and pair.get("inliers", 0) < min_inliers:
            continue
        if ka not in where or kb not in where or a not in where[ka].index or b not in where[kb].index:
            continue
        pa, pb = where[ka].loc[a], where[kb].loc[b]
        links.setdefault((ka, kb), []).append(float(geodesic_distance_m(pa.lat, pa.lon, pb.lat, pb.lon)))
    return links


def judge_models(own: dict[int, float], links: dict[tuple, list[float]], settings: MergeSettings) -> dict:
    """model -> its confidence after the agreement checks, and the checks themselves."""
    checks = []
    for (ka, kb), distances in sorted(links.items()):
        median = float(np.median(distances))
        checks.append({"models": [ka, kb], "pairs": len(distances), "median_distance_m": median,
                       "agree": median <= settings.agree_m})
    final = dict(own)
    for check in checks:
        ka, kb = check["models"]
        combine = confirmed if check["agree"] else contradicted
        final[ka], final[kb] = combine(final[ka], own[kb]), combine(final[kb], own[ka])
    return {"confidence": final, "checks": checks}


def posed_by(sfm: SfmJson, name: str) -> str:
    """How SfM posed the photo: ``mapper``; ``ground`` after it, on its neighbours' ground; or
    ``top_down`` on top-down views of that ground, the least checked (sfm/top_down.py)."""
    if name in sfm.top_down_posed:
        return "top_down"
    return "ground" if name in sfm.ground_posed else "mapper"


def _read_model(geolocate_json, cameras_csv) -> tuple[GeolocateJson, pd.DataFrame]:
    return GeolocateJson.read(geolocate_json), load_predictions(cameras_csv)


def merge_models(sfm_json, geolocate_jsons, camera_csvs, cameras_out, geojson_out, report_out,
                 settings: MergeSettings) -> dict:
    """``geolocate_jsons`` and ``camera_csvs``: one per geolocated model, in sfm.json's model order."""
    sfm = SfmJson.read(sfm_json)
    indices = sfm.geolocated_models()
    if len(indices) != len(geolocate_jsons) or len(indices) != len(camera_csvs):
        raise InputError(sfm_json, f"lists {len(indices)} geolocated model(s) but {len(geolocate_jsons)} "
                                   f"geolocation(s) were given; rerun from the sfm stage")
    reports, cameras = {}, {}
    for k, gj, csv in zip(indices, geolocate_jsons, camera_csvs):
        reports[k], cameras[k] = _read_model(gj, csv)
    own = {k: reports[k].confidence for k in indices}
    judged = judge_models(own, link_distances(sfm.cross_model_pairs, cameras,
                                                   settings.link_min_inliers), settings)
    verdict = {k: "placed" if judged["confidence"][k] >= settings.min_confidence else "ambiguous" for k in indices}

    rows = [table.assign(model=k, posed_by=table.image.map(lambda name: posed_by(sfm, name)),
                         verdict=verdict[k], confidence=round(judged["confidence"][k], 4))
            for k, table in cameras.items()]
    # a photo in several models: the position from the most trusted of them (the larger on a tie)
    merged = (pd.concat(rows, ignore_index=True).sort_values(["confidence", "model"], ascending=[False, True])
              .drop_duplicates("image").sort_values("image", kind="stable"))
    given = sfm.images_given
    placed = int(merged.loc[merged.verdict == "placed", "image"].nunique())
    primary = indices[0]
    per_model = [{"model": k, "cameras": int(len(cameras[k])), "own_verdict": reports[k].verdict,
                  "own_confidence": own[k], "verdict": verdict[k], "confidence": judged["confidence"][k],
                  "source": reports[k].source, "placement": reports[k].as_dict()["placement"]} for k in indices]
    report = {
        "version": 1,
        "verdict": verdict[primary],
        "confidence": judged["confidence"][primary],
        "source": reports[primary].source,
        "placement": reports[primary].as_dict()["placement"],
        "primary_model": primary,
        "coverage": {"images_given": given, "cameras_written": int(len(merged)),
                     "cameras_placed": placed, "fraction_written": len(merged) / given if given else 0.0,
                     "cameras_posed_on_ground": int(merged.posed_by.isin(["ground", "top_down"]).sum()),
                     "cameras_posed_on_top_down_views": int((merged.posed_by == "top_down").sum()),
                     "fraction_placed": placed / given if given else 0.0,
                     "models_found": sfm.models_found, "min_model_images": sfm.min_model_images},
        "models": per_model,
        "agreement": {"checks": judged["checks"], "agree_m": settings.agree_m,
                      "link_min_inliers": settings.link_min_inliers},
    }
    columns = ["image", "lat", "lon", "alt", *[c for c in POSE_COLUMNS if c in merged.columns], *PER_CAMERA_COLUMNS]
    write_cameras_csv(merged[columns], cameras_out)
    write_cameras_geojson(merged, geojson_out, {"verdict": report["verdict"], "confidence": report["confidence"]})
    write_json(report_out, report)
    for entry in per_model:
        log.info("model %d: %d cameras, %s (own %s %.2f -> %.2f)", entry["model"], entry["cameras"],
                 entry["verdict"].upper(), entry["own_verdict"], entry["own_confidence"], entry["confidence"])
    for check in judged["checks"]:
        log.info("models %d and %d %s: %d verified photo pairs placed %.1f m apart (median; agree within %.0f m)",
                 *check["models"], "AGREE" if check["agree"] else "DISAGREE", check["pairs"],
                 check["median_distance_m"], settings.agree_m)
    log.info("%d of %d photos written, %d in placed models", len(merged), given, placed)
    return report
