"""The results table: built from hand-made metrics dicts, written as csv/md/tex, and the
results_table rule (and the metrics DAG) on two small scenes in a tmp working directory."""

import math
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from helpers import planned_jobs

from wrivinder.io import write_json
from wrivinder.results_table import build_table, registry_entry_for_params, write_tables

REPO = Path(__file__).resolve().parents[1]


def _metrics(scene, given=100, registered=98, w2m=0.9, p67=2.1, mean=2.3, centroid=0.7, minutes=12.5, **extra):
    return {"version": 1, "scene": scene, "ground_truth": True, "images_given": given,
            "images_registered": registered, "geolocation": {"reason": None}, "world2model": {"p67_m": w2m},
            "summary": {"world2model_m": w2m, "p67_m": p67, "mean_m": mean, "centroid_m": centroid,
                        "run_time_min": minutes}, **extra}


def test_table_from_two_metrics_dicts(tmp_path, registry):
    entries = {s: registry.table_entry(s) for s in ("APL_Front_Door", "synth_tiny")}
    no_sat = _metrics("synth_tiny", given=12, registered=12, w2m=0.02, p67=None, mean=None, centroid=None, minutes=3.0)
    no_sat["geolocation"]["reason"] = "no satellite tile: geolocation was not possible (World2Model only)"
    table = build_table([_metrics("APL_Front_Door"), no_sat], entries)
    assert list(table["scene"]) == ["APL_Front_Door", "synth_tiny"]
    apl = table.iloc[0]
    assert apl["name"] == "APL Front Door" and apl["satellite_source"] == "NAIP" and apl["image_count"] == 100
    assert apl["p67_m"] == 2.1 and apl["paper_p67_m"] == 1.86 and apl["paper_run_time_min"] == 228
    assert math.isnan(table.iloc[1]["paper_p67_m"]) and math.isnan(table.iloc[1]["mean_m"])

    paths = [tmp_path / f"table.{ext}" for ext in ("csv", "md", "tex")]
    write_tables(table, *paths)
    csv = pd.read_csv(paths[0])
    assert {"paper_world2model_m", "paper_p67_m", "paper_mean_m", "paper_centroid_m", "world2model_m"} <= set(csv)
    assert csv.loc[0, "paper_centroid_m"] == pytest.approx(0.86)
    md = paths[1].read_text()
    assert "| APL Front Door" in md and "2.10 (1.86)" in md and "12.5 (228)" in md and "0.70 (0.86)" in md
    assert "no satellite tile" in md and "World2Model (m)" in md
    tex = paths[2].read_text()
    assert r"\begin{tabular}" in tex and "APL Front Door" in tex and r"synth\_tiny &" in tex
    assert "Geolocation p67 (m)" in tex and "--" in tex  # not-available cells


def test_paper_nan_and_below_registration_rule_are_marked(registry):
    entry = registry_entry_for_params(registry.table_entry("siteSTR0001"))  # the paper's World2Model is NaN
    assert entry["paper"]["world2model_m"] is None
    m = _metrics("siteSTR0001", given=2705, registered=1500, w2m=None)
    m["world2model"]["below_registration_rule"] = True
    from wrivinder.results_table import display_table
    shown = display_table(build_table([m], {"siteSTR0001": entry}))
    assert shown.loc[0, "World2Model (m)"] == "NaN (NaN)"
    assert shown.loc[0, "Images"] == "2705"


# ---- the rule, in a tmp working directory ----

SNAKEMAKE = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile")]


def _workdir(tmp_path, config, scenes: dict) -> Path:
    """A config whose registry is ``scenes`` (the paper's figures as shipped), scenes under tmp_path/scenes."""
    (tmp_path / "scenes.yaml").write_text(yaml.safe_dump(scenes))
    cfg = {**config, "scenes_file": str(tmp_path / "scenes.yaml"), "scenes_dir": str(tmp_path / "scenes"),
           "paper_figures": str(REPO / config["paper_figures"])}
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def _run(args, workdir, configfile, timeout=300):
    return subprocess.run(SNAKEMAKE + ["--configfile", str(configfile), "--directory", str(workdir)] + args,
                          capture_output=True, text=True, timeout=timeout, env={**os.environ, "PYTHONPATH": str(REPO)})


def _site(tmp_path, name, satellite=False):
    root = tmp_path / "scenes" / name
    (root / "images").mkdir(parents=True)
    if satellite:
        (root / "satellite.tif").write_bytes(b"")  # only its presence matters to the DAG
    return root


def test_table_rule_on_two_scenes_from_their_metrics(tmp_path, config, registry):
    _site(tmp_path, "siteA")
    scenes = {"siteA": {"display_name": "Site A", "dataset_type": "Street walk", "source": "mine",
                        "satellite_source": "none"},
              "APL_Front_Door": registry.entry("APL_Front_Door"),  # registered but not on disk: no row
              "synth_tiny": registry.entry("synth_tiny")}
    configfile = _workdir(tmp_path, config, scenes)
    for scene in ("siteA", "synth_tiny"):
        write_json(tmp_path / "results" / scene / "metrics.json", _metrics(scene, given=12, registered=12))
    result = _run(["--cores", "1", "--allowed-rules", "results_table", "--", "results/table.md"], tmp_path, configfile)
    assert result.returncode == 0, result.stderr[-3000:]
    csv = pd.read_csv(tmp_path / "results/table.csv")
    assert list(csv["scene"]) == ["siteA", "synth_tiny"]
    assert (tmp_path / "results/table.tex").is_file() and "Site A" in (tmp_path / "results/table.md").read_text()
    report = _run(["--allowed-rules", "results_table", "--report", str(tmp_path / "report.html"), "--",
                   "results/table.md"], tmp_path, configfile)
    assert report.returncode == 0, report.stderr[-3000:]
    assert (tmp_path / "report.html").stat().st_size > 10_000



