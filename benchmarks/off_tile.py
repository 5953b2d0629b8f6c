"""Whether the verdict flags a placement that cannot be right: a tile that misses the scene.
Issue 12's calibration had only two wrong placements (V2 at wrong camera heights); a tile
that does not show the photos' ground is the other way a user gets one.

    .venv/bin/python -m benchmarks.off_tile synth_density_03=results/synth_density_03 [...] [--tile OTHER.tif]

For each finished run, one of two tiles that cannot hold the right answer:
- without ``--tile``, the run's own tile with the ground it shows cut away: the render's true
  outline (from the ground truth), grown by ``--margin-m``, is cut out by keeping the largest
  strip of the tile beside it; a run whose strips cannot hold the render at the search's
  largest scale is skipped;
- with ``--tile``, another place's tile (another scene's, say), the footprint converted to
  its pixel size.
The dtm and geolocate stages then rerun on that tile with the config's settings, in a
temporary folder (or under ``--keep``, where ``--reuse-dtm`` later judges the kept search
again; nothing is written into the run or the scene). No camera can be placed
right, so the verdict must be ``ambiguous`` (or the stages refuse the tile, recorded as
``refused``). Appends one record per run (scene
``<scene>_off_tile`` or ``<scene>_on_<tile's folder>``, with the fields verdict_calibration.py
writes) to benchmarks/results/verdict_calibration.jsonl.
"""

import argparse
import dataclasses
import datetime
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import rasterio
from rasterio.windows import Window

from benchmarks.common import append_record, git_commit, machine, scene_dir, settings
from wrivinder.config import WorkflowSettings
from wrivinder.dtm.stage import run_dtm
from wrivinder.errors import InputError, StageError
from wrivinder.evaluation import geolocation_errors, load_predictions
from wrivinder.geolocate.stage import run_geolocate
from wrivinder.handoff.footprint_json import FootprintJson
from wrivinder.handoff.run_files import RunFiles
from wrivinder.handoff.zenith_json import ZenithJson
from wrivinder.satellite import read_tile_grid
from wrivinder.scene import load_ground_truth
from wrivinder.sfm.model import load_reconstruction
from wrivinder.true_placement import true_placement
from wrivinder.world2model import camera_centres


def strip_beside(box: tuple, width: int, height: int, need_px: float) -> Window | None:
    """The largest of the four strips of a width x height tile that lie wholly outside
    ``box`` (col0, row0, col1, row1) and are at least ``need_px`` on each side; None if none is."""
    c0, r0, c1, r1 = (int(np.floor(box[0])), int(np.floor(box[1])), int(np.ceil(box[2])), int(np.ceil(box[3])))
    strips = [Window(0, 0, max(c0, 0), height), Window(min(c1, width), 0, width - min(c1, width), height),
              Window(0, 0, width, max(r0, 0)), Window(0, min(r1, height), width, height - min(r1, height))]
    fits = [s for s in strips if min(s.width, s.height) >= need_px]
    return max(fits, key=lambda s: s.width * s.height) if fits else None


def write_strip(tile: Path, window: Window, out: Path) -> None:
    with rasterio.open(tile) as src:
        profile = {**src.profile, "width": int(window.width), "height": int(window.height),
                   "transform": src.window_transform(window)}
        with rasterio.open(out, "w", **profile) as dst:
            dst.write(src.read(window=window))


def cut_tile(ws: WorkflowSettings, run: RunFiles, root: Path, truth_table, margin_m: float, work: Path) -> dict:
    """The run's own tile less the ground it shows: {"tile", "record"} or {"skipped", "record"}."""
    tile = root / "satellite.tif"
    grid = read_tile_grid(tile)
    frame = ZenithJson.read(run.zenith_json).frame
    truth = true_placement(frame, camera_centres(load_reconstruction(run.sparse)), truth_table, grid,
                           ws.world2model.ransac_max_error_m)
    outline, margin_px = truth.outline(), margin_m / float(np.mean(grid.ground_sampling_distance_m()))
    box = (*(outline.min(axis=0) - margin_px), *(outline.max(axis=0) + margin_px))
    footprint = FootprintJson.read(run.footprint_json)
    need_px = max(footprint.width_px, footprint.height_px) * max(ws.dtm.scales)
    record = {"tile_px": [grid.width, grid.height], "cut_box_px": [round(float(v)) for v in box],
              "render_need_px": round(need_px)}
    window = strip_beside(box, grid.width, grid.height, need_px)
    if window is None:
        return {"skipped": f"no strip of the tile beside the true footprint holds {need_px:.0f} px", "record": record}
    record["strip_px"] = [int(window.col_off), int(window.row_off), int(window.width), int(window.height)]
    write_strip(tile, window, work / "satellite_off.tif")
    return {"tile": work / "satellite_off.tif", "footprint": run.footprint_json, "record": record}


