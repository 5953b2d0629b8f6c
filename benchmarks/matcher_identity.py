"""Our matcher (`wrivinder.sfm.descriptor_index`) against pycolmap's on a scene's grown pairs:
the same matches and two-view geometries, and the seconds each takes.

    .venv/bin/python -m benchmarks.matcher_identity V2 [--threads 2]

The scene's features are extracted once with config.yaml's sfm settings and its pairs grown as
the SfM stage grows them (its rounds matched by our matcher). The grown pairs are then matched
again on fresh copies of the features, in one call each: by our matcher and by pycolmap's
`match_image_pairs`, which then builds each photo's index once too, so those seconds compare the
searches alone. Every pair's raw matches and verified geometry are compared with pycolmap's.
One record goes to benchmarks/results/matcher_identity.jsonl.
"""

import argparse
import dataclasses
import datetime
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pycolmap

from benchmarks.common import append_record, cpu_clock, cpu_use, git_commit, machine, scene_dir, speed_reference
from benchmarks.common import settings as workflow_settings
from wrivinder.scene import check_images
from wrivinder.sfm.descriptor_index import IndexMatcher
from wrivinder.sfm.features import extract
from wrivinder.sfm.matching import _matching, _verification, match_scene


def pair_results(database) -> tuple[dict, dict]:
    """pair id -> raw matches, and pair id -> (configuration, inlier matches), as lists."""
    db = pycolmap.Database.open(str(database))
    try:
        matches = {k: np.asarray(m).tolist() for k, m in zip(*db.read_all_matches())}
        ids, geometries = db.read_two_view_geometries()
        verified = {k: (int(g.config), np.asarray(g.inlier_matches).tolist()) for k, g in zip(ids, geometries)}
    finally:
        db.close()
    return matches, verified


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    settings = dataclasses.replace(workflow_settings().sfm, threads=args.threads)
    images = scene_dir(args.scene) / "images"
    names = check_images(images, settings.min_images)
    seconds, cpu, results = {}, {}, {}
    with tempfile.TemporaryDirectory(prefix="matcher-identity-") as tmp:
        work = Path(tmp)
        features = work / "features.db"
        extract(features, images, names, settings.camera_model, settings.max_image_size, settings.max_num_features,
                settings.threads, settings.affine_shape)
        for label in ("stage", "ours", "colmap"):
            shutil.copy(features, work / f"{label}.db")
        (work / "stage").mkdir()
        clock, t = cpu_clock(), time.perf_counter()
        report = match_scene(names, work / "stage.db", work / "stage", settings, np.random.default_rng(settings.seed))
        seconds["stage_matching"], cpu["stage_matching"] = time.perf_counter() - t, cpu_use(clock)
        listed = work / "grown_pairs.txt"
        listed.write_text("".join((work / "stage" / f"pairs{k}.txt").read_text() for k in range(1, report.rounds + 1)))
        pairs = [tuple(line.split()) for line in listed.read_text().splitlines()]
        clock, t = cpu_clock(), time.perf_counter()
        matcher = IndexMatcher(work / "ours.db", settings.threads)
        matcher.match(pairs, work / "ours_pairs.txt", _verification(settings.seed))
        seconds["ours_one_call"], cpu["ours_one_call"] = time.perf_counter() - t, cpu_use(clock)
        pairing = pycolmap.ImportedPairingOptions()
        pairing.match_list_path = listed
        clock, t = cpu_clock(), time.perf_counter()
        pycolmap.match_image_pairs(work / "colmap.db", matching_options=_matching(settings.threads),
                                   pairing_options=pairing, verification_options=_verification(settings.seed),
                                   device=pycolmap.Device.cpu)
        seconds["colmap_one_call"], cpu["colmap_one_call"] = time.perf_counter() - t, cpu_use(clock)
        for label in ("stage", "ours", "colmap"):
            results[label] = pair_results(work / f"{label}.db")
    keys = set().union(*(set(matches) | set(verified) for matches, verified in results.values()))
    colmap_matches, colmap_verified = results["colmap"]

    def differing(label: str) -> list:
        matches, verified = results[label]
        return sorted(k for k in keys if matches.get(k) != colmap_matches.get(k)
                      or verified.get(k) != colmap_verified.get(k))

    record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "commit": git_commit(),
              "command": f"python -m benchmarks.matcher_identity {args.scene} --threads {args.threads}",
              "scene": args.scene, "pairs": len(pairs), "rounds": report.rounds,
              "verified": {label: sum(len(m) > 0 for _, m in verified.values())
                           for label, (_, verified) in results.items()},
              "pairs_differing_from_colmap": {label: len(differing(label)) for label in ("stage", "ours")},
              "differing_pairs": [list(pycolmap.pair_id_to_image_pair(k)) for k in differing("ours")[:10]],
              "seconds": {k: round(v, 1) for k, v in seconds.items()}, "cpu": cpu,
              "speed_reference_s": speed_reference(args.threads), "machine": machine()}
    print(record)
    append_record("matcher_identity.jsonl", record)


if __name__ == "__main__":
    main()
