"""Our SfM against plain pycolmap defaults on the same photos, in the same run.

    .venv/bin/python -m benchmarks.sfm_vs_defaults V2 lund V1 [--only ours|defaults] [--sfm key=value ...]

Plain defaults: SIFT as pycolmap ships it, exhaustive matching, the incremental mapper with
its default options. Ours: `wrivinder.sfm.reconstruct` with config.yaml's sfm settings.
For each, every model the mapper kept: photos registered and World2Model p67 against the
scene's ground truth, plus the seconds per step, the CPU seconds and the share of the machine's
time its host stole (a shared VM's speed varies; see benchmarks.common.cpu_use) and the
machine's speed that day (benchmarks.common.speed_reference). One record per
scene and side is appended to benchmarks/results/sfm_vs_defaults.jsonl with the machine.
"""

import argparse
import dataclasses
import datetime
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import pycolmap
import yaml

from benchmarks.common import append_record, cpu_clock, cpu_use, machine, scene_dir, speed_reference
from benchmarks.common import settings as workflow_settings
from wrivinder.ground_truth import scene_ground_truth
from wrivinder.scene import check_images
from wrivinder.sfm.reconstruct import reconstruct
from wrivinder.world2model import camera_centres, world2model


def plain_defaults(images_dir: Path, work: Path, threads: int) -> tuple[list, dict]:
    """pycolmap's defaults end to end (threads set, nothing else)."""
    database, seconds = work / "database.db", {}
    names = check_images(images_dir, 3)
    extraction = pycolmap.FeatureExtractionOptions()
    extraction.num_threads = threads
    t = time.perf_counter()
    pycolmap.extract_features(database, images_dir, image_names=names, extraction_options=extraction,
                              device=pycolmap.Device.cpu)
    seconds["features"] = time.perf_counter() - t
    matching = pycolmap.FeatureMatchingOptions()
    matching.num_threads = threads
    t = time.perf_counter()
    pycolmap.match_exhaustive(database, matching_options=matching, device=pycolmap.Device.cpu)
    seconds["matching"] = time.perf_counter() - t
    options = pycolmap.IncrementalPipelineOptions()
    options.num_threads = threads
    (work / "models").mkdir()
    t = time.perf_counter()
    models = pycolmap.incremental_mapping(database, images_dir, work / "models", options)
    seconds["mapping"] = time.perf_counter() - t
    return sorted(models.values(), key=lambda m: -m.num_reg_images()), seconds


def score_models(models, gt, images_given: int, min_images: int, max_error_m: float, seed: int,
                 leaves=()) -> list[dict]:
    """Photos and World2Model p67 (all residuals, not the 67 %-registered rule) per model, with
    the residual of each photo in ``leaves`` (names posed on the ground after the mapping)."""
    out = []
    for model in models:
        if model.num_reg_images() < min_images:
            continue
        row = {"images": model.num_reg_images()}
        if gt is not None:
            try:
                w2m = world2model(camera_centres(model), gt, images_given, max_error_m, seed)
                residuals = np.array(list(w2m.residuals_m.values()))
                row.update(p67_m=float(np.percentile(residuals, 67)), max_m=float(residuals.max()),
                           inliers=w2m.inliers)
                posed = {name: r for name, r in w2m.residuals_m.items() if name in leaves}
                if posed:
                    row["ground_posed_residual_m"] = posed
            except ValueError as err:  # too few photos with truth, or no similarity fits
                row.update(p67_m=None, note=str(err))
        out.append(row)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--only", choices=["ours", "defaults"])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--sfm", action="append", default=[], metavar="KEY=VALUE",
                        help="an sfm setting of ours other than config.yaml's (VALUE in YAML)")
    args = parser.parse_args()
    ws = workflow_settings()
    overrides = {key: yaml.safe_load(value) for key, value in (item.split("=", 1) for item in args.sfm)}
    settings = dataclasses.replace(ws.sfm, threads=args.threads, **overrides)
    extra = "".join(f" --sfm {item}" for item in args.sfm)
    for scene in args.scenes:
        root = scene_dir(scene)
        gt, gt_source = scene_ground_truth(root)
        images_given = len(check_images(root / "images", settings.min_images))
        for side in ("ours", "defaults"):
            if args.only not in (None, side):
                continue
            reference = speed_reference(args.threads)
            clock = cpu_clock()
            with tempfile.TemporaryDirectory(prefix="sfm-vs-defaults-") as work:
                if side == "ours":
                    run = reconstruct(root / "images", Path(work), settings)
                    models, seconds = run.models, run.seconds
                    leaves = {leaf.image for leaf in run.leaves}
                    pairs = {"pairs": run.matching.pairs, "pair_selection": run.matching.method,
                             "pair_rounds": run.matching.rounds, "ground_posed": len(leaves)}
                else:
                    models, seconds = plain_defaults(root / "images", Path(work), args.threads)
                    leaves, pairs = set(), {"pair_selection": "exhaustive"}
            used = cpu_use(clock)
            scored = score_models(models, gt, images_given, settings.min_images,
                                  ws.world2model.ransac_max_error_m, ws.seed, leaves)
            command = f"python -m benchmarks.sfm_vs_defaults {scene} --only {side}{extra if side == 'ours' else ''}"
            record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene, "side": side,
                      "machine": machine(), "command": command,
                      "sfm_overrides": overrides if side == "ours" else {},
                      "images_given": images_given, "ground_truth": gt_source,
                      "largest_fraction": scored[0]["images"] / images_given if scored else 0.0,
                      "models": scored, **pairs, "seconds": seconds, "seconds_total": sum(seconds.values()), **used,
                      "speed_reference_s": reference}
            append_record("sfm_vs_defaults.jsonl", record)
            print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
