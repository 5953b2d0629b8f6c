"""How right the photos posed on top-down views of the ground are, and how often a photo is posed
wrong: the scene's own left-out photos, and registered photos taken out of the model and posed again.

    .venv/bin/python -m benchmarks.sfm_top_down V2 [--every 5] [--threads 2]

The scene's SfM runs once with config.yaml's sfm settings but no top-down pass
(`sfm.top_down_views: false`). Then, against the scene's truth (World2Model's similarity, fitted
on the model as it was):
- the photos still left out are posed on top-down views (`wrivinder.sfm.top_down`): each one's
  distance from its true position;
- every ``--every``-th photo the mapper registered is taken out of a copy of the model and posed
  on top-down views again, as if it had been left out: how many are posed, and how far from the
  truth; once with its verified pairs with the model checking its pose, and once without that
  check, as for a left-out photo with no verified pair (V2's IMG_0050, 0102 and 0134).
One record per scene goes to benchmarks/results/sfm_top_down.jsonl.
"""

import argparse
import dataclasses
import datetime
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import pycolmap

from benchmarks.common import append_record, cpu_clock, cpu_use, git_commit, machine, scene_dir
from benchmarks.common import settings as workflow_settings
from wrivinder.ground_truth import scene_ground_truth
from wrivinder.sfm.left_out_features import match_counts
from wrivinder.sfm.reconstruct import reconstruct
from wrivinder.sfm.top_down import pose_on_top_down
from wrivinder.world2model import camera_centres, world2model


def truth_errors(model, names, w2m, gt) -> dict:
    """Metres from the truth of the named photos' centres in ``model``."""
    rows = gt.set_index("image")
    out = {}
    for name in names:
        image = model.find_image_with_name(name)
        if image is None or not image.has_pose or name not in rows.index:
            continue
        centre = w2m.similarity.apply(np.asarray(image.projection_center())[None])[0]
        truth = w2m.frame.from_wgs84(rows.loc[[name], "lat"].to_numpy(), rows.loc[[name], "lon"].to_numpy(),
                                     rows.loc[[name], "alt"].to_numpy())[0]
        out[name] = round(float(np.linalg.norm(centre - truth)), 3)
    return out


def summary(errors: list[float], tried: int) -> dict:
    e = np.array(errors)
    return {"tried": tried, "posed": len(e), "median_m": float(np.median(e)) if len(e) else None,
            "p90_m": float(np.percentile(e, 90)) if len(e) else None, "max_m": float(e.max()) if len(e) else None,
            "over_0_5_m": int((e > 0.5).sum())}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+")
    parser.add_argument("--every", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    ws = workflow_settings()
    settings = dataclasses.replace(ws.sfm, threads=args.threads, top_down_views=False)
    for scene in args.scenes:
        root = scene_dir(scene)
        gt, gt_source = scene_ground_truth(root)
        with tempfile.TemporaryDirectory(prefix="sfm-top-down-") as work:
            run = reconstruct(root / "images", Path(work), settings)
            database, images = Path(work) / "database.db", run.colmap_images
            counts = match_counts(database)
            model = run.models[0]
            w2m = world2model(camera_centres(model), gt, len(run.names), ws.world2model.ransac_max_error_m, ws.seed)
            before = {model.image(i).name for m in run.models for i in m.reg_image_ids()}
            clock, t = cpu_clock(), time.perf_counter()
            leaves = pose_on_top_down(run.models, database, images, run.names, counts, settings, ws.seed)
            left_out_seconds = time.perf_counter() - t
            left_out = {leaf.image: truth_errors(run.models[leaf.model], [leaf.image], w2m, gt).get(leaf.image)
                        for leaf in leaves}
            leaf_names = {leaf.image for leaf in run.leaves}
            mapped = sorted(name for name in camera_centres(model) if name not in leaf_names | set(left_out))
            taken_out, views_only, t = {}, {}, time.perf_counter()
            for name in mapped[::args.every]:
                for checked, errors in ((True, taken_out), (False, views_only)):
                    copy = pycolmap.Reconstruction(model)
                    copy.deregister_frame(copy.find_image_with_name(name).frame_id)
                    names = sorted({copy.image(i).name for i in copy.reg_image_ids()} | {name})
                    posed = pose_on_top_down([copy], database, images, names, counts, settings, ws.seed, checked)
                    errors[name] = truth_errors(copy, [name], w2m, gt).get(name) if posed else None
            taken_out_seconds = time.perf_counter() - t
        placed = lambda errors: [e for e in errors.values() if e is not None]  # noqa: E731
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "scene": scene,
                  "machine": machine(), "commit": git_commit(),
                  "command": f"python -m benchmarks.sfm_top_down {scene} --every {args.every}",
                  "ground_truth": gt_source, "images_given": len(run.names),
                  "registered_before": len(before), "left_out_before": len(run.names) - len(before),
                  "left_out_posed_error_m": left_out, "left_out_seconds": round(left_out_seconds, 1),
                  "registered_before_p67_m": w2m.p67_m,
                  "taken_out": summary(placed(taken_out), len(taken_out)), "taken_out_error_m": taken_out,
                  "taken_out_views_only": summary(placed(views_only), len(views_only)),
                  "taken_out_views_only_error_m": views_only,
                  "taken_out_seconds": round(taken_out_seconds, 1), **cpu_use(clock)}
        append_record("sfm_top_down.jsonl", record)
        print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
