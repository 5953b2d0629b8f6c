"""metrics.json: geolocation errors on hand-made cases, World2Model, run time, and the
scenes without ground truth or without a satellite tile."""

import cv2
import numpy as np
import pandas as pd
import pytest
from helpers import reconstruction_with_centres

from wrivinder.evaluation import geolocation_errors, percentile67, run_metrics, scene_metrics, stage_seconds
from wrivinder.geodesy import LocalFrame
from wrivinder.io import read_json, write_json
from wrivinder.world2model_settings import World2ModelSettings

LAT0, LON0, ALT0 = 39.1615, -76.8975, 60.0
FRAME = LocalFrame(LAT0, LON0, ALT0)


def _cameras(xyz, frame=FRAME, names=None) -> pd.DataFrame:
    lat, lon, alt = frame.to_wgs84(np.asarray(xyz, float))
    names = names or [f"im{i:03d}.png" for i in range(len(lat))]
    return pd.DataFrame({"image": names, "lat": lat, "lon": lon, "alt": alt})


def _offset(truth: pd.DataFrame, east_north) -> pd.DataFrame:
    """Each camera moved by its own (east, north) metres, in a frame centred on it."""
    rows = []
    for (_, r), (de, dn) in zip(truth.iterrows(), np.broadcast_to(east_north, (len(truth), 2))):
        lat, lon, alt = LocalFrame(r.lat, r.lon, r.alt).to_wgs84([[de, dn, 0.0]])
        rows.append((r.image, lat[0], lon[0], alt[0]))
    return pd.DataFrame(rows, columns=["image", "lat", "lon", "alt"])


def test_known_offsets_give_their_distance_to_a_millimetre():
    truth = _cameras(np.random.default_rng(0).uniform(-40, 40, (2, 3)) * [1, 1, 0])
    pred = _offset(truth, [[0.0, 1.0], [3.0, 0.0]])  # 1 m north, 3 m east
    got = geolocation_errors(pred, truth)
    errors = {r["image"]: r["error_m"] for r in got["per_image"]}
    assert errors["im000.png"] == pytest.approx(1.0, abs=1e-3)
    assert errors["im001.png"] == pytest.approx(3.0, abs=1e-3)
    assert got["mean_m"] == pytest.approx(2.0, abs=1e-3)


def test_67th_percentile_rule_is_linear_interpolation():
    assert percentile67(np.arange(100.0)) == pytest.approx(66.33)
    assert percentile67([1.0, 2.0, 3.0, 4.0]) == pytest.approx(3.01)
    truth = _cameras(np.zeros((100, 3)) + [[0, 0, 0]])
    pred = _offset(truth, np.column_stack([np.zeros(100), np.arange(100.0)]))  # 0..99 m north
    got = geolocation_errors(pred, truth)
    assert got["p67_m"] == pytest.approx(66.33, abs=1e-3)
    assert got["mean_m"] == pytest.approx(49.5, abs=1e-3)


def test_centroid_error_of_a_translation_is_the_translation():
    truth = _cameras(np.random.default_rng(1).uniform(-60, 60, (30, 3)) * [1, 1, 0.05])
    pred = _offset(truth, [5.0, -2.0])
    got = geolocation_errors(pred, truth)
    assert got["centroid_m"] == pytest.approx(np.hypot(5, 2), abs=1e-3)
    assert got["mean_m"] == pytest.approx(np.hypot(5, 2), abs=1e-3)
    np.testing.assert_allclose(got["centroid_offset_east_north_m"], [5.0, -2.0], atol=1e-3)


def test_rotation_about_the_centroid_has_no_centroid_error():
    xy = np.random.default_rng(2).uniform(-50, 50, (40, 2))
    xy -= xy.mean(axis=0)
    t = np.radians(30)
    rotated = xy @ np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]).T
    frame = LocalFrame(LAT0, LON0, ALT0)
    truth = _cameras(np.column_stack([xy, np.zeros(40)]), frame)
    pred = _cameras(np.column_stack([rotated, np.zeros(40)]), frame)
    got = geolocation_errors(pred, truth)
    assert got["centroid_m"] < 1e-3
    assert got["mean_m"] > 10  # each camera moved by 2 r sin(15 deg)


