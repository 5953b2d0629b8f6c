"""How well the verdict tells right placements from wrong ones, over the runs a session made.

    .venv/bin/python -m benchmarks.verdict_calibration synth_density_04=results/synth_density_04 V1=results/V1 ...

Reads each run folder's metrics.json. Every geolocated SfM model is one placement (its own
verdict, its cameras' mean error against the truth). Issue 12's bar: every placement more
than 10 m off is `ambiguous`, and at least 90 % of those within 3 m are `placed`. Prints the
table and the two shares, and appends one record per placement, with the commit and the
machine, to benchmarks/results/verdict_calibration.jsonl.
"""

import argparse
import datetime
from pathlib import Path

from benchmarks.common import append_record, git_commit, machine
from wrivinder.handoff import read_record
from wrivinder.handoff.run_files import RunFiles

WRONG_M, RIGHT_M = 10.0, 3.0


def placements(scene: str, run: RunFiles) -> list[dict]:
    """One row per geolocated model of the run (a single-model scene gives one)."""
    metrics = read_record(run.metrics_json, "metrics", ("geolocation",))
    geo = metrics["geolocation"]
    models = geo.get("per_model") or [{"model": 0, "verdict": geo.get("verdict"), "mean_m": geo.get("mean_m"),
                                       "cameras": geo.get("evaluated"), "confidence": geo.get("confidence")}]
    return [{"scene": scene, "model": m["model"], "cameras": m.get("cameras"), "mean_m": m.get("mean_m"),
             "verdict": m.get("verdict"), "confidence": m.get("confidence")} for m in models]


def shares(rows: list[dict]) -> dict:
    wrong = [r for r in rows if r["mean_m"] is not None and r["mean_m"] > WRONG_M]
    right = [r for r in rows if r["mean_m"] is not None and r["mean_m"] <= RIGHT_M]
    return {"wrong": len(wrong), "wrong_flagged": sum(r["verdict"] == "ambiguous" for r in wrong),
            "right": len(right), "right_placed": sum(r["verdict"] == "placed" for r in right)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="scene=run folder (holding metrics.json)")
    args = parser.parse_args()
    runs = [run.split("=", 1) for run in args.runs]
    rows = [row for scene, folder in runs for row in placements(scene, RunFiles(str(Path(folder))))]
    print("| scene | model | cameras | mean (m) | verdict | confidence |\n|---|---|---|---|---|---|")
    for r in rows:
        mean = "–" if r["mean_m"] is None else f"{r['mean_m']:.2f}"
        print(f"| {r['scene']} | {r['model']} | {r['cameras']} | {mean} | {r['verdict']} | {r['confidence']} |")
    s = shares(rows)
    print(f"\nplaced > {WRONG_M:g} m off and flagged ambiguous: {s['wrong_flagged']} / {s['wrong']}; "
          f"placed within {RIGHT_M:g} m and not flagged: {s['right_placed']} / {s['right']}")
    stamp = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "commit": git_commit(),
             "machine": machine()}
    for r in rows:
        append_record("verdict_calibration.jsonl", {**stamp, **r})


if __name__ == "__main__":
    main()
