"""Mapping with and without points seen by two photos only, on the same matched photos.

    .venv/bin/python -m benchmarks.sfm_two_view_tracks synth_area_02 V2 ... [--threads 2]

The photos are extracted and matched once (`wrivinder.sfm.reconstruct.match_photos`, config.yaml's
sfm settings), then mapped and posed twice from copies of that database: with two-view tracks and
without them. The record says which of the two the rule picks
(`wrivinder.sfm.reconstruct.keeps_two_view_tracks`: the scene's size and the fewest verified
partners of a matched photo decide) and, per side, the models' photos, World2Model
p67 and max against the scene's truth, the photos posed on the ground, and the mapping seconds and
CPU seconds. One record per scene goes to benchmarks/results/sfm_two_view_tracks.jsonl.
"""

import argparse
import dataclasses
import datetime
import json
import shutil
import tempfile
from pathlib import Path

from benchmarks.common import append_record, cpu_clock, cpu_use, git_commit, machine, scene_dir
from benchmarks.common import settings as workflow_settings
from benchmarks.sfm_vs_defaults import score_models
from wrivinder.ground_truth import scene_ground_truth
from wrivinder.sfm.matching import fewest_partners, partner_counts
from wrivinder.sfm.reconstruct import keeps_two_view_tracks, map_and_pose, match_photos

SIDES = {"with": {"two_view_tracks": True, "two_view_tracks_below_partners": 10 ** 9},
         "without": {"two_view_tracks": False}}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    ws = workflow_settings()
    settings = dataclasses.replace(ws.sfm, threads=args.threads)
    for scene in args.scenes:
        root = scene_dir(scene)
        gt, gt_source = scene_ground_truth(root)
        with tempfile.TemporaryDirectory(prefix="sfm-two-view-") as work:
            (Path(work) / "matched").mkdir()
            matched = match_photos(root / "images", Path(work) / "matched", settings)
            partners = partner_counts(matched.verified, matched.names)
            record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene,
                      "machine": machine(), "commit": git_commit(),
                      "command": f"python -m benchmarks.sfm_two_view_tracks {scene}", "ground_truth": gt_source,
                      "images_given": len(matched.names), "verified_pairs": len(matched.verified),
                      "photos_without_partner": sum(n == 0 for n in partners.values()),
                      "fewest_partners": fewest_partners(partners),
                      "photos_with_3_partners_or_fewer": sum(0 < n <= 3 for n in partners.values()),
                      "below_partners": settings.two_view_tracks_below_partners,
                      "dropped_from_images": settings.two_view_tracks_dropped_from_images,
                      "rule_keeps": keeps_two_view_tracks(partners, settings),
                      "seconds_before_mapping": matched.seconds}
            for side, overrides in SIDES.items():
                side_work = Path(work) / side
                side_work.mkdir()
                shutil.copy(matched.database, side_work / "database.db")
                clock = cpu_clock()
                run = map_and_pose(dataclasses.replace(matched, database=side_work / "database.db"), side_work,
                                   dataclasses.replace(settings, **overrides))
                leaves = {leaf.image for leaf in run.leaves}
                record[side] = {"models": score_models(run.models, gt, len(matched.names), settings.min_images,
                                                       ws.world2model.ransac_max_error_m, ws.seed, leaves),
                                "ground_posed": len(leaves),
                                "seconds": {k: v for k, v in run.seconds.items() if k not in matched.seconds},
                                **cpu_use(clock)}
        append_record("sfm_two_view_tracks.jsonl", record)
        print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