def test_metrics_dag_follows_what_the_scene_has(tmp_path, config):
    _site(tmp_path, "no_sat")
    scenes = {"no_sat": {"dataset_type": "Street walk", "source": "mine", "satellite_source": "none"}}
    configfile = _workdir(tmp_path, config, scenes)
    plan = _run(["-n", "--cores", "1", "--", "results/table.md"], tmp_path, configfile)
    assert plan.returncode == 0, plan.stderr[-3000:]
    assert planned_jobs(plan.stdout) == {"scene_check": 1, "sfm": 1, "metrics": 1, "results_table": 1}
    overlay = _run(["-n", "--cores", "1", "--", "results/no_sat/overlay.png"], tmp_path, configfile)
    assert overlay.returncode != 0 and "no satellite.tif" in overlay.stdout + overlay.stderr


def test_satellite_scene_metrics_needs_geolocation(tmp_path, config):
    _site(tmp_path, "with_sat", satellite=True)
    scenes = {"with_sat": {"dataset_type": "Image Density", "source": "mine", "satellite_source": "ESRI"}}
    configfile = _workdir(tmp_path, config, scenes)
    plan = _run(["-n", "--cores", "1", "--", "all_scenes"], tmp_path, configfile)
    assert plan.returncode == 0, plan.stderr[-3000:]
    jobs = planned_jobs(plan.stdout)
    # SfM is a checkpoint: the per-model stages are planned once it has run, the merge now
    assert jobs.get("sfm") == 1 and jobs.get("merge_models") == 1
    assert jobs.get("metrics") == 1 and jobs.get("overlay") == 1


def test_metrics_overlay_and_table_rules_on_hand_made_stage_files(tmp_path, config):
    """The three rules and their scripts through snakemake, upstream stages' files made by hand:
    one scene with a satellite tile (geolocated) and one without (World2Model only)."""
    import numpy as np
    import rasterio
    from test_evaluation import _results
    from test_overlay import PLACEMENT, SIZE, _cameras, _grid, _satellite

    from wrivinder.geodesy import LocalFrame

    truth = _cameras(n=10)
    truth["alt"] += np.random.default_rng(4).normal(0, 0.3, 10)  # exactly coplanar cameras defeat pycolmap's sim3
    xyz = LocalFrame(10.0, 20.0).from_wgs84(truth["lat"], truth["lon"], truth["alt"])  # far off: any frame will do
    xyz = xyz - xyz.mean(axis=0) + np.random.default_rng(5).normal(0, 0.5, (10, 3))  # not a similarity: W2M > 0
    (tmp_path / "results").mkdir()
    for scene, satellite in (("with_sat", True), ("no_sat", False)):
        root = _site(tmp_path, scene)
        for name in truth["image"]:
            (root / "images" / name).write_bytes(b"")
        truth.to_csv(root / "cameras_gt.csv", index=False)
        res = _results(tmp_path / scene, list(truth["image"]), xyz, given=10)
        res.rename(tmp_path / "results" / scene)
        if satellite:
            grid = _grid()
            with rasterio.open(root / "satellite.tif", "w", driver="GTiff", width=SIZE, height=SIZE, count=3,
                               dtype="uint8", crs=grid.crs, transform=grid.transform) as ds:
                ds.write(np.moveaxis(_satellite().rgb, -1, 0))
            _cameras(east_shift=2.0, n=10).to_csv(tmp_path / "results" / scene / "cameras_gps.csv", index=False)
            write_json(tmp_path / "results" / scene / "models.json",
                       {"placement": PLACEMENT.as_dict(), "verdict": "placed", "confidence": 1.0})
    scenes = {s: {"dataset_type": "Image Density", "source": "mine", "satellite_source": "x"}
              for s in ("with_sat", "no_sat")}
    configfile = _workdir(tmp_path, config, scenes)
    allowed = ["--allowed-rules", "metrics", "overlay", "results_table", "trend", "all_scenes"]
    result = _run(["--cores", "1", *allowed, "--", "all_scenes"], tmp_path, configfile)
    assert result.returncode == 0, result.stderr[-3000:]
    table = pd.read_csv(tmp_path / "results/table.csv").set_index("scene")
    assert table.loc["with_sat", "mean_m"] == pytest.approx(2.0, abs=1e-3)
    assert math.isnan(table.loc["no_sat", "mean_m"]) and table.loc["no_sat", "world2model_m"] > 0
    assert "no satellite tile" in table.loc["no_sat", "notes"]
    assert (tmp_path / "results/with_sat/overlay.png").stat().st_size > 10_000
    assert not (tmp_path / "results/no_sat/overlay.png").exists()
    assert (tmp_path / "results/with_sat/benchmarks/metrics.tsv").is_file()
    assert (tmp_path / "results/trend.png").stat().st_size > 10_000  # drawn from the repository's history
    report = _run([*allowed, "--report", str(tmp_path / "report.html"), "--", "all_scenes"], tmp_path, configfile)
    assert report.returncode == 0, report.stderr[-3000:]
    assert "overlay.png" in report.stdout + report.stderr