def test_only_cameras_with_ground_truth_are_scored():
    truth = _cameras(np.zeros((3, 3)))
    pred = pd.concat([_offset(truth, [1.0, 0.0]), pd.DataFrame([{"image": "extra.png", "lat": 0, "lon": 0, "alt": 0}])])
    assert geolocation_errors(pred, truth)["evaluated"] == 3
    with pytest.raises(ValueError, match="no predicted camera"):
        geolocation_errors(pred.iloc[3:], truth)


def test_stage_seconds_sums_benchmarks_and_skips_reporting_stages(tmp_path):
    header = "s\th:m:s\tmax_rss\n"
    (tmp_path / "sfm.tsv").write_text(header + "100.5\t0:01:40\t700\n")
    (tmp_path / "splat.tsv").write_text(header + "10\t0:00:10\t1\n20\t0:00:20\t1\n")  # repeats: the mean
    (tmp_path / "metrics.tsv").write_text(header + "999\t0:16:39\t1\n")
    (tmp_path / "broken.tsv").write_text("nothing here\n")
    assert stage_seconds(tmp_path) == {"sfm": 100.5, "splat": 15.0}


# ---- whole scenes, hand-made files ----

def _scene(tmp_path, names, with_gt=None):
    root = tmp_path / "scene"
    (root / "images").mkdir(parents=True)
    for name in names:
        cv2.imwrite(str(root / "images" / name), np.full((32, 32, 3), 128, np.uint8))
    if with_gt is not None:
        with_gt.to_csv(root / "cameras_gt.csv", index=False)
    return root


def _results(tmp_path, names, centres, given):
    res = tmp_path / "results"
    bench = res / "benchmarks"
    bench.mkdir(parents=True)
    (bench / "sfm.tsv").write_text("s\th:m:s\n60\t0:01:00\n")
    (bench / "geolocate.tsv").write_text("s\th:m:s\n30\t0:00:30\n")
    write_json(res / "sfm.json", {"images_given": given, "images_registered": len(names)})
    rec = reconstruction_with_centres(dict(zip(names, centres)))
    (res / "sparse").mkdir()
    rec.write(str(res / "sparse"))
    return res


def test_scene_without_ground_truth_still_has_metrics(tmp_path):
    names = [f"im{i:03d}.png" for i in range(5)]
    root = _scene(tmp_path, names)
    res = _results(tmp_path, names, np.random.default_rng(0).normal(size=(5, 3)), given=5)
    _cameras(np.zeros((5, 3)), names=names).to_csv(res / "cameras_gps.csv", index=False)
    out = run_metrics(res / "metrics.json", scene="mine", sfm_json=res / "sfm.json", sparse_dir=res / "sparse",
                      scene_root=root, cameras_gps=res / "cameras_gps.csv", benchmark_dir=res / "benchmarks")
    saved = read_json(res / "metrics.json")
    assert saved["version"] == 1 and saved["scene"] == "mine"
    assert saved["ground_truth"] is False and saved["ground_truth_source"] == "none"
    assert saved["geolocation"]["possible"] is True and saved["geolocation"]["predicted"] == 5
    assert saved["summary"]["mean_m"] is None and saved["summary"]["world2model_m"] is None
    assert "no ground truth" in saved["geolocation"]["reason"]
    assert saved["seconds"] == {"sfm": 60.0, "geolocate": 30.0} and saved["run_time_min"] == pytest.approx(1.5)
    assert out["registered_fraction"] == 1.0


def test_scene_without_satellite_has_world2model_only(tmp_path):
    rng = np.random.default_rng(3)
    names = [f"im{i:03d}.png" for i in range(12)]
    truth_xyz = rng.uniform(-20, 20, (12, 3)) * [1, 1, 0.05]
    truth = _cameras(truth_xyz, names=names)
    root = _scene(tmp_path, names + ["unregistered.png"], with_gt=truth)
    model = truth_xyz / 4.0 + [1.0, 2.0, 3.0]  # a similarity of the truth: World2Model ~ 0
    res = _results(tmp_path, names, model, given=13)
    m = scene_metrics("lund_like", res / "sfm.json", res / "sparse", root, ground_truth_csv=root / "cameras_gt.csv",
                      benchmark_dir=res / "benchmarks",
                      world2model_settings=World2ModelSettings(ransac_max_error_m=1.0))
    assert m["ground_truth"] is True and m["ground_truth_source"] == "cameras_gt.csv"
    assert m["geolocation"]["possible"] is False and "no satellite tile" in m["geolocation"]["reason"]
    assert m["summary"]["p67_m"] is None and m["summary"]["centroid_m"] is None
    assert m["world2model"]["p67_m"] < 1e-3 and m["world2model"]["matched"] == 12
    assert m["registered_fraction"] == pytest.approx(12 / 13)


