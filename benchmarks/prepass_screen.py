"""Which pairs the cheap pass's screen keeps, and what it costs: per scene, the cheap pass on every
pair against the screen on fewer features (``wrivinder.sfm.matching.screened_pairs``).

    .venv/bin/python -m benchmarks.prepass_screen V2 synth_area_02 [--screen 256 384 511 512] [--threads 2]

For each scene the photos are extracted as the SfM stage does (config.yaml's sfm settings), the
cheap pass matches every pair on each photo's ``prepass_features`` largest-scale features (the
pairs it verifies are what the screen must keep), and each screen feature count matches every
pair once: its seconds, and for each minimum of matches, how many pairs it keeps and how many of
the cheap pass's verified pairs are among them. One record per scene goes to
benchmarks/results/prepass_screen.jsonl.
"""

import argparse
import dataclasses
import datetime
import tempfile
import time
from pathlib import Path

from benchmarks.common import append_record, git_commit, machine, scene_dir
from benchmarks.common import settings as workflow_settings
from wrivinder.scene import check_images
from wrivinder.sfm.features import extract
from wrivinder.sfm.matching import match_all, screen_matches, verified_pairs, write_reduced_database
from wrivinder.sfm.pairs import exhaustive_pairs

MIN_MATCHES = (1, 2, 3, 4)


def screen_scene(scene: str, screens: list[int], threads: int) -> dict:
    sfm = dataclasses.replace(workflow_settings().sfm, threads=threads)
    images = scene_dir(scene) / "images"
    names = check_images(images, sfm.min_images)
    with tempfile.TemporaryDirectory(prefix="prepass-screen-") as work_dir:
        work = Path(work_dir)
        database = work / "database.db"
        extract(database, images, names, sfm.camera_model, sfm.max_image_size, sfm.max_num_features, threads,
                sfm.affine_shape)
        reduced = work / "prepass.db"
        write_reduced_database(database, reduced, sfm.prepass_features)
        start = time.perf_counter()
        match_all(reduced, threads, sfm.seed)
        whole_s = time.perf_counter() - start
        verified = verified_pairs(reduced)
        rows = []
        for features in screens:
            start = time.perf_counter()
            counts = screen_matches(database, work, dataclasses.replace(sfm, prepass_screen_features=features))
            seconds = time.perf_counter() - start
            rows.append({"screen_features": features, "seconds": round(seconds, 1), "by_min_matches": [
                {"min_matches": n, "pairs_kept": len(keep := {pair for pair, m in counts.items() if m >= n}),
                 "verified_kept": len(verified & keep)} for n in MIN_MATCHES]})
    return {"scene": scene, "photos": len(names), "pairs": len(exhaustive_pairs(names)),
            "prepass_features": sfm.prepass_features, "prepass_seconds": round(whole_s, 1),
            "prepass_verified": len(verified), "screens": rows}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--screen", type=int, nargs="+", default=[256, 384, 511, 512])
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    for scene in args.scenes:
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "machine": machine(),
                  "commit": git_commit(), "command": f"python -m benchmarks.prepass_screen {scene}",
                  **screen_scene(scene, args.screen, args.threads)}
        print(record, flush=True)
        append_record("prepass_screen.jsonl", record)


if __name__ == "__main__":
    main()
