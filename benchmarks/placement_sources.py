"""Which render, and which channel, can be placed: for each render source (the splat render
zenith.png, the orthorectified mosaic zenith_ortho.png) and each NCC channel, the score at
the true placement, the best wrong peak more than 5 m from it, and their ratio (> 1: the
truth wins the search).

    .venv/bin/python -m benchmarks.placement_sources V1 V2 --scenes-dir ../shared/data/validation
    .venv/bin/python -m benchmarks.placement_sources synth_density_01 synth_tiny

Needs each scene's results up to footprint.json and zenith_ortho.png
(`snakemake --cores 2 results/<scene>/footprint.json results/<scene>/zenith_ortho.png`).
Appends one record per (scene, source, channel) to benchmarks/results/placement_sources.jsonl.
"""

import argparse
import datetime
import json
import time
from pathlib import Path

import numpy as np

from benchmarks.common import RECORDS, machine, run_files, scene_dir, settings
from wrivinder.config import WorkflowSettings
from wrivinder.dtm.images import resample_tile
from wrivinder.dtm.ncc import MODES, ncc_score_maps
from wrivinder.handoff.footprint_json import FootprintJson
from wrivinder.handoff.zenith_json import ZenithJson
from wrivinder.satellite import load_satellite
from wrivinder.scene import load_ground_truth
from wrivinder.sfm.model import load_reconstruction
from wrivinder.true_placement import true_placement
from wrivinder.world2model import camera_centres
from wrivinder.zenith.png import read_rgba_png

WRONG_BEYOND_M = 5.0


def score_source(tile, rgba, truth, base, work_per_sat, work_gsd, settings, backend) -> dict:
    """Score at the truth, the best score > WRONG_BEYOND_M from it, over the search grid."""
    t0 = time.perf_counter()
    maps = ncc_score_maps(tile, rgba, base, np.arange(settings.rotations) * 360.0 / settings.rotations,
                          settings.scales, backend)
    at_truth = ncc_score_maps(tile, rgba, truth.scale * work_per_sat, [truth.rotation_deg], [1.0], backend)
    cx, cy = (np.asarray(truth.centre_px) * work_per_sat).round().astype(int)
    true_score = float(at_truth.scores[0, 0, cy, cx])
    best = maps.scores.max(axis=(0, 1))
    ys, xs = np.mgrid[0:best.shape[0], 0:best.shape[1]]
    wrong = np.hypot(xs - cx, ys - cy) * work_gsd > WRONG_BEYOND_M
    y, x = np.unravel_index(np.where(wrong, best, -np.inf).argmax(), best.shape)
    y0, x0 = np.unravel_index(best.argmax(), best.shape)
    return {"true_score": true_score, "best_wrong_score": float(best[y, x]),
            "ratio": true_score / float(best[y, x]) if best[y, x] > 0 else float("inf"),
            "best_wrong_distance_m": float(np.hypot(x - cx, y - cy) * work_gsd),
            "search_best_distance_m": float(np.hypot(x0 - cx, y0 - cy) * work_gsd),
            "seconds": time.perf_counter() - t0}


def score_scene(ws: WorkflowSettings, scene: str, root: Path, backends) -> list[dict]:
    run = run_files(scene)
    frame = ZenithJson.read(run.zenith_json).frame
    centres = camera_centres(load_reconstruction(run.sparse))
    sat = load_satellite(root / "satellite.tif")
    photos = [p.name for p in (root / "images").iterdir()]
    truth = true_placement(frame, centres, load_ground_truth(root / "cameras_gt.csv", photos), sat.grid,
                           ws.world2model.ransac_max_error_m)
    dtm = ws.dtm
    gsd = float(np.mean(sat.grid.ground_sampling_distance_m()))
    work_per_sat = gsd / dtm.work_gsd_m
    tile = resample_tile(sat.rgb, work_per_sat)
    sat_per_zen = FootprintJson.read(run.footprint_json).satellite_scale()
    records = []
    for source, png in run.renders().items():
        rgba = read_rgba_png(png)
        base = sat_per_zen * work_per_sat
        for backend in backends:
            r = score_source(tile, rgba, truth, base, work_per_sat, dtm.work_gsd_m, dtm, backend)
            record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene,
                      "source": source, "channel": backend, "coverage": float((rgba[..., 3] > 127).mean()),
                      "footprint_scale_vs_truth": base / work_per_sat / truth.scale, **r, "machine": machine()}
            print(f"{scene:16s} {source:6s} {backend:14s} truth {r['true_score']:.3f}  best wrong "
                  f"{r['best_wrong_score']:.3f} ({r['best_wrong_distance_m']:.0f} m)  ratio {r['ratio']:.3f}  "
                  f"search best {r['search_best_distance_m']:.1f} m from truth  {r['seconds']:.0f} s", flush=True)
            records.append(record)
    return records


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--scenes-dir", type=Path, help="where scenes outside the registry live")
    parser.add_argument("--channels", nargs="+", default=["ncc", "ncc_intensity", "ncc_gradient", "ncc_auto"],
                        choices=list(MODES))
    parser.add_argument("--out", type=Path, default=RECORDS / "placement_sources.jsonl")
    args = parser.parse_args()
    ws = settings()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("a") as out:
        for scene in args.scenes:
            root = args.scenes_dir / scene if args.scenes_dir else scene_dir(scene)
            for record in score_scene(ws, scene, root, args.channels):
                out.write(json.dumps(record) + "\n")


if __name__ == "__main__":
    main()
