"""Fine alignment benchmark: the geolocate stage with fine alignment on vs off, started from
seeded perturbations of the true placement.

    .venv/bin/python -m benchmarks.fine_alignment_benchmark synth_density_01 synth_density_02 [--trials 24]

Needs each scene's zenith render, footprint, SfM model and splats (`snakemake --cores 2
results/<scene>/footprint.json`) and the scene's satellite.tif + cameras_gt.csv; no dtm.json:
the start placements are the true placement (SfM cameras fitted to cameras_gt.csv, as in
dtm_benchmark.py) moved by a seeded perturbation. Trial k shifts the centre by
OFFSETS_M[(k // 8) % 3] towards compass direction 45 deg x (k % 8) and turns / rescales it by
a seeded draw from +-ROTATIONS_DEG / +-SCALE_CHANGES, so 24 trials cover every
(direction, offset) once.

Per trial the stage itself (`run_geolocate`) runs twice on a dtm.json holding the start
placement, in a temporary folder: once with config.yaml's fine settings (refine_placement,
then correspondences, model -> world similarity, camera GPS) and once with
`fine.backend: none`. Placement errors (centre, rotation, scale against the truth) and the
cameras' mean geolocation error against cameras_gt.csv (wrivinder.evaluation) are recorded for
both, with whether the refinement was accepted and its seconds. An unperturbed reference
(start = truth) is run too. Appends one record per scene to
benchmarks/results/fine_alignment.jsonl with the machine, and prints a summary table.

`--from-dtm` starts instead from the scene's own placement search (results/<scene>/dtm.json,
after `snakemake --cores 2 results/<scene>/dtm.json`): fine alignment on vs off as the
pipeline runs it, one trial per scene.

`--fine-backend B` measures another backend than config.yaml's (dense, ecc, features,
learned); `--fine-weights DIR` gives the learned one its local checkpoint (e.g.
MatchAnything-ELoFTR saved by transformers' save_pretrained).
"""

import argparse
import dataclasses
import datetime
import json
import logging
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.common import RECORDS, machine, run_files, scene_dir, settings
from benchmarks.dtm_benchmark import CENTRE_OK_M, ROTATION_OK_DEG
from wrivinder.config import WorkflowSettings
from wrivinder.evaluation import (
    geolocation_errors,
    load_predictions,
    load_scene_ground_truth,
)
from wrivinder.geolocate.stage import run_geolocate
from wrivinder.handoff.dtm_json import DtmJson
from wrivinder.handoff.run_files import RunFiles
from wrivinder.handoff.zenith_json import ZenithJson
from wrivinder.io import write_json
from wrivinder.placement import Placement, placement_error, wrap_degrees
from wrivinder.satellite import load_satellite
from wrivinder.scene import load_ground_truth
from wrivinder.sfm.model import load_reconstruction
from wrivinder.true_placement import true_placement
from wrivinder.world2model import camera_centres

OFFSETS_M = (1.0, 2.0, 3.0)
DIRECTIONS = 8  # compass directions, 45 degrees apart (0 = north, clockwise)
ROTATIONS_DEG = (2.0, 4.0)  # drawn with a random sign
SCALE_CHANGES = (0.02, 0.04)  # ditto


