"""SfM benchmark: registered fraction, reprojection error, wall time and World2Model per scene.

    .venv/bin/python -m benchmarks.sfm_benchmark synth_density_01 synth_area_01 lund

Runs `snakemake --cores 2 results/<scene>/sfm.json` for each scene (so the workflow's cache
applies), then scores the model against the scene's ground truth (cameras_gt.csv, or EXIF
GPS for real photos) and appends a record with the machine to benchmarks/results/sfm.jsonl.
"""

import argparse
import datetime
import json
import subprocess
import sys

import pycolmap

from benchmarks.common import REPO, append_record, machine, run_files, scene_dir, settings
from wrivinder.ground_truth import scene_ground_truth
from wrivinder.handoff import read_record
from wrivinder.handoff import run_files as workflow
from wrivinder.world2model import camera_centres, world2model


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args()
    s = settings()
    for scene in args.scenes:
        target = workflow.run_files(scene).sfm_json  # results/<scene>/sfm.json, relative to the repository
        subprocess.run([sys.executable, "-m", "snakemake", "--cores", str(args.cores), target], cwd=REPO, check=True)
        run = run_files(scene)
        report = read_record(run.sfm_json, "sfm")
        rec = pycolmap.Reconstruction(run.sparse)
        gt, gt_source = scene_ground_truth(scene_dir(scene))
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene,
                  "machine": machine(), "command": f"python -m benchmarks.sfm_benchmark {scene}",
                  **{k: report[k] for k in ("images_given", "images_registered", "registered_fraction", "points",
                                            "mean_track_length", "mean_reprojection_error_px", "pair_selection",
                                            "pairs", "seconds", "seconds_total")}}
        if gt is not None:
            w2m = world2model(camera_centres(rec), gt, report["images_given"],
                              s.world2model.ransac_max_error_m, s.seed)
            record.update(ground_truth=gt_source, **w2m.as_dict())
        append_record("sfm.jsonl", record)
        print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
