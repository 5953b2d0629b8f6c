"""The Snakemake workflow itself: DAG-time errors, the tiny scene through the job-submission
path (cluster-generic with a local submit command), and a no-op rerun."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import planned_jobs
from PIL import Image

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"),
             "--configfile", str(REPO / "config.yaml")]


def _run(args, workdir, timeout=600):
    return subprocess.run(SNAKEMAKE + ["--directory", str(workdir)] + args, capture_output=True, text=True,
                          timeout=timeout, env={**os.environ, "PYTHONPATH": str(REPO)})


def test_mc_sat_scene_not_on_disk_fails_at_dag_build(tmp_path):
    result = _run(["-n", "--cores", "1", "results/APL_Front_Door/sfm.json"], tmp_path)
    assert result.returncode != 0
    out = result.stdout + result.stderr
    assert "scene not found" in out and "APL_Front_Door/images/" in out and "ULTRAA" in out


def test_config_typo_is_named(tmp_path):
    result = _run(["-n", "--cores", "1", "demo", "--config", "sfm_typo=1"], tmp_path)
    assert result.returncode != 0
    assert "sfm_typo" in result.stdout + result.stderr


@pytest.mark.workflow
def test_tiny_scene_through_cluster_submission_then_nothing_to_do(tmp_path):
    submit = REPO / "tests" / "data" / "local_submit.sh"
    result = _run(["--executor", "cluster-generic", "--cluster-generic-submit-cmd", str(submit), "--jobs", "2",
                   "--latency-wait", "5", "results/synth_tiny/sfm.json"], tmp_path, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    assert (tmp_path / "results/synth_tiny/sparse/images.bin").is_file()
    assert (tmp_path / "data/synthetic/synth_tiny/satellite.tif").is_file()
    assert (tmp_path / "results/synth_tiny/benchmarks/sfm.tsv").is_file()
    assert "features:" in (tmp_path / "results/synth_tiny/logs/sfm.log").read_text()
    again = _run(["-n", "--cores", "1", "results/synth_tiny/sfm.json"], tmp_path)
    assert again.returncode == 0 and "Nothing to be done" in again.stdout + again.stderr


@pytest.mark.workflow
def test_changing_a_splat_parameter_reruns_only_the_splat_stage(tmp_path):
    fast = tmp_path / "fast.yaml"
    fast.write_text("splat: {iterations: 20, downscale: 4.0}\n")
    first = _run(["--cores", "2", "--configfile", str(REPO / "config.yaml"), str(fast), "--",
                  "results/synth_tiny/splat.json"], tmp_path, timeout=900)
    assert first.returncode == 0, first.stderr[-3000:]
    assert (tmp_path / "results/synth_tiny/splat.ply").stat().st_size > 1000
    fast.write_text("splat: {iterations: 25, downscale: 4.0}\n")
    plan = _run(["-n", "--cores", "1", "--configfile", str(REPO / "config.yaml"), str(fast), "--",
                 "results/synth_tiny/splat.json"], tmp_path)
    assert plan.returncode == 0, plan.stderr[-2000:]
    assert planned_jobs(plan.stdout) == {"splat": 1}, plan.stdout[-2000:]


@pytest.mark.workflow
def test_every_geolocated_model_gets_its_own_stages_and_one_merge(tmp_path):
    """A second SfM model (here the largest, copied: the tiny scene does not split) is run
    through its own splat ... geolocate under models/1/, and both meet in one merge."""
    done = _run(["--cores", "2", "results/synth_tiny/sfm.json"], tmp_path, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    results = tmp_path / "results/synth_tiny"
    shutil.copytree(results / "sparse", results / "submodels" / "1")
    report = json.loads((results / "sfm.json").read_text())
    report["models"].append({**report["models"][0], "model": 1})
    (results / "sfm.json").write_text(json.dumps(report))
    plan = _run(["-n", "--cores", "1", "results/synth_tiny/metrics.json"], tmp_path)
    assert plan.returncode == 0, plan.stderr[-2000:]
    jobs = planned_jobs(plan.stdout)
    assert jobs.pop("submodel") == 1 and jobs.pop("merge_models") == 1 and jobs.pop("metrics") == 1
    assert jobs == {stage: 2 for stage in ("splat", "ortho", "zenith", "metric", "dtm", "geolocate")}, jobs
    assert "results/synth_tiny/models/1/geolocate.json" in plan.stdout


def test_any_folder_name_is_a_scene_and_a_replaced_photo_reruns_from_the_check(tmp_path, tiny_scene):
    """A scene called 'Plaza Mayor ñ 2' runs; replacing one photo's bytes in place (same name)
    reruns the scene check and SfM, as the photos are inputs one by one."""
    name = "Plaza Mayor ñ 2"
    scene = tmp_path / "scenes" / name
    shutil.copytree(tiny_scene, scene)
    config = ["--config", f"scenes_dir={tmp_path / 'scenes'}"]
    checked = _run(["--cores", "1"] + config + ["--", f"results/{name}/scene.json"], tmp_path)
    assert checked.returncode == 0, checked.stderr[-3000:]
    plan = _run(["-n", "--cores", "1"] + config + ["--", f"results/{name}/sfm.json"], tmp_path)
    assert plan.returncode == 0 and planned_jobs(plan.stdout) == {"sfm": 1}, plan.stdout[-2000:]
    photo = sorted((scene / "images").iterdir())[0]
    pixels = np.asarray(Image.open(photo)).copy()
    pixels[:8, :8] = 255
    Image.fromarray(pixels).save(photo, quality=90)  # same name, new bytes on disk
    later = (tmp_path / "results" / name / "scene.json").stat().st_mtime + 5
    os.utime(photo, (later, later))
    plan = _run(["-n", "--cores", "1"] + config + ["--", f"results/{name}/sfm.json"], tmp_path)
    assert planned_jobs(plan.stdout) == {"scene_check": 1, "sfm": 1}, plan.stdout[-2000:]
