"""SfM mapping variance: how often a pair selection gives a straight model.

    .venv/bin/python -m benchmarks.sfm_mapping_variance synth_area_02 --runs 4 \
        --set exhaustive_max_images=0 --set sequential_overlap=8

Multi-threaded incremental mapping is not reproducible, so one SfM run says little about a
pair selection: the same database can give a straight model or a bent one. This extracts
the scene's features once (cached beside the work folder), selects and matches the pairs of
config.yaml's SfM settings with the ``--set`` overrides, then maps ``--runs`` times with
seeds 0, 1, ... and scores each model's World2Model against cameras_gt.csv. Appends one
record to benchmarks/results/sfm_variance.jsonl with the machine.
"""

import argparse
import dataclasses
import datetime
import json
import shutil
import tempfile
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
    parser.add_argument("--work", default="/tmp/wrivinder_sfm_variance", help="scratch folder (features cached)")
    args = parser.parse_args()
    overrides = parse_overrides(args.set)
    settings = dataclasses.replace(workflow_settings().sfm, **overrides)
    root = scene_dir(args.scene)
    images = root / "images"
    names = check_images(images, settings.min_images)
    truth, source = scene_ground_truth(root)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    cache = work / f"{args.scene}_features{'_affine' if settings.affine_shape else ''}.db"
    features = features_database(images, names, settings, cache)
    runs = []
    with tempfile.TemporaryDirectory(dir=work) as tmp:
        tmp = Path(tmp)
        database = tmp / "database.db"
        shutil.copy(features, database)
        matching = match_scene(names, database, tmp, settings, np.random.default_rng(settings.seed))
        for seed in range(args.runs):
            out = tmp / f"run{seed}"
            out.mkdir()
            pycolmap.set_random_seed(seed)
            models = map_models(database, images, out, dataclasses.replace(settings, seed=seed))
            best = max(models.values(), key=lambda m: m.num_reg_images())
            w = world2model(camera_centres(best), truth, len(names), 5.0)
            runs.append({"seed": seed, "registered": best.num_reg_images(), "world2model_p67_m": w.p67_m,
                         "inliers": w.inliers, "mean_reprojection_error_px": best.compute_mean_reprojection_error()})
            print(f"{args.scene} {matching.method} ({matching.pairs} pairs) seed {seed}: "
                  f"{best.num_reg_images()}/{len(names)} registered, World2Model {w.p67_m:.3f} m, {w.inliers} inliers",
                  flush=True)
    command = f"python -m benchmarks.sfm_mapping_variance {args.scene} --runs {args.runs}" + "".join(
        f" --set {item}" for item in args.set or [])
    record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": args.scene, "command": command,
              "overrides": overrides, "pair_selection": matching.method, "pairs": matching.pairs,
              "ground_truth": source, "runs": runs, "machine": machine()}
    out = RECORDS / "sfm_variance.jsonl"
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("a") as f:
        f.write(json.dumps(record, default=float) + "\n")


if __name__ == "__main__":
    main()