def test_world2model_nan_below_67_percent_registered(tmp_path):
    names = [f"im{i:03d}.png" for i in range(6)]
    truth_xyz = np.random.default_rng(4).uniform(-20, 20, (6, 3))
    root = _scene(tmp_path, names + [f"x{i}.png" for i in range(6)], with_gt=_cameras(truth_xyz, names=names))
    res = _results(tmp_path, names, truth_xyz, given=12)
    _offset(_cameras(truth_xyz, names=names), [2.0, 0.0]).to_csv(res / "cameras_gps.csv", index=False)
    m = scene_metrics("half", res / "sfm.json", res / "sparse", root, cameras_gps=res / "cameras_gps.csv",
                      ground_truth_csv=root / "cameras_gt.csv", benchmark_dir=res / "benchmarks")
    assert np.isnan(m["world2model"]["p67_m"]) and m["world2model"]["below_registration_rule"]
    assert m["summary"]["mean_m"] == pytest.approx(2.0, abs=1e-3)
    assert m["summary"]["centroid_m"] == pytest.approx(2.0, abs=1e-3)


def test_cameras_of_several_models_are_scored_each_and_together(tmp_path):
    names = [f"im{i:03d}.png" for i in range(8)]
    truth = _cameras(np.column_stack([np.arange(8) * 5.0, np.zeros(8), np.full(8, 1.6)]), names=names)
    root = _scene(tmp_path, names + ["left_out.png"], with_gt=truth)
    res = _results(tmp_path, names[:5], np.random.default_rng(1).normal(size=(5, 3)), given=9)
    models_bench = res / "models" / "1" / "benchmarks"
    models_bench.mkdir(parents=True)
    (models_bench / "geolocate.tsv").write_text("s\th:m:s\n20\t0:00:20\n")
    predicted = pd.concat([_offset(truth.iloc[:5], (1.0, 0.0)).assign(model=0, verdict="placed", confidence=1.0),
                           _offset(truth.iloc[5:], (0.0, 4.0)).assign(model=1, verdict="ambiguous", confidence=0.3)])
    predicted["posed_by"] = ["mapper"] * 4 + ["ground"] * 4  # im004 of model 0 and model 1's three
    predicted.to_csv(res / "cameras_gps.csv", index=False)
    coverage = {"images_given": 9, "cameras_written": 8, "cameras_placed": 5, "fraction_written": 8 / 9,
                "fraction_placed": 5 / 9, "models_found": [5, 3, 1]}
    write_json(res / "models.json", {"verdict": "placed", "confidence": 1.0, "source": "ortho", "coverage": coverage})
    m = scene_metrics("split", res / "sfm.json", res / "sparse", root, cameras_gps=res / "cameras_gps.csv",
                      ground_truth_csv=root / "cameras_gt.csv", models_json=res / "models.json",
                      benchmark_dir=res / "benchmarks")
    geo = m["geolocation"]
    assert geo["evaluated"] == 8 and geo["mean_m"] == pytest.approx((5 * 1.0 + 3 * 4.0) / 8, abs=1e-3)
    per_model = {e["model"]: e for e in geo["per_model"]}
    assert per_model[0]["mean_m"] == pytest.approx(1.0, abs=1e-3)
    assert per_model[1]["mean_m"] == pytest.approx(4.0, abs=1e-3)
    assert per_model[1]["verdict"] == "ambiguous" and per_model[1]["cameras"] == 3
    assert per_model[1]["confidence"] == pytest.approx(0.3)
    by_posing = geo["by_posing"]
    assert by_posing["mapper"]["cameras"] == 4 and by_posing["mapper"]["mean_m"] == pytest.approx(1.0, abs=1e-3)
    assert by_posing["ground"]["mean_m"] == pytest.approx((1.0 + 3 * 4.0) / 4, abs=1e-3)
    assert m["coverage"]["cameras_placed"] == 5 and m["summary"]["coverage"] == pytest.approx(8 / 9)
    assert m["seconds"]["geolocate"] == pytest.approx(50.0)  # the second model's stages count in the run time