def perturbations(trials: int, seed: int) -> list[dict]:
    """The seeded start perturbations (the same for every scene)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(trials):
        out.append({"direction_deg": 360.0 / DIRECTIONS * (k % DIRECTIONS),
                    "offset_m": OFFSETS_M[(k // DIRECTIONS) % len(OFFSETS_M)],
                    "rotation_deg": float(rng.choice(ROTATIONS_DEG) * rng.choice([-1, 1])),
                    "scale_change": float(rng.choice(SCALE_CHANGES) * rng.choice([-1, 1]))})
    return out


def perturb(truth: Placement, p: dict, metres_per_sat_px: float) -> Placement:
    """``truth`` moved ``offset_m`` towards ``direction_deg`` (north up: satellite y grows south),
    turned and rescaled."""
    a = np.radians(p["direction_deg"])
    d = p["offset_m"] / metres_per_sat_px * np.array([np.sin(a), -np.cos(a)])
    return Placement((truth.centre_px[0] + d[0], truth.centre_px[1] + d[1]),
                     float(wrap_degrees(truth.rotation_deg + p["rotation_deg"])),
                     truth.scale * (1 + p["scale_change"]), truth.zenith_size)


def camera_error(predicted_csv, gt) -> dict:
    e = geolocation_errors(load_predictions(predicted_csv), gt)
    return {k: e[k] for k in ("evaluated", "mean_m", "p67_m", "median_m", "max_m", "centroid_m")}


class Scene:
    """A scene's inputs, the truth and a runner of the geolocate stage from any start placement."""

    def __init__(self, ws: WorkflowSettings, scene: str, tmp: Path):
        self.run = run = run_files(scene)
        root = scene_dir(scene)
        self.satellite = root / "satellite.tif"
        missing = [p for p in (*map(Path, (run.zenith_png, run.zenith_json, run.footprint_json, run.sparse,
                                           run.splat_ply)), self.satellite, root / "cameras_gt.csv") if not p.exists()]
        if missing:
            raise SystemExit(f"{scene}: missing {', '.join(map(str, missing))} "
                             f"(snakemake --cores 2 results/{scene}/footprint.json)")
        frame = ZenithJson.read(run.zenith_json).frame
        centres = camera_centres(load_reconstruction(run.sparse))
        sat = load_satellite(self.satellite)
        self.truth = true_placement(frame, centres, load_ground_truth(root / "cameras_gt.csv", list(centres)),
                                    sat.grid, ws.world2model.ransac_max_error_m)
        self.gsd = float(np.mean(sat.grid.ground_sampling_distance_m()))  # as dtm_benchmark.py
        self.zenith_size = (frame.width, frame.height)
        self.gt, _ = load_scene_ground_truth(root, root / "cameras_gt.csv")
        self.tmp = tmp

    def geolocate(self, start: Placement, settings) -> tuple[dict, dict]:
        """run_geolocate from ``start``: its report and the cameras' errors."""
        t, run = RunFiles(str(self.tmp)), self.run  # the temporary folder stands for the run's dtm and geolocate
        write_json(t.dtm_json, {"best": start.as_dict()})
        report = run_geolocate(t.dtm_json, {"splat": run.zenith_png}, run.zenith_json, run.footprint_json, run.sparse,
                               run.splat_ply, self.satellite, t.cameras_model_csv, t.geolocate_json, settings)
        return report, camera_error(t.cameras_model_csv, self.gt)

    def trial(self, start: Placement, on, off) -> dict:
        t0 = time.perf_counter()
        report_on, cameras_on = self.geolocate(start, on)
        report_off, cameras_off = self.geolocate(start, off)
        fine = report_on["fine_alignment"]
        refined = Placement.from_dict(report_on["placement"])
        return {"start": start.as_dict(), "placement": refined.as_dict(),
                "before": placement_error(start, self.truth, self.gsd),
                "after": placement_error(refined, self.truth, self.gsd),
                "accepted": fine["accepted"], "reason": fine["reason"], "fine_seconds": fine["seconds"],
                "score_before": fine["score_before"]["score"],
                "score_after": (fine["score_after"] or {}).get("score"), "change": fine["change"],
                "cameras_before": cameras_off, "cameras_after": cameras_on,
                "stage_seconds": {"fine_on": report_on["seconds"], "fine_off": report_off["seconds"]},
                "seconds": time.perf_counter() - t0}


def ok(e: dict) -> bool:
    return e["centre_error_m"] <= CENTRE_OK_M and e["rotation_error_deg"] <= ROTATION_OK_DEG


