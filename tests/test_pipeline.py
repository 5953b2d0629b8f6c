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


@pytest.mark.workflow
def test_tiny_scene_end_to_end(tmp_path):
    fast = tmp_path / "fast.yaml"
    fast.write_text("splat: {iterations: 1000, downscale: 4.0}\n")
    command = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"), "--directory", str(tmp_path),
               # one SfM thread: pycolmap's multi-threaded mapping is not reproducible, and the
               # tiny scene's placement then flips between near-equal peaks from run to run
               "--cores", "2", "--set-threads", "sfm=1", "--configfile", str(REPO / "config.yaml"), str(fast), "--",
               "results/synth_tiny/metrics.json", "results/synth_tiny/overlay.png"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=900,
                          env={**os.environ, "PYTHONPATH": str(REPO)})
    assert done.returncode == 0, done.stderr[-3000:]
    results = tmp_path / "results" / "synth_tiny"
    metrics = json.loads((results / "metrics.json").read_text())["summary"]
    assert metrics["world2model_m"] < 0.1
    assert metrics["mean_m"] < MEAN_ERROR_BOUND_M and metrics["p67_m"] < 1.5 * MEAN_ERROR_BOUND_M, metrics
    gps = (results / "cameras_gps.csv").read_text().splitlines()
    assert gps[0] == "image,lat,lon,alt,model,verdict,confidence" and len(gps) == 13
    assert {line.split(",")[4] for line in gps[1:]} == {"0"}
    models = json.loads((results / "models.json").read_text())
    assert models["coverage"]["cameras_written"] == 12 and models["coverage"]["fraction_written"] == 1.0
    assert [m["model"] for m in models["models"]] == [0] and models["agreement"]["checks"] == []
    assert not [p for p in (results / "submodels").iterdir() if p.is_dir()] and not (results / "models").exists()
    features = json.loads((results / "cameras.geojson").read_text())["features"]
    assert len(features) == 12 and features[0]["geometry"]["type"] == "Point"
    assert features[0]["properties"]["verdict"] == metrics["verdict"] == "placed"
    dtm = json.loads((results / "dtm.json").read_text())
    assert dtm["backend"] == "ncc_auto" and set(dtm["sources"]) == {"ortho", "splat"}
    assert (results / "zenith_ortho.png").stat().st_size > 1_000
    assert (results / "overlay.png").stat().st_size > 10_000
