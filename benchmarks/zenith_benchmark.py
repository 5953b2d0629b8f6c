"""Vertical, scale and footprint against the truth, per scene with an SfM model.

    .venv/bin/python -m benchmarks.zenith_benchmark synth_density_01 synth_area_01 lund

Needs results/<scene>/sparse (run the sfm rule first). The vertical and the camera-height
scale come from the SfM model alone, as the zenith stage computes them; the truth is the
similarity from SfM centres to the ground truth (synthetic: exact; Lund: EXIF GPS).
Appends to benchmarks/results/zenith.jsonl.
"""

import datetime
import json
import sys
from pathlib import Path

import cv2
import numpy as np
import pycolmap

from benchmarks.common import (
    RECORDS,
    append_record,
    machine,
    run_files,
    scene_dir,
    settings,
)
from wrivinder.geodesy import LocalFrame
from wrivinder.ground_truth import scene_ground_truth
from wrivinder.handoff.footprint_json import FootprintJson
from wrivinder.handoff.zenith_json import ZenithJson
from wrivinder.satellite import load_satellite
from wrivinder.scale import camera_height_prior, scale_from_camera_heights
from wrivinder.sfm.model import camera_poses, sparse_points
from wrivinder.world2model import camera_centres, world2model
from wrivinder.zenith.vertical import camera_up_prior, find_vertical


def angle_deg(a, b):
    return float(np.degrees(np.arccos(np.clip(np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))))


def truth_spread(gt) -> float:
    xyz = LocalFrame.centred_on(gt["lat"], gt["lon"], gt["alt"]).from_wgs84(gt["lat"], gt["lon"], gt["alt"])
    sv = np.linalg.svd(xyz - xyz.mean(0), compute_uv=False)
    return float(sv[1] / sv[0])


def side_by_side(scene, root, gt, truth) -> str:
    """zenith.png beside the satellite resampled onto the same pixels through the true similarity."""
    frame = ZenithJson.read(run_files(scene).zenith_json).frame
    rows, cols = np.mgrid[0:frame.height, 0:frame.width] + 0.5
    model = frame.pixel_to_model(np.c_[cols.ravel(), rows.ravel()])
    local = LocalFrame.centred_on(gt["lat"], gt["lon"], gt["alt"])
    lat, lon, _ = local.to_wgs84(truth.apply(model))
    crop = load_satellite(root / "satellite.tif").sample(lon, lat).reshape(rows.shape + (3,))
    rgba = cv2.cvtColor(cv2.imread(run_files(scene).zenith_png, cv2.IMREAD_UNCHANGED), cv2.COLOR_BGRA2RGBA)
    a = rgba[..., 3:] / 255.0
    render = (rgba[..., :3] * a + 255 * (1 - a)).astype(np.uint8)
    picture = np.concatenate([render, np.full((frame.height, 4, 3), 255, np.uint8), crop], 1)
    name = f"{scene}_zenith_png_vs_satellite.png"
    big = cv2.resize(picture, None, fx=3, fy=3, interpolation=cv2.INTER_NEAREST)
    RECORDS.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(RECORDS / name), cv2.cvtColor(big, cv2.COLOR_RGB2BGR))
    return name


def main():
    s = settings()
    for scene in sys.argv[1:]:
        root = scene_dir(scene)
        run = run_files(scene)
        rec = pycolmap.Reconstruction(run.sparse)
        gt, gt_source = scene_ground_truth(root)
        truth = world2model(camera_centres(rec), gt, len(gt), s.world2model.ransac_max_error_m).similarity
        true_up = truth.rotation.T @ np.array([0.0, 0.0, 1.0])
        xyz, _ = sparse_points(rec)
        R, centres = camera_poses(rec)
        v = find_vertical(xyz, centres, R, np.random.default_rng(s.seed))
        height_m, height_source = camera_height_prior(s.metric.camera_height_m, run.scene_json)
        scale = scale_from_camera_heights(v.camera_heights, height_m, s.metric.height_tolerance)
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene, "machine": machine(),
                  "command": f"python -m benchmarks.zenith_benchmark {scene}", "truth": gt_source,
                  "vertical_method": v.method, "vertical_error_deg": angle_deg(v.up, true_up),
                  "candidate_errors_deg": {k: angle_deg(c, true_up) for k, c in v.candidates.items()},
                  "conditioning": v.conditioning,
                  "angle_to_camera_up_prior_deg": angle_deg(v.up, camera_up_prior(R)),
                  # how well the truth pins the rotation: 2nd/1st singular value of the true positions
                  # (near 0 for a straight walk, whose roll about the street the truth cannot fix)
                  "truth_planarity": truth_spread(gt), "ground_points": int(v.ground_mask.sum()), "points": len(xyz),
                  "scale_est_m_per_unit": scale.metres_per_unit, "scale_true_m_per_unit": truth.scale,
                  "scale_error": scale.metres_per_unit / truth.scale - 1, "scale_spread": scale.spread,
                  "camera_height_m": height_m, "camera_height_source": height_source}
        footprint = Path(run.footprint_json)
        if footprint.is_file():
            fp = FootprintJson.read(footprint)
            record["footprint_W_m"] = fp.width_m
            record["footprint_W_m_true"] = fp.width_m / fp.metres_per_unit * truth.scale
            if (root / "satellite.tif").is_file():
                record["picture"] = side_by_side(scene, root, gt, truth)
        append_record("zenith.jsonl", record)
        print(json.dumps({k: record[k] for k in ("scene", "vertical_method", "vertical_error_deg",
                                                 "candidate_errors_deg", "scale_error",
                                                 "angle_to_camera_up_prior_deg", "truth_planarity")}))


if __name__ == "__main__":
    main()