def summarise(trials: list[dict]) -> dict:
    def col(side, key):
        return np.array([t[side][key] for t in trials], float)

    out = {}
    for side in ("before", "after"):
        c, r, s = col(side, "centre_error_m"), col(side, "rotation_error_deg"), col(side, "scale_ratio")
        cam = np.array([t[f"cameras_{side}"]["mean_m"] for t in trials])
        out[side] = {"centre_median_m": float(np.median(c)), "centre_p90_m": float(np.percentile(c, 90)),
                     "rotation_median_deg": float(np.median(r)), "rotation_p90_deg": float(np.percentile(r, 90)),
                     "scale_error_median": float(np.median(np.abs(s - 1))),
                     "within_3m_5deg": float(np.mean([ok(t[side]) for t in trials])),
                     "camera_mean_error_m": float(np.mean(cam)), "camera_mean_error_median_m": float(np.median(cam))}
    out["accepted"] = float(np.mean([t["accepted"] for t in trials]))
    out["improved_centre"] = float(np.mean(col("after", "centre_error_m") < col("before", "centre_error_m")))
    out["fine_seconds_median"] = float(np.median([t["fine_seconds"] for t in trials]))
    return out


def fine_on_and_off(ws: WorkflowSettings, fine_overrides: dict | None = None):
    """config.yaml's geolocate settings (fine settings overridden by ``fine_overrides``), and
    the same with fine alignment off."""
    base = ws.geolocate
    on = dataclasses.replace(base, fine=dataclasses.replace(base.fine, **(fine_overrides or {})))
    return on, dataclasses.replace(on, fine=dataclasses.replace(on.fine, backend="none"))


def score_scene(ws: WorkflowSettings, scene: str, trials: int, seed: int, fine_overrides: dict) -> dict:
    on, off = fine_on_and_off(ws, fine_overrides)
    with tempfile.TemporaryDirectory(prefix=f"fine_{scene}_") as tmp:
        s = Scene(ws, scene, Path(tmp))
        reference = s.trial(s.truth, on, off)
        print(f"{scene}: truth centre ({s.truth.centre_px[0]:.1f}, {s.truth.centre_px[1]:.1f}) px, rotation "
              f"{s.truth.rotation_deg:.2f} deg; from the truth: "
              f"fine {'accepted' if reference['accepted'] else 'refused'}, moves it "
              f"{reference['after']['centre_error_m']:.2f} m / {reference['after']['rotation_error_deg']:.2f} deg; "
              f"camera mean error {reference['cameras_before']['mean_m']:.3f} m (off) -> "
              f"{reference['cameras_after']['mean_m']:.3f} m (on)", flush=True)
        rows = []
        for k, p in enumerate(perturbations(trials, seed)):
            row = {"trial": k, "perturbation": p, **s.trial(perturb(s.truth, p, s.gsd), on, off)}
            b, a = row["before"], row["after"]
            print(f"  {k:3d} dir {p['direction_deg']:5.1f} {p['offset_m']:.0f} m {p['rotation_deg']:+.0f} deg "
                  f"{p['scale_change']:+.0%}: centre {b['centre_error_m']:5.2f} -> {a['centre_error_m']:5.2f} m, "
                  f"rotation {b['rotation_error_deg']:5.2f} -> {a['rotation_error_deg']:5.2f} deg, scale "
                  f"{b['scale_ratio'] - 1:+.3f} -> {a['scale_ratio'] - 1:+.3f}, "
                  f"{'accepted' if row['accepted'] else 'refused '}, cameras {row['cameras_before']['mean_m']:5.2f} "
                  f"-> {row['cameras_after']['mean_m']:5.2f} m, {row['fine_seconds']:4.1f} s", flush=True)
            rows.append(row)
        truth = s.truth.as_dict()
    return {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene, "trials": trials,
            "seed": seed, "command": f"python -m benchmarks.fine_alignment_benchmark {scene} --trials {trials} "
                                     f"--seed {seed}{_options(fine_overrides)}",
            "settings": dataclasses.asdict(on.fine), "truth": truth, "summary": summarise(rows),
            "reference_from_truth": reference, "results": rows, "machine": machine()}


