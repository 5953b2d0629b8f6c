"""The whole pipeline on the tiny synthetic scene, from rendering it to metrics.json, with
the error bound it must reach (a short splat training keeps the test fast)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

# What the tiny scene reaches (tile 60 m, 12 photos, 1000 splat steps): 0.76 m mean, placed
# (the ground mosaic and the splat render agree within 1 m, confidence 1.0); its
# runner-up placement is the render turned 180 degrees, 9 m away; a broken chain (mirrored,
# unscaled, off the tile) lands 20-60 m away. 400 splat steps render it too poorly to place.
MEAN_ERROR_BOUND_M = 3.0


def pose_errors_deg(results: Path, scene: Path) -> tuple[float, float, float]:
    """Largest heading, pitch and roll errors (degrees) of cameras_gps.csv against the
    synthetic scene's true camera rotations (its frame is east-north-up)."""
    import numpy as np
    import pandas as pd

    from wrivinder.geolocate.cameras import camera_angles

    predicted = pd.read_csv(results / "cameras_gps.csv").set_index("image")
    worst = np.zeros(3)
    for pose in json.loads((scene / "synthetic_truth.json").read_text())["poses"]:
        truth = np.array(camera_angles(np.asarray(pose["R_cam_from_world"]).T))
        row = predicted.loc[pose["image"], ["heading_deg", "pitch_deg", "roll_deg"]].to_numpy(float)
        worst = np.maximum(worst, np.abs((row - truth + 180) % 360 - 180))
    return tuple(worst)


def zenith_geo_error_m(results: Path, scene: Path) -> float:
    """Mean distance (m) between where zenith_geo.tif puts its covered pixels and where the
    ground truth puts them (SfM cameras fitted to cameras_gt.csv: wrivinder.true_placement)."""
    import numpy as np
    import pandas as pd
    import pycolmap
    import rasterio

    from wrivinder.placement import Placement
    from wrivinder.satellite import inspect_satellite
    from wrivinder.true_placement import true_placement
    from wrivinder.world2model import camera_centres
    from wrivinder.zenith.frame import ZenithFrame

    frame = ZenithFrame.from_dict(json.loads((results / "zenith.json").read_text())["zenith"])
    grid = inspect_satellite(scene / "satellite.tif").grid
    truth = true_placement(frame, camera_centres(pycolmap.Reconstruction(results / "sparse")),
                           pd.read_csv(scene / "cameras_gt.csv"), grid)
    placed = Placement.from_dict(json.loads((results / "geolocate.json").read_text())["placement"])
    with rasterio.open(results / "zenith_geo.tif") as geo:
        assert geo.crs == grid.crs and geo.count == 4
        rows, cols = np.nonzero(geo.read(4) > 127)
        x, y = geo.transform @ (cols + 0.5, rows + 0.5)  # covered pixel centres, tile CRS
    sat_px = np.column_stack(grid.crs_to_pixel(x, y))
    true_px = truth.zenith_to_satellite(placed.satellite_to_zenith(sat_px))
    return float(np.mean(np.hypot(*(true_px - sat_px).T)) * np.mean(grid.ground_sampling_distance_m()))


@pytest.mark.workflow
def test_tiny_scene_end_to_end(tmp_path):
    fast = tmp_path / "fast.yaml"
    fast.write_text("splat: {iterations: 1000, downscale: 4.0}\n")
    command = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"), "--directory", str(tmp_path),
               # one SfM thread: pycolmap's multi-threaded mapping is not reproducible, and the
               # tiny scene's placement then flips between near-equal peaks from run to run
               "--cores", "2", "--set-threads", "sfm=1", "--configfile", str(REPO / "config.yaml"), str(fast), "--",
               "results/synth_tiny/metrics.json", "results/synth_tiny/overlay.png",
               "results/synth_tiny/georeferenced.json"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=900,
                          env={**os.environ, "PYTHONPATH": str(REPO)})
    assert done.returncode == 0, done.stderr[-3000:]
    results = tmp_path / "results" / "synth_tiny"
    metrics = json.loads((results / "metrics.json").read_text())["summary"]
    assert metrics["world2model_m"] < 0.1
    assert metrics["mean_m"] < MEAN_ERROR_BOUND_M and metrics["p67_m"] < 1.5 * MEAN_ERROR_BOUND_M, metrics
    gps = (results / "cameras_gps.csv").read_text().splitlines()
    assert gps[0] == ("image,lat,lon,alt,height_above_ground_m,heading_deg,pitch_deg,roll_deg,"
                      "model,posed_by,verdict,confidence") and len(gps) == 13
    assert {line.split(",")[8] for line in gps[1:]} == {"0"}
    assert zenith_geo_error_m(results, tmp_path / "data/synthetic/synth_tiny") < 1.0  # 0.36 m measured
    # Catches a broken angle convention (mirror, swapped axes, 90/180 degrees), not sub-pixel
    # accuracy: the render is 53 px at 0.5 m, so a 1-px shift at its edge (13 m out) is 2.2
    # degrees. Measured heading errors: 0.69 in session 4; then a rotation bias common to all 12
    # cameras, 2.3 with the rescored peaks, 1.06 and 5.42 in two runs at 85ac457 (session 28; the
    # splat and template-matcher training are multi-threaded, so runs differ); pitch and roll
    # 0.04-0.14. So the bound is 4 px at the edge.
    assert max(pose_errors_deg(results, tmp_path / "data/synthetic/synth_tiny")) < 8.6
    import pycolmap
    assert pycolmap.Reconstruction(str(results / "sparse_geo")).num_reg_images() == 12
    models = json.loads((results / "models.json").read_text())
    assert models["coverage"]["cameras_written"] == 12 and models["coverage"]["fraction_written"] == 1.0
    assert [m["model"] for m in models["models"]] == [0] and models["agreement"]["checks"] == []
    assert not [p for p in (results / "submodels").iterdir() if p.is_dir()] and not (results / "models").exists()
    features = json.loads((results / "cameras.geojson").read_text())["features"]
    assert len(features) == 12 and features[0]["geometry"]["type"] == "Point"
    # The cameras carry the run's verdict. On session 21's host the fast splat (1,000 iterations)
    # left its render's best peak only 0.05 ahead of a runner-up, so the tiny scene came out
    # `ambiguous` (confidence 0.48) though placed 0.4 m from the truth, with session 20's code as
    # with 21's; session 20's host placed it. An under-confident verdict is allowed here; the
    # verdict's rules are tested in test_geolocate_verify.py.
    verdict = features[0]["properties"]["verdict"]
    assert verdict == metrics["verdict"] and verdict in ("placed", "ambiguous")
    dtm = json.loads((results / "dtm.json").read_text())
    assert dtm["backend"] == "ncc_auto" and set(dtm["sources"]) == {"ortho", "splat"}
    assert (results / "zenith_ortho.png").stat().st_size > 1_000
    assert (results / "overlay.png").stat().st_size > 10_000
