"""DTM benchmark: how often the placement search puts the zenith render within 3 m and 5
degrees of where the ground truth says it lies, per backend and ablation.

    .venv/bin/python -m benchmarks.dtm_benchmark synth_density_01 synth_density_02 ... [--variants ncc dtm]

Needs each scene's zenith render and footprint (`snakemake --cores 2 results/<scene>/footprint.json`);
the true placement comes from SfM cameras fitted to cameras_gt.csv (World2Model's similarity).
Appends one record per (scene, variant) to benchmarks/results/dtm.jsonl with the machine.
"""

import argparse
import dataclasses
import datetime
import json
import time

import numpy as np

from benchmarks.common import RECORDS, machine, run_files, scene_dir, settings
from wrivinder.config import WorkflowSettings
from wrivinder.dtm.settings import DtmSettings
from wrivinder.dtm.stage import locate
from wrivinder.handoff.footprint_json import FootprintJson
from wrivinder.handoff.zenith_json import ZenithJson
from wrivinder.placement import placement_error
from wrivinder.satellite import load_satellite
from wrivinder.scene import load_ground_truth
from wrivinder.sfm.model import load_reconstruction
from wrivinder.true_placement import true_placement
from wrivinder.world2model import camera_centres
from wrivinder.zenith.png import read_rgba_png

CENTRE_OK_M, ROTATION_OK_DEG = 3.0, 5.0
VARIANTS = {  # name -> overrides of config's dtm section
    "ncc": {"backend": "ncc"},
    "ncc_intensity": {"backend": "ncc_intensity"},
    "ncc_gradient": {"backend": "ncc_gradient"},
    "ncc_all": {"backend": "ncc_all"},
    "ncc_no_rotation_search": {"backend": "ncc", "rotations": 1},
    "ncc_manhattan": {"backend": "ncc", "rotation_prior": "manhattan"},
    # the metric scale off by more than the default +-10 %
    "ncc_scales_20pct": {"backend": "ncc", "scales": [0.8, 0.9, 1.0, 1.1, 1.2]},
    "ncc_gradient_manhattan": {"backend": "ncc_gradient", "rotation_prior": "manhattan"},
    "dtm_manhattan": {"backend": "dtm", "rotation_prior": "manhattan"},
    # at 0.6 m per pixel: the learned matcher's training cost grows with the render's area
    "ncc_0.6m": {"backend": "ncc", "work_gsd_m": 0.6},
    "dtm_0.6m": {"backend": "dtm", "work_gsd_m": 0.6},
    "dtm_0.6m_no_degradation": {"backend": "dtm", "work_gsd_m": 0.6, "train": {"degrade": False}},
    # a user who knows roughly where: a 25 m circle whose centre is 10 m from the truth
    "ncc_prior_25m": {"backend": "ncc", "prior_radius_m": 25.0},
    "dtm_prior_25m": {"backend": "dtm", "prior_radius_m": 25.0},
    "dtm": {"backend": "dtm"},
    "dtm_no_degradation": {"backend": "dtm", "train": {"degrade": False}},
    "dtm_untrained": {"backend": "dtm", "train": {"steps": 0}},
}


PRIOR_OFFSET_M = 10.0


def rough_prior(truth, grid, gsd: float, radius_m: float, seed: int) -> dict:
    """A prior circle around a point PRIOR_OFFSET_M from the true centre, seeded direction."""
    angle = np.random.default_rng(seed).uniform(0, 2 * np.pi)
    centre = np.asarray(truth.centre_px) + PRIOR_OFFSET_M / gsd * np.array([np.cos(angle), np.sin(angle)])
    lon, lat = grid.pixel_to_lonlat([centre[0]], [centre[1]])
    return {"lat": float(lat[0]), "lon": float(lon[0]), "radius_m": radius_m}


def variant_settings(base: DtmSettings, overrides: dict, prior=None) -> DtmSettings:
    """config.yaml's dtm settings with a variant's overrides (``train`` merged into its own)."""
    train = overrides.get("train", {})
    overrides = {k: tuple(v) if isinstance(v, list) else v for k, v in overrides.items()
                 if k not in ("prior_radius_m", "train")}
    if prior is not None:
        overrides["prior"] = prior
    return dataclasses.replace(base, **overrides, train=dataclasses.replace(base.train, **train))


def score_scene(s: WorkflowSettings, scene: str, variants) -> list[dict]:
    run = run_files(scene)
    root = scene_dir(scene)
    frame = ZenithJson.read(run.zenith_json).frame
    centres = camera_centres(load_reconstruction(run.sparse))
    sat = load_satellite(root / "satellite.tif")
    truth = true_placement(frame, centres, load_ground_truth(root / "cameras_gt.csv", list(centres)), sat.grid,
                           s.world2model.ransac_max_error_m)
    rgba = read_rgba_png(run.zenith_png)
    sat_per_zen = FootprintJson.read(run.footprint_json).satellite_scale()
    gsd = float(np.mean(sat.grid.ground_sampling_distance_m()))
    records = []
    for name in variants:
        radius = VARIANTS[name].get("prior_radius_m")
        prior = rough_prior(truth, sat.grid, gsd, radius, s.seed) if radius else None
        dtm = variant_settings(s.dtm, VARIANTS[name], prior)
        t0 = time.perf_counter()
        _, peaks, info = locate(sat.rgb, sat.grid, rgba, sat_per_zen, gsd, dtm)
        seconds = time.perf_counter() - t0
        errors = [placement_error(p.placement, truth, gsd) for p in peaks]
        ok = [e["centre_error_m"] <= CENTRE_OK_M and e["rotation_error_deg"] <= ROTATION_OK_DEG for e in errors]
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene, "variant": name,
                  "settings": dataclasses.asdict(dtm), "truth": truth.as_dict(), "best": peaks[0].as_dict(),
                  **errors[0], "success": ok[0], "first_correct_peak": ok.index(True) if any(ok) else None,
                  "score": peaks[0].score, "second_score": peaks[1].score if len(peaks) > 1 else None,
                  "zenith_coverage": float((rgba[..., 3] > 127).mean()),
                  "training": info.get("training"), "seconds": seconds, "machine": machine()}
        print(f"{scene:18s} {name:24s} centre {errors[0]['centre_error_m']:7.2f} m  rotation "
              f"{errors[0]['rotation_error_deg']:6.1f} deg  {'OK ' if ok[0] else 'bad'}  "
              f"first correct peak {record['first_correct_peak']}  {seconds:6.1f} s", flush=True)
        records.append(record)
    return records


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    args = parser.parse_args()
    s = settings()
    out = RECORDS / "dtm.jsonl"
    out.parent.mkdir(parents=True, exist_ok=True)
    for scene in args.scenes:
        for record in score_scene(s, scene, args.variants):
            with out.open("a") as f:
                f.write(json.dumps(record, default=float) + "\n")


if __name__ == "__main__":
    main()