def score_from_dtm(ws: WorkflowSettings, scene: str, fine_overrides: dict) -> dict:
    """One trial from the scene's own dtm.json placement (what the pipeline does)."""
    on, off = fine_on_and_off(ws, fine_overrides)
    with tempfile.TemporaryDirectory(prefix=f"fine_{scene}_") as tmp:
        s = Scene(ws, scene, Path(tmp))
        start = DtmJson.read(s.run.dtm_json, s.zenith_size).best
        row = s.trial(start, on, off)
        truth = s.truth.as_dict()
    b, a = row["before"], row["after"]
    print(f"| {scene} | {b['centre_error_m']:.2f} m / {b['rotation_error_deg']:.2f} deg / {b['scale_ratio'] - 1:+.1%} "
          f"| {a['centre_error_m']:.2f} m / {a['rotation_error_deg']:.2f} deg / {a['scale_ratio'] - 1:+.1%} "
          f"| {'yes' if row['accepted'] else 'no'} | {row['cameras_before']['mean_m']:.2f} / "
          f"{row['cameras_before']['p67_m']:.2f} | {row['cameras_after']['mean_m']:.2f} / "
          f"{row['cameras_after']['p67_m']:.2f} |", flush=True)
    return {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene, "start": "dtm.json",
            "command": f"python -m benchmarks.fine_alignment_benchmark {scene} --from-dtm{_options(fine_overrides)}",
            "settings": dataclasses.asdict(on.fine), "truth": truth, "result": row, "machine": machine()}


def _options(fine_overrides: dict) -> str:
    names = {"backend": "--fine-backend", "learned_weights": "--fine-weights"}
    return "".join(f" {names[k]} {v}" for k, v in fine_overrides.items())


def print_table(records: list[dict]):
    print("\n| scene | trials | centre median / p90 before (m) | after (m) | rotation median / p90 before (deg) "
          "| after (deg) | median abs. scale error before / after | within 3 m & 5 deg before / after | accepted "
          "| camera mean error before / after (m) | camera error from truth (m) | fine s (median) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in records:
        s, b, a = r["summary"], r["summary"]["before"], r["summary"]["after"]
        ref = r["reference_from_truth"]
        print(f"| {r['scene']} | {r['trials']} | {b['centre_median_m']:.2f} / {b['centre_p90_m']:.2f} "
              f"| {a['centre_median_m']:.2f} / {a['centre_p90_m']:.2f} "
              f"| {b['rotation_median_deg']:.2f} / {b['rotation_p90_deg']:.2f} "
              f"| {a['rotation_median_deg']:.2f} / {a['rotation_p90_deg']:.2f} "
              f"| {b['scale_error_median']:.1%} / {a['scale_error_median']:.1%} "
              f"| {b['within_3m_5deg']:.0%} / {a['within_3m_5deg']:.0%} | {s['accepted']:.0%} "
              f"| {b['camera_mean_error_m']:.2f} / {a['camera_mean_error_m']:.2f} "
              f"| {ref['cameras_before']['mean_m']:.2f} | {s['fine_seconds_median']:.1f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--trials", type=int, default=24, help="start perturbations per scene (default 24)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the rotation / scale draws")
    parser.add_argument("--from-dtm", action="store_true", help="start from results/<scene>/dtm.json (one trial)")
    parser.add_argument("--fine-backend", help="fine.backend to measure instead of config.yaml's")
    parser.add_argument("--fine-weights", help="fine.learned_weights: a local keypoint-matcher checkpoint folder")
    args = parser.parse_args()
    fine_overrides = {k: v for k, v in (("backend", args.fine_backend), ("learned_weights", args.fine_weights)) if v}
    logging.basicConfig(level=logging.WARNING)
    ws = settings()
    out = RECORDS / "fine_alignment.jsonl"
    out.parent.mkdir(parents=True, exist_ok=True)
    if args.from_dtm:
        print("| scene | DTM placement error (centre / rotation / scale) | after fine alignment | accepted "
              "| camera mean / p67 (m), fine off | fine on |\n|---|---|---|---|---|---|")
    records = []
    for scene in args.scenes:
        record = (score_from_dtm(ws, scene, fine_overrides) if args.from_dtm
                  else score_scene(ws, scene, args.trials, args.seed, fine_overrides))
        with out.open("a") as f:
            f.write(json.dumps(record, default=float) + "\n")
        records.append(record)
    if not args.from_dtm:
        print_table(records)


if __name__ == "__main__":
    main()
