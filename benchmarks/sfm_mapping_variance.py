"""SfM mapping variance: how often a pair selection gives a straight model.

    .venv/bin/python -m benchmarks.sfm_mapping_variance synth_area_02 --runs 4 \
        --set exhaustive_max_images=0 --set sequential_overlap=8
    .venv/bin/python -m benchmarks.sfm_mapping_variance V2 --runs 2 \
        --variant '{}' --variant '{"ba_global_ignore_redundant_points": false}'

Multi-threaded incremental mapping is not reproducible, so one SfM run says little about a
pair selection: the same database can give a straight model or a bent one. This extracts
the scene's features once (cached beside the work folder), selects and matches the pairs of
config.yaml's SfM settings with the ``--set`` overrides, then maps ``--runs`` times with
seeds 0, 1, ... and scores each model's World2Model against cameras_gt.csv. Each
``--variant`` (JSON of sfm settings that only the mapping reads) maps the same matched
database, so that mapper options are compared on equal pairs, with their seconds. Appends
one record per variant to benchmarks/results/sfm_variance.jsonl with the machine.
"""

import argparse
import dataclasses
import datetime
import json
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pycolmap
import yaml

from benchmarks.common import RECORDS, machine, scene_dir
from benchmarks.common import settings as workflow_settings
from wrivinder.ground_truth import scene_ground_truth
from wrivinder.scene import check_images
from wrivinder.sfm.features import extract
from wrivinder.sfm.matching import match_scene
from wrivinder.sfm.reconstruct import map_models
from wrivinder.sfm.settings import SfmSettings
from wrivinder.world2model import camera_centres, world2model


def parse_overrides(items) -> dict:
    out = {}
    for item in items or []:
        key, value = item.split("=", 1)
        out[key] = yaml.safe_load(value)
    return out


def features_database(images: Path, names, settings: SfmSettings, cache: Path) -> Path:
    if not cache.exists():
        with tempfile.TemporaryDirectory(dir=cache.parent) as tmp:
            db = Path(tmp) / "features.db"
            extract(db, images, names, settings.camera_model, settings.max_image_size, settings.max_num_features,
                    settings.threads, settings.affine_shape)
            shutil.move(db, cache)
    return cache


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene")
    parser.add_argument("--runs", type=int, default=4)
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", help="an sfm setting to override")
    parser.add_argument("--variant", action="append", metavar="JSON",
                        help="sfm settings for the mapping only (repeatable; default: none)")
    parser.add_argument("--work", default="/tmp/wrivinder_sfm_variance", help="scratch folder (features cached)")
    args = parser.parse_args()
    overrides = parse_overrides(args.set)
    ws = workflow_settings()
    settings = dataclasses.replace(ws.sfm, **overrides)
    root = scene_dir(args.scene)
    images = root / "images"
    names = check_images(images, settings.min_images)
    truth, source = scene_ground_truth(root)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    cache = work / f"{args.scene}_features{'_affine' if settings.affine_shape else ''}.db"
    features = features_database(images, names, settings, cache)
    variants = [json.loads(text) for text in args.variant or ["{}"]]
    with tempfile.TemporaryDirectory(dir=work) as tmp:
        tmp = Path(tmp)
        database = tmp / "database.db"
        shutil.copy(features, database)
        matching = match_scene(names, database, tmp, settings, np.random.default_rng(settings.seed))
        for k, variant in enumerate(variants):
            runs = [map_once(database, images, tmp / f"run{k}_{seed}",
                             dataclasses.replace(settings, **variant, seed=seed), truth, len(names),
                             ws.world2model.ransac_max_error_m) for seed in range(args.runs)]
            for run in runs:
                print(f"{args.scene} {matching.method} ({matching.pairs} pairs) {variant} seed {run['seed']}: "
                      f"{run['registered']}/{len(names)} registered, World2Model {run['world2model_p67_m']:.3f} m, "
                      f"{run['inliers']} inliers, {run['mapping_s']:.0f} s", flush=True)
            command = f"python -m benchmarks.sfm_mapping_variance {args.scene} --runs {args.runs}" + "".join(
                f" --set {item}" for item in args.set or [])
            command += f" --variant '{json.dumps(variant)}'" if variant else ""
            record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": args.scene,
                      "command": command, "overrides": overrides, "mapping_variant": variant,
                      "pair_selection": matching.method, "pairs": matching.pairs, "ground_truth": source,
                      "runs": runs, "machine": machine()}
            out = RECORDS / "sfm_variance.jsonl"
            out.parent.mkdir(parents=True, exist_ok=True)
            with out.open("a") as f:
                f.write(json.dumps(record, default=float) + "\n")


def map_once(database: Path, images: Path, out: Path, settings: SfmSettings, truth, images_given: int,
             max_error_m: float) -> dict:
    """One mapping of the matched ``database`` into ``out``: the largest model against the truth,
    and its seconds."""
    out.mkdir()
    pycolmap.set_random_seed(settings.seed)
    started = time.perf_counter()
    models = map_models(database, images, out, settings)
    seconds = time.perf_counter() - started
    best = max(models.values(), key=lambda m: m.num_reg_images())
    w = world2model(camera_centres(best), truth, images_given, max_error_m)
    residuals = np.array(list(w.residuals_m.values()))
    return {"seed": settings.seed, "registered": best.num_reg_images(), "models": sorted(
        (m.num_reg_images() for m in models.values()), reverse=True), "world2model_p67_m": w.p67_m,
        "all_p67_m": float(np.percentile(residuals, 67)), "max_m": float(residuals.max()), "inliers": w.inliers,
        "mean_reprojection_error_px": best.compute_mean_reprojection_error(), "mapping_s": round(seconds, 1)}


if __name__ == "__main__":
    main()
