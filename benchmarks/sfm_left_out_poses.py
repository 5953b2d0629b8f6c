"""Could the photos the mapper left out be posed against its model? A measurement.

    .venv/bin/python -m benchmarks.sfm_left_out_poses V2 V1 [--work /tmp/sfm_work]

For each photo outside the largest model: its raw (unverified) matches to every registered
photo, lifted to the 3-D points those photos observe, pooled into one 2-D-3-D set (each
3-D point once, for the keypoint that votes for it most); then a calibrated absolute pose
(pycolmap LO-RANSAC + refinement, 8 px) on that set. The mapper's bar is
`sfm.abs_pose_min_num_inliers`. One record per scene goes to
benchmarks/results/sfm_left_out_poses.jsonl with the machine. `--work` keeps each scene's
SfM database (`<work>/<scene>`) and reuses it when there.
"""

import argparse
import datetime
import tempfile
from pathlib import Path

import numpy as np
import pycolmap

from benchmarks.common import append_record, machine, scene_dir
from benchmarks.common import settings as workflow_settings
from wrivinder.sfm.reconstruct import reconstruct

MAX_ERROR_PX = 8.0


def observed_points(image) -> np.ndarray:
    return np.array([p.point3D_id if p.has_point3D() else -1 for p in image.points2D], np.int64)


def pooled_matches(db, query_id, observed: dict) -> dict:
    """query keypoint -> 3-D point, from the raw matches to registered photos (majority vote)."""
    votes = {}
    for image_id, points in observed.items():
        matches = np.asarray(db.read_matches(query_id, image_id)) if db.exists_matches(query_id, image_id) else []
        if len(matches) == 0:
            continue
        ids = points[matches[:, 1]]
        for q, pid in zip(matches[ids >= 0, 0], ids[ids >= 0]):
            votes.setdefault(int(q), {}).setdefault(int(pid), 0)
            votes[int(q)][int(pid)] += 1
    best = {}
    for q, tally in votes.items():
        pid = max(tally, key=tally.get)
        if tally[pid] > best.get(pid, (0, -1))[0]:
            best[pid] = (tally[pid], q)
    return {q: pid for pid, (_, q) in best.items()}


def left_out_poses(database, rec) -> list[dict]:
    db = pycolmap.Database.open(str(database))
    registered = set(rec.reg_image_ids())
    observed = {i: observed_points(rec.image(i)) for i in registered}
    options = pycolmap.AbsolutePoseEstimationOptions()
    options.ransac.max_error = MAX_ERROR_PX
    options.ransac.random_seed = 0
    rows = []
    for image in sorted(db.read_all_images(), key=lambda im: im.name):
        if image.image_id in registered:
            continue
        raw = sum(db.read_matches(image.image_id, j).shape[0] for j in registered
                  if db.exists_matches(image.image_id, j))
        matched = pooled_matches(db, image.image_id, observed)
        inliers = None
        if len(matched) >= 4:
            keypoints = np.asarray(db.read_keypoints(image.image_id))[:, :2].astype(float)
            query = np.array(sorted(matched))
            xyz = np.array([rec.point3D(matched[q]).xyz for q in query])
            pose = pycolmap.estimate_and_refine_absolute_pose(keypoints[query], xyz, rec.cameras[image.camera_id],
                                                              options)
            inliers = None if pose is None else int(np.sum(pose["inlier_mask"]))
        rows.append({"image": image.name, "raw_matches_to_model": int(raw), "pooled_2d3d": len(matched),
                     "pose_inliers": inliers})
    db.close()
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--work", type=Path, help="keep (and reuse) each scene's SfM database here")
    args = parser.parse_args()
    settings = workflow_settings().sfm
    for scene in args.scenes:
        with tempfile.TemporaryDirectory() as tmp:
            work = (args.work / scene) if args.work else Path(tmp)
            if not (work / "models").is_dir():
                work.mkdir(parents=True, exist_ok=True)
                reconstruct(scene_dir(scene) / "images", work, settings)
            models = sorted((pycolmap.Reconstruction(p) for p in (work / "models").iterdir()),
                            key=lambda m: -m.num_reg_images())
            rows = left_out_poses(work / "database.db", models[0])
        posed = [r for r in rows if (r["pose_inliers"] or 0) >= settings.abs_pose_min_num_inliers]
        record = {"scene": scene, "date": datetime.date.today().isoformat(), "machine": machine(),
                  "largest_model": models[0].num_reg_images(), "left_out": len(rows),
                  "posed_at_mapper_bar": len(posed), "mapper_bar": settings.abs_pose_min_num_inliers,
                  "max_error_px": MAX_ERROR_PX, "photos": rows}
        append_record("sfm_left_out_poses.jsonl", record)
        best = max((r["pose_inliers"] or 0 for r in rows), default=0)
        print(f"{scene}: {len(rows)} left out of a {models[0].num_reg_images()}-photo model; pooled 2-D-3-D "
              f"{min((r['pooled_2d3d'] for r in rows), default=0)}-{max((r['pooled_2d3d'] for r in rows), default=0)}, "
              f"best pose {best} inliers; {len(posed)} posed at the mapper's bar ({settings.abs_pose_min_num_inliers})")


if __name__ == "__main__":
    main()
