"""Where a scene's SfM time goes, piece by piece, in wall and CPU seconds: how near the stage is
to what its CPU work costs on this machine's cores.

    .venv/bin/python -m benchmarks.sfm_cpu_split V2 [--threads 2]

The SfM stage runs once with config.yaml's sfm settings (``wrivinder.sfm.reconstruct``), with a
timer around each piece it calls: the features, the screen and the cheap pass, each round of
grown pairs (its pairs and how many of them verify), the mapping, the ground resection, the
left-out photos' denser features and the top-down pass. A piece whose CPU seconds are near
``--threads`` times its wall seconds keeps every core busy: only less work makes it faster. One
record per scene goes to benchmarks/results/sfm_cpu_split.jsonl.
"""

import argparse
import dataclasses
import datetime
import json
import tempfile
import time
from pathlib import Path

from benchmarks.common import append_record, cpu_clock, git_commit, machine, scene_dir, speed_reference
from benchmarks.common import settings as workflow_settings
from wrivinder.sfm import left_out_features, matching, reconstruct

# (module, function, piece): what is timed, by the name it is called through
PIECES = [(reconstruct, "extract", "features"), (matching, "screen_matches", "screen"),
          (matching, "match_all", "match_all"), (matching, "match_listed", "match_listed"),
          (reconstruct, "map_models", "mapping"), (reconstruct, "pose_left_out", "ground_resection"),
          (left_out_features, "match_listed", "left_out_matching"),
          (reconstruct, "redetect_left_out", "left_out_redetect"), (reconstruct, "pose_on_top_down", "top_down")]


class Timers:
    """Wall and CPU seconds of every call to the PIECES, in order; each listed-pairs call with
    its pairs and, after it, the verified pairs in its database."""

    def __init__(self):
        self.calls, self._originals = [], []

    def __enter__(self):
        for module, name, piece in PIECES:
            original = getattr(module, name)
            self._originals.append((module, name, original))
            setattr(module, name, self._timed(original, piece))
        return self

    def __exit__(self, *exc):
        for module, name, original in reversed(self._originals):
            setattr(module, name, original)

    def _timed(self, function, piece):
        def timed(*args, **kwargs):
            wall, cpu = time.perf_counter(), cpu_clock()[0]
            result = function(*args, **kwargs)
            call = {"piece": piece, "wall_s": round(time.perf_counter() - wall, 2),
                    "cpu_s": round(cpu_clock()[0] - cpu, 2)}
            if function.__name__ == "match_listed":  # (database, pairs, pairs_file, ...)
                database, pairs = args[0], {tuple(sorted(pair)) for pair in args[1]}
                call.update(database=Path(database).name, pairs=len(pairs),
                            verified=len(pairs & matching.verified_pairs(database)))
            self.calls.append(call)
            print(json.dumps(call), flush=True)
            return result
        return timed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    settings = dataclasses.replace(workflow_settings().sfm, threads=args.threads)
    for scene in args.scenes:
        reference = speed_reference(args.threads)
        start = cpu_clock()[0]
        with tempfile.TemporaryDirectory(prefix="sfm-cpu-split-") as work, Timers() as timers:
            run = reconstruct.reconstruct(scene_dir(scene) / "images", Path(work), settings)
        cpu_total = cpu_clock()[0] - start
        wall_total = sum(run.seconds.values())
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene,
                  "commit": git_commit(), "machine": machine(), "threads": args.threads,
                  "command": f"python -m benchmarks.sfm_cpu_split {scene} --threads {args.threads}",
                  "speed_reference_s": reference, "images_in_models": [m.num_reg_images() for m in run.models],
                  "ground_posed": len(run.leaves), "pairs": run.matching.pairs, "seconds": run.seconds,
                  "wall_s": round(wall_total, 1), "cpu_s": round(cpu_total, 1),
                  "cpu_bound_wall_s": round(cpu_total / args.threads, 1), "calls": timers.calls}
        append_record("sfm_cpu_split.jsonl", record)
        print(json.dumps({k: v for k, v in record.items() if k != "calls"}), flush=True)


if __name__ == "__main__":
    main()
