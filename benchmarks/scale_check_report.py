"""What the dtm stage's wide-scale check saw on each run: per render, the best z-score within
the searched band of scales and outside it, their ratio (the verdict disputes the footprint's
scale at geolocate.verdict.scale_dispute_ratio, 1.1) and the check's seconds.

    .venv/bin/python -m benchmarks.scale_check_report V1=results/V1 V2_height_1.1m=/tmp/h11/results/V2

Reads each run folder's dtm.json (written with the check on). Prints a markdown table and
appends one record per (run, render) to benchmarks/results/scale_check.jsonl.
"""

import argparse
import datetime
from pathlib import Path

from benchmarks.common import append_record, git_commit, machine
from wrivinder.handoff import read_record
from wrivinder.handoff.dtm_json import DtmJson
from wrivinder.handoff.run_files import RunFiles


def rows_of(run: str, folder: RunFiles) -> list[dict]:
    dtm = DtmJson.from_dict(read_record(folder.dtm_json, "dtm", ("best",)), folder.dtm_json)
    rows = []
    for source, found in dtm.renders.items():
        check = found.scale_check or {}
        if not check.get("checked"):
            rows.append({"run": run, "source": source, "checked": False})
            continue
        band, out = check["band_best"], check["outside_best"]
        rows.append({"run": run, "source": source, "checked": True,
                     "band_factor": band["scale_factor"], "band_z": band["z"], "band_score": band["score"],
                     "outside_factor": out["scale_factor"], "outside_z": out["z"], "outside_score": out["score"],
                     "z_ratio": check["outside_to_band"], "apart_m": check["apart_m"],
                     "seconds": check.get("seconds")})
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="name=run folder (holding dtm.json)")
    args = parser.parse_args()
    runs = [spec.split("=", 1) for spec in args.runs]
    rows = [r for run, folder in runs for r in rows_of(run, RunFiles(str(Path(folder))))]
    print("| run | render | band best (x, z) | outside best (x, z) | z ratio | apart | seconds |\n"
          "|---|---|---|---|---|---|---|")
    for r in rows:
        if not r["checked"]:
            print(f"| {r['run']} | {r['source']} | – | – | not checked | – | – |")
            continue
        print(f"| {r['run']} | {r['source']} | x{r['band_factor']:.2f}, {r['band_z']:.1f} | "
              f"x{r['outside_factor']:.2f}, {r['outside_z']:.1f} | {r['z_ratio']:.2f} | {r['apart_m']:.0f} m | "
              f"{r['seconds']:.0f} |")
    stamp = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "commit": git_commit(),
             "machine": machine()}
    for r in rows:
        append_record("scale_check.jsonl", {**stamp, **r})


if __name__ == "__main__":
    main()
