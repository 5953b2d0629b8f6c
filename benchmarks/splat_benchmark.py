"""Splat benchmark: held-out PSNR/SSIM, training time and peak memory, and a top-down
(orthographic) render of the trained splats beside the satellite crop of the same place.

    .venv/bin/python -m benchmarks.splat_benchmark synth_density_01

Runs `snakemake --cores 2 results/<scene>/splat.json`. The top-down view needs the true
vertical, taken here from the ground truth (SfM centres -> cameras_gt.csv similarity); the
pipeline's own zenith stage estimates it without ground truth. Appends a record to
benchmarks/results/splat.jsonl and writes benchmarks/results/<scene>_zenith_vs_satellite.png.
"""

import argparse
import datetime
import json
import subprocess
import sys

import cv2
import numpy as np
import pycolmap
import torch

from benchmarks.common import RECORDS, REPO, append_record, machine, run_files, scene_dir
from wrivinder.geodesy import LocalFrame
from wrivinder.ground_truth import scene_ground_truth
from wrivinder.handoff import read_record
from wrivinder.handoff import run_files as workflow
from wrivinder.satellite import load_satellite
from wrivinder.splat.ply import read_ply
from wrivinder.splat.rasterize import Camera, rasterize
from wrivinder.splat.sh import sh_to_rgb
from wrivinder.world2model import camera_centres, world2model


def zenith_vs_satellite(scene, gsd_m, out_png, half_m=25.0):
    root = scene_dir(scene)
    run = run_files(scene)
    rec = pycolmap.Reconstruction(run.sparse)
    gt, _ = scene_ground_truth(root)
    w2m = world2model(camera_centres(rec), gt, len(gt), 1.0)
    frame = LocalFrame.centred_on(gt["lat"], gt["lon"], gt["alt"])
    sim = w2m.similarity  # local metric = s R model + t
    cloud = read_ply(run.splat_ply)
    means = torch.tensor(cloud.means)
    # the camera looks straight down in the local frame: x east, y south (image rows), z down
    cam_from_local = np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]])
    centre = frame.from_wgs84(gt["lat"], gt["lon"], gt["alt"]).mean(0)
    eye = np.array([centre[0], centre[1], 30.0])
    R = cam_from_local @ sim.rotation  # model -> camera, up to the scale s
    viewmat = np.eye(4)
    viewmat[:3, :3] = sim.scale * R
    viewmat[:3, 3] = cam_from_local @ (sim.translation - eye)
    n = int(2 * half_m / gsd_m)
    K = torch.tensor([[1 / gsd_m, 0, n / 2], [0, 1 / gsd_m, n / 2], [0, 0, 1]], dtype=torch.float32)
    cam = Camera(torch.tensor(viewmat, dtype=torch.float32), K, n, n, "ortho")
    # scale the Gaussians into metres too, so the ortho camera's scales are consistent
    log_scales = torch.tensor(cloud.log_scales)
    colors = sh_to_rgb(torch.tensor(cloud.sh), torch.tensor([[0.0, 0.0, -1.0]]).expand(len(means), 3) @ torch.tensor(
        sim.rotation, dtype=torch.float32), 0)
    with torch.no_grad():
        rgb, alpha, _, _ = rasterize(means, torch.tensor(cloud.quats), log_scales, torch.tensor(cloud.logit_opacities),
                                     colors, cam, background=torch.ones(3))
    render = (rgb.clamp(0, 1).numpy() * 255).astype(np.uint8)
    xs = centre[0] + (np.arange(n) + 0.5 - n / 2) * gsd_m
    ys = centre[1] - (np.arange(n) + 0.5 - n / 2) * gsd_m
    gx, gy = np.meshgrid(xs, ys)
    lat, lon, _ = frame.to_wgs84(np.c_[gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    crop = load_satellite(root / "satellite.tif").sample(lon, lat).reshape(n, n, 3)
    side = np.concatenate([render, np.full((n, 8, 3), 255, np.uint8), crop], 1)
    cv2.imwrite(str(out_png), cv2.cvtColor(side, cv2.COLOR_RGB2BGR))
    return float(alpha.mean())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    args = parser.parse_args()
    out = RECORDS
    out.mkdir(parents=True, exist_ok=True)
    for scene in args.scenes:
        subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", workflow.run_files(scene).splat_json],
                       cwd=REPO, check=True)
        report = read_record(run_files(scene).splat_json, "splat")
        png = out / f"{scene}_zenith_vs_satellite.png"
        coverage = zenith_vs_satellite(scene, 0.1, png)
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene, "machine": machine(),
                  "command": f"python -m benchmarks.splat_benchmark {scene}",
                  **{k: report[k] for k in ("iterations", "gaussians", "initial_gaussians", "train", "held_out",
                                            "resolution", "seconds", "peak_memory_mib")},
                  "zenith_preview": png.name, "zenith_coverage": coverage}
        append_record("splat.jsonl", record)
        print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
