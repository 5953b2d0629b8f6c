"""The results table for the scenes a session ran, where the whole nightly table is out of reach.

    .venv/bin/python -m benchmarks.partial_table R1=results/R1 [V1=results/V1 ...] --note "..."

Builds Table 2's columns (wrivinder.results_table, as the results_table rule does) from each
named run folder's metrics.json and writes benchmarks/results/table_partial.md, headed by the
date, the commit, the machine and the note.
"""

import argparse
import datetime
import tempfile
from pathlib import Path

from benchmarks.common import RECORDS, git_commit, machine, registry
from wrivinder.handoff.run_files import RunFiles
from wrivinder.results_table import registry_entry_for_params, run_results_table


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="scene=run folder (holding metrics.json)")
    parser.add_argument("--note", default="")
    args = parser.parse_args()
    runs = dict(run.split("=", 1) for run in args.runs)
    scenes = registry()
    entries = {scene: registry_entry_for_params(scenes.table_entry(scene)) for scene in runs}
    with tempfile.TemporaryDirectory() as tmp:
        run_results_table([RunFiles(str(Path(folder))).metrics_json for folder in runs.values()], entries,
                          Path(tmp) / "t.csv", Path(tmp) / "t.md", Path(tmp) / "t.tex")
        body = (Path(tmp) / "t.md").read_text()
    m = machine()
    header = (f"<!-- made by benchmarks/partial_table.py from each scene's metrics.json -->\n"
              f"{datetime.date.today().isoformat()}, commit {git_commit()}, {m['cpu']} ({m['cores']} cores, "
              f"{m['memory_gib']} GiB). Scenes: {', '.join(runs)}. {args.note}\n\n")
    RECORDS.mkdir(parents=True, exist_ok=True)
    (RECORDS / "table_partial.md").write_text(header + body)
    print(header + body)


if __name__ == "__main__":
    main()
