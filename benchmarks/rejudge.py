"""The verdict of finished runs judged again with the current verdict code and settings, from
the candidates their geolocate stage refined: a change to the verdict is measured on every
run at hand without rerunning the search or the fine alignment.

    .venv/bin/python -m benchmarks.rejudge synth_density_03=results/synth_density_03 [name=folder ...]

A folder holds geolocate.json and dtm.json (a run's results/<scene>, or a folder kept by
off_tile.py --keep). Each candidate is taken with the placement and objective it reached, so
the verdict is the one the geolocate stage would now write. Prints one line per run: old and
new verdict and confidence, the evidence and the doubts. Writes nothing.
"""

import argparse
from pathlib import Path

from benchmarks.common import settings
from wrivinder.geolocate.fine import FineResult
from wrivinder.geolocate.settings import VerdictSettings
from wrivinder.geolocate.verify import Candidate, judge, scale_evidence
from wrivinder.handoff import read_record
from wrivinder.handoff.dtm_json import DtmJson
from wrivinder.handoff.run_files import RunFiles
from wrivinder.placement import Placement


def recorded_candidates(check: dict) -> list[Candidate]:
    """geolocate.json's refined candidates, each at the placement and objective it reached."""
    out = []
    for c in check["candidates"]:
        placed = Placement.from_dict(c["placement"])
        fine = FineResult(placed, placed, "recorded", "recorded", False, "", {"objective": c["objective"]}, None,
                          None, {}, 0.0)
        out.append(Candidate(c["source"], c["rank"], placed, c["search_score"], c["scale_factor"], fine,
                             c.get("found_by", "search"), c.get("seeded_by")))
    return sorted(out, key=lambda c: c.objective, reverse=True)


def rejudge(run: RunFiles, verdict_settings: VerdictSettings) -> dict:
    report = read_record(run.geolocate_json, "geolocate")
    dtm = DtmJson.from_dict(read_record(run.dtm_json, "dtm", ("best",)), run.dtm_json)
    scale_range, disputed = scale_evidence(dtm, verdict_settings.scale_dispute_ratio)
    _, verdict = judge(recorded_candidates(report["placement_check"]), float(report["satellite_gsd_m"]), scale_range,
                       verdict_settings, disputed)
    return {"old": (report["verdict"], report["confidence"]), "new": (verdict["verdict"], verdict["confidence"]),
            "evidence": verdict["evidence"], "doubts": verdict["doubts"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="name=folder (holding geolocate.json and dtm.json)")
    args = parser.parse_args()
    verdict_settings = settings().geolocate.verdict
    for name, folder in (run.split("=", 1) for run in args.runs):
        r = rejudge(RunFiles(str(Path(folder))), verdict_settings)
        e = r["evidence"]
        leads = " ".join(f"{k} {v:.3f}" for k, v in e.get("leads", {}).items())
        print(f"{name:28s} was {r['old'][0]} {r['old'][1]:.2f} -> {r['new'][0]} {r['new'][1]:.2f}  leads {leads}  "
              f"search x{e.get('search_prominence', float('nan')):.3f}  edge {e['scale_at_range_edge']}  "
              f"disputed {e['scale_disputed_by']}  | {'; '.join(r['doubts'])}")


if __name__ == "__main__":
    main()