def other_tile(run: RunFiles, tile: Path, work: RunFiles) -> dict:
    """Another place's tile, with the run's footprint in that tile's pixels."""
    FootprintJson.read(run.footprint_json).in_tile_pixels(tile).write(work.footprint_json, {})
    return {"tile": tile, "footprint": work.footprint_json, "record": {"tile": str(tile)}}


def off_tile_run(ws: WorkflowSettings, scene: str, run: RunFiles, margin_m: float, tile: Path | None, work: Path,
                 reuse_dtm: bool = False) -> dict:
    """``work``: where the dtm and geolocate stages rerun, as in a run folder of their own."""
    root = scene_dir(scene)
    out = RunFiles(str(work))
    truth_table = load_ground_truth(root / "cameras_gt.csv", [p.name for p in (root / "images").iterdir()])
    if tile is None:
        name, chosen = f"{scene}_off_tile", cut_tile(ws, run, root, truth_table, margin_m, work)
    else:
        name, chosen = f"{scene}_on_{tile.parent.name}", other_tile(run, tile, out)
    record = {"scene": name, "model": 0, **chosen["record"]}
    if "skipped" in chosen:
        return {**record, "skipped": chosen["skipped"]}
    renders = run.renders()
    t0 = time.perf_counter()
    try:
        if not (reuse_dtm and Path(out.dtm_json).is_file()):
            run_dtm(renders, chosen["footprint"], chosen["tile"], out.dtm_heatmap_npy, out.dtm_heatmap_png,
                    out.dtm_json, dataclasses.replace(ws.dtm, threads=2))
    except (InputError, StageError) as err:  # the stages' refusal (a render larger than the tile): no answer given
        return {**record, "verdict": "refused", "refusal": str(err), "seconds": round(time.perf_counter() - t0)}
    report = run_geolocate(out.dtm_json, renders, run.zenith_json, chosen["footprint"], run.sparse, run.splat_ply,
                           chosen["tile"], out.cameras_model_csv, out.geolocate_json, ws.geolocate)
    errors = geolocation_errors(load_predictions(out.cameras_model_csv), truth_table)
    check = report["placement_check"]
    return {**record, "cameras": errors["evaluated"], "mean_m": errors["mean_m"], "verdict": report["verdict"],
            "confidence": report["confidence"], "doubts": check.get("doubts", []), "evidence": check["evidence"],
            "candidates": [{k: c[k] for k in ("source", "rank", "search_score", "scale_factor", "objective",
                                              "seeded_by", "placement")} for c in check["candidates"]],
            "seconds": round(time.perf_counter() - t0)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="scene=run folder (a finished run of that scene)")
    parser.add_argument("--margin-m", type=float, default=20.0, help="ground cut round the true footprint")
    parser.add_argument("--tile", type=Path, help="another place's tile to search instead of the cut own tile")
    parser.add_argument("--keep", type=Path, help="keep each run's dtm and geolocate outputs under this folder")
    parser.add_argument("--reuse-dtm", action="store_true",
                        help="judge again from the dtm.json kept under --keep (a new verdict, the same search)")
    args = parser.parse_args()
    ws = settings()
    stamp = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "commit": git_commit(),
             "machine": machine()}
    for scene, folder in (run.split("=", 1) for run in args.runs):
        with tempfile.TemporaryDirectory() as tmp:
            work = args.keep / f"{scene}_{args.tile.parent.name if args.tile else 'cut'}" if args.keep else Path(tmp)
            work.mkdir(parents=True, exist_ok=True)
            record = off_tile_run(ws, scene, RunFiles(str(Path(folder))), args.margin_m, args.tile, work,
                                  args.reuse_dtm)
        print(json.dumps(record), flush=True)
        if "skipped" not in record:
            append_record("verdict_calibration.jsonl", {**stamp, **record})


if __name__ == "__main__":
    main()
