"""SfM benchmark: registered fraction, reprojection error, wall time and World2Model per scene.

    .venv/bin/python benchmarks/sfm_benchmark.py synth_density_01 synth_area_01 lund

Runs `snakemake --cores 2 results/<scene>/sfm.json` for each scene (so the workflow's cache
applies), then scores the model against the scene's ground truth (cameras_gt.csv, or EXIF
GPS for real photos) and appends a record with the machine to benchmarks/results/sfm.jsonl.
"""

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import cv2  # noqa: F401
import pycolmap
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from wrivinder.config import scene_root  # noqa: E402
from wrivinder.ground_truth import scene_ground_truth  # noqa: E402
from wrivinder.io import read_json  # noqa: E402
from wrivinder.world2model import camera_centres, world2model  # noqa: E402


def scene_dir(config: dict, scene: str) -> Path:
    """The scene folder as the workflow sees it when run from the repository root."""
    root = scene_root(config, scene, REPO)
    return root if root.is_absolute() else REPO / root


def machine() -> dict:
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor())
    mem_gib = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2 ** 30
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_gib": round(mem_gib, 1), "python": platform.python_version(),
            "pycolmap": pycolmap.__version__}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args()
    config = yaml.safe_load((REPO / "config.yaml").read_text())
    out = REPO / "benchmarks" / "results" / "sfm.jsonl"
    out.parent.mkdir(parents=True, exist_ok=True)
    for scene in args.scenes:
        target = f"results/{scene}/sfm.json"
        subprocess.run([sys.executable, "-m", "snakemake", "--cores", str(args.cores), target], cwd=REPO, check=True)
        report = read_json(REPO / target)
        rec = pycolmap.Reconstruction(REPO / "results" / scene / "sparse")
        gt, gt_source = scene_ground_truth(scene_dir(config, scene))
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene,
                  "machine": machine(), "command": f"python benchmarks/sfm_benchmark.py {scene}",
                  **{k: report[k] for k in ("images_given", "images_registered", "registered_fraction", "points",
                                            "mean_track_length", "mean_reprojection_error_px", "pair_selection",
                                            "pairs", "seconds", "seconds_total")}}
        if gt is not None:
            w2m = world2model(camera_centres(rec), gt, report["images_given"],
                              config["world2model"]["ransac_max_error_m"], config["seed"])
            record.update(ground_truth=gt_source, **w2m.as_dict())
        with out.open("a") as fh:
            fh.write(json.dumps(record) + "\n")
        print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
