"""Why photos drop out of SfM: verified neighbours per photo under feature/matching variants.

    .venv/bin/python -m benchmarks.sfm_feature_variants V2 \
        --variant '{}' --variant '{"sift": {"estimate_affine_shape": true}}'

The pairs matched are the photos truly within --radius metres of each other (ground truth
picks them, so that the figure is about features, not pair selection). For each variant:
pairs verified (>= 15 inliers), how many are calibrated (essential matrix) or planar, and
how many photos have no verified neighbour at all ("isolated": no mapper can register
them). Keys: "extraction" (pycolmap FeatureExtractionOptions, e.g. max_image_size), "sift"
(its SiftExtractionOptions), "match" (FeatureMatchingOptions), "msift" (its SiftMatchingOptions).
Records go to benchmarks/results/sfm_feature_variants.jsonl.
"""

import argparse
import datetime
import json
import sqlite3
import tempfile
import time
from pathlib import Path

import numpy as np
import pycolmap

from benchmarks.common import append_record, machine, scene_dir
from wrivinder.exif import read_photo_info
from wrivinder.geodesy import LocalFrame
from wrivinder.ground_truth import scene_ground_truth

CALIBRATED, PLANAR_OR_PANORAMIC = 2, 6  # COLMAP TwoViewGeometry configurations


def true_neighbour_pairs(gt, radius_m: float) -> list[tuple[str, str]]:
    frame = LocalFrame.centred_on(gt["lat"], gt["lon"], gt["alt"])
    xyz = frame.from_wgs84(gt["lat"], gt["lon"], gt["alt"])
    names = list(gt["image"])
    dist = np.linalg.norm(xyz[:, None, :2] - xyz[None, :, :2], axis=2)
    return [(names[i], names[j]) for i in range(len(names)) for j in range(i + 1, len(names)) if dist[i, j] < radius_m]


def verified_graph(database: Path, names) -> dict:
    con = sqlite3.connect(database)
    by_id = dict(con.execute("select image_id, name from images").fetchall())
    degree = {n: 0 for n in names}
    degree_strict = {n: 0 for n in names}
    inliers, configs = [], {}
    for pair_id, rows, config in con.execute("select pair_id, rows, config from two_view_geometries"):
        if rows < 15:
            continue
        a, b = pycolmap.pair_id_to_image_pair(pair_id)
        for name in (by_id[a], by_id[b]):
            degree[name] += 1
            degree_strict[name] += config in (CALIBRATED, PLANAR_OR_PANORAMIC)
        inliers.append(rows)
        configs[str(config)] = configs.get(str(config), 0) + 1
    con.close()
    return {"verified": len(inliers), "median_inliers": float(np.median(inliers)) if inliers else 0.0,
            "configs": configs, "isolated": sum(v == 0 for v in degree.values()),
            "isolated_calibrated_or_planar": sum(v == 0 for v in degree_strict.values()),
            "at_most_2_neighbours": sum(v <= 2 for v in degree.values())}


def run_variant(images: Path, names, pairs, variant: dict, threads: int) -> dict:
    info = read_photo_info(images / names[0])
    with tempfile.TemporaryDirectory(prefix="sfm-variants-") as work:
        database, pairs_file = Path(work) / "database.db", Path(work) / "pairs.txt"
        reader = pycolmap.ImageReaderOptions()
        reader.camera_model = "SIMPLE_RADIAL"
        if info.focal_px is not None:
            reader.camera_params = f"{info.focal_px},{info.width / 2},{info.height / 2},0"
        extraction = pycolmap.FeatureExtractionOptions()
        extraction.num_threads = threads
        extraction.sift.max_num_features = 8192
        for key, value in variant.get("extraction", {}).items():
            setattr(extraction, key, value)
        for key, value in variant.get("sift", {}).items():
            setattr(extraction.sift, key, value)
        t = time.perf_counter()
        pycolmap.extract_features(database, images, image_names=names, camera_mode=pycolmap.CameraMode.SINGLE,
                                  reader_options=reader, extraction_options=extraction, device=pycolmap.Device.cpu)
        features_s = time.perf_counter() - t
        matching = pycolmap.FeatureMatchingOptions()
        matching.num_threads = threads
        for key, value in variant.get("match", {}).items():
            setattr(matching, key, value)
        for key, value in variant.get("msift", {}).items():
            setattr(matching.sift, key, value)
        pairs_file.write_text("".join(f"{a} {b}\n" for a, b in pairs))
        pairing = pycolmap.ImportedPairingOptions()
        pairing.match_list_path = pairs_file
        t = time.perf_counter()
        pycolmap.match_image_pairs(database, matching_options=matching, pairing_options=pairing,
                                   device=pycolmap.Device.cpu)
        matching_s = time.perf_counter() - t
        return {**verified_graph(database, names), "features_s": round(features_s, 1),
                "matching_s": round(matching_s, 1)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene")
    parser.add_argument("--variant", action="append", default=[], help="JSON of option overrides")
    parser.add_argument("--radius", type=float, default=15.0)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    root = scene_dir(args.scene)
    gt, _ = scene_ground_truth(root)
    names = sorted(gt["image"])
    pairs = true_neighbour_pairs(gt, args.radius)
    for text in args.variant or ["{}"]:
        variant = json.loads(text)
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": args.scene,
                  "machine": machine(), "variant": variant, "radius_m": args.radius, "pairs": len(pairs),
                  "command": f"python -m benchmarks.sfm_feature_variants {args.scene} --variant '{text}'",
                  **run_variant(root / "images", names, pairs, variant, args.threads)}
        append_record("sfm_feature_variants.jsonl", record)
        print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
