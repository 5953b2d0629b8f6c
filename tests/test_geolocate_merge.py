"""Merging the cameras of a scene's separately geolocated SfM models: coverage, the model
column, and confidences that agreeing models raise and contradicting ones lower."""

import json

import pandas as pd
import pytest

from wrivinder.errors import InputError
from wrivinder.geodesy import LocalFrame
from wrivinder.geolocate.merge import confirmed, contradicted, judge_models, merge_models
from wrivinder.geolocate.settings import MergeSettings
from wrivinder.io import read_json, write_json
from wrivinder.placement import Placement

FRAME = LocalFrame(52.52, 13.40)
SETTINGS = MergeSettings(agree_m=30.0, link_min_inliers=100, min_confidence=0.6)


def _cameras(path, names, east_north):
    lat, lon, alt = FRAME.to_wgs84([[e, n, 1.6] for e, n in east_north])
    pd.DataFrame({"image": names, "lat": lat, "lon": lon, "alt": alt}).to_csv(path, index=False)
    return path


def _scene(tmp_path, second_at_m: float, confidences=(0.9, 0.4), cross=True):
    """Model 0: photos a0..a4 along the east axis; model 1: b0..b2 further east, shifted
    ``second_at_m`` north of where it truly is; a4-b0 is a pair verified across them."""
    sfm = {"images_given": 10, "images_registered": 5, "models_found": [5, 3, 1],
           "min_model_images": 3,
           "models": [{"model": 0, "images_registered": 5, "geolocated": True},
                      {"model": 1, "images_registered": 3, "geolocated": True},
                      {"model": 2, "images_registered": 1, "geolocated": False}],
           "cross_model_pairs": [{"models": [0, 1], "images": ["a4.jpg", "b0.jpg"], "inliers": 400},
                                 {"models": [0, 1], "images": ["a0.jpg", "b2.jpg"], "inliers": 20}] if cross else [],
           "ground_posed": [{"image": "b1.jpg", "model": 1, "inliers": 40},
                            {"image": "a2.jpg", "model": 0, "inliers": 60, "top_down": True}]}
    write_json(tmp_path / "sfm.json", sfm)
    runs = []
    for k, (names, xy, conf) in enumerate((
            ([f"a{i}.jpg" for i in range(5)], [(5.0 * i, 0.0) for i in range(5)], confidences[0]),
            ([f"b{i}.jpg" for i in range(3)], [(25.0 + 5 * i, second_at_m) for i in range(3)], confidences[1]))):
        run = tmp_path / f"m{k}"
        run.mkdir()
        _cameras(run / "cameras_model.csv", names, xy)
        write_json(run / "geolocate.json", {"verdict": "placed" if conf >= 0.6 else "ambiguous", "confidence": conf,
                                            "source": "ortho",
                                            "placement": Placement((k, k), 0.0, 1.0, (10, 10)).as_dict()})
        runs.append(run)
    out = tmp_path / "out"
    report = merge_models(tmp_path / "sfm.json", [r / "geolocate.json" for r in runs],
                          [r / "cameras_model.csv" for r in runs], out / "cameras_gps.csv", out / "cameras.geojson",
                          out / "models.json", SETTINGS)
    return report, pd.read_csv(out / "cameras_gps.csv"), out


def test_confidences_combine_as_independent_probabilities():
    assert confirmed(0.9, 0.4) == pytest.approx(0.94)
    assert contradicted(0.9, 0.4) == pytest.approx(0.6)  # right at most as often as the other is wrong
    assert contradicted(0.4, 0.9) == pytest.approx(0.1)
    assert contradicted(1.0, 0.2) == pytest.approx(0.8)  # a weak contradiction leaves a strong model placed
    assert contradicted(1.0, 1.0) == 0.0


def test_agreeing_models_confirm_each_other(tmp_path):
    report, cameras, out = _scene(tmp_path, second_at_m=0.0)
    assert list(cameras.columns) == ["image", "lat", "lon", "alt", "model", "posed_by", "verdict", "confidence"]
    assert list(cameras.loc[cameras.posed_by == "ground", "image"]) == ["b1.jpg"]  # sfm.json's ground_posed
    assert list(cameras.loc[cameras.posed_by == "top_down", "image"]) == ["a2.jpg"]  # ... on top-down views
    assert len(cameras) == 8 and set(cameras.model) == {0, 1}
    (check,) = report["agreement"]["checks"]
    assert check["agree"] and check["median_distance_m"] == pytest.approx(5.0, abs=0.01)
    by_model = {m["model"]: m for m in report["models"]}
    assert by_model[1]["own_verdict"] == "ambiguous" and by_model[1]["verdict"] == "placed"
    assert by_model[1]["confidence"] == pytest.approx(0.94) and by_model[0]["confidence"] == pytest.approx(0.94)
    assert set(cameras.verdict) == {"placed"}
    cov = report["coverage"]
    assert (cov["cameras_written"], cov["cameras_placed"], cov["fraction_written"]) == (8, 8, 0.8)
    assert cov["cameras_posed_on_ground"] == 2 and cov["cameras_posed_on_top_down_views"] == 1
    assert read_json(out / "models.json")["verdict"] == "placed"
    features = json.loads((out / "cameras.geojson").read_text())["features"]
    b0 = next(f for f in features if f["properties"]["image"] == "b0.jpg")
    assert b0["properties"]["model"] == 1 and b0["properties"]["verdict"] == "placed"


def test_contradicting_models_are_both_doubted(tmp_path):
    report, cameras, _ = _scene(tmp_path, second_at_m=120.0, confidences=(0.9, 0.8))
    (check,) = report["agreement"]["checks"]
    assert not check["agree"] and check["median_distance_m"] > 100
    by_model = {m["model"]: m for m in report["models"]}
    assert by_model[0]["own_verdict"] == by_model[1]["own_verdict"] == "placed"
    assert by_model[0]["verdict"] == by_model[1]["verdict"] == "ambiguous"
    assert report["verdict"] == "ambiguous" and report["coverage"]["cameras_placed"] == 0
    assert set(cameras.loc[cameras.model == 1, "verdict"]) == {"ambiguous"}


def test_unlinked_models_keep_their_own_verdicts(tmp_path):
    report, cameras, _ = _scene(tmp_path, second_at_m=120.0, cross=False)
    assert report["agreement"]["checks"] == []
    assert [m["verdict"] for m in report["models"]] == ["placed", "ambiguous"]
    assert report["coverage"]["cameras_placed"] == 5 and report["coverage"]["cameras_written"] == 8


def test_a_chain_of_checks_uses_each_models_own_confidence():
    judged = judge_models({0: 0.9, 1: 0.5, 2: 0.5}, {(0, 1): [3.0], (1, 2): [500.0]}, SETTINGS)
    c = judged["confidence"]
    assert c[0] == pytest.approx(confirmed(0.9, 0.5))
    assert c[1] == pytest.approx(contradicted(confirmed(0.5, 0.9), 0.5))
    assert c[2] == pytest.approx(contradicted(0.5, 0.5))


def test_model_lists_that_disagree_with_sfm_json_are_an_error(tmp_path):
    _scene(tmp_path, second_at_m=0.0)
    with pytest.raises(InputError, match="2 geolocated model"):
        merge_models(tmp_path / "sfm.json", [tmp_path / "m0/geolocate.json"], [tmp_path / "m0/cameras_model.csv"],
                     tmp_path / "x.csv", tmp_path / "x.geojson", tmp_path / "x.json", SETTINGS)
    assert not (tmp_path / "x.csv").exists()


def test_a_photo_in_two_models_is_written_once_from_the_most_trusted(tmp_path):
    _scene(tmp_path, second_at_m=0.0, confidences=(0.9, 0.4))
    _cameras(tmp_path / "m1" / "cameras_model.csv", ["b0.jpg", "b1.jpg", "b2.jpg", "a4.jpg"],
             [(25.0, 0.0), (30.0, 0.0), (35.0, 0.0), (20.5, 0.0)])
    sfm = read_json(tmp_path / "sfm.json")
    sfm["cross_model_pairs"].insert(0, {"models": [0, 1], "images": ["a4.jpg", "a4.jpg"], "shared": True})
    write_json(tmp_path / "sfm.json", sfm)
    report = merge_models(tmp_path / "sfm.json", [tmp_path / "m0/geolocate.json", tmp_path / "m1/geolocate.json"],
                          [tmp_path / "m0/cameras_model.csv", tmp_path / "m1/cameras_model.csv"],
                          tmp_path / "c.csv", tmp_path / "c.geojson", tmp_path / "c.json", SETTINGS)
    cameras = pd.read_csv(tmp_path / "c.csv")
    assert len(cameras) == 8 and cameras.image.is_unique
    assert report["agreement"]["checks"][0]["pairs"] == 2  # the shared photo (0.5 m apart) and a4-b0 (5 m)
    assert report["agreement"]["checks"][0]["median_distance_m"] == pytest.approx(2.75, abs=0.01)
    a4 = cameras.set_index("image").loc["a4.jpg"]
    assert a4.model == 0  # equal confidence after agreement: the larger model's position


def test_weak_pairs_across_models_do_not_link_them(tmp_path):
    """a0-b2 (20 inliers) are 35 m apart: a look-alike would make agreeing models disagree."""
    report, _, _ = _scene(tmp_path, second_at_m=0.0)
    assert report["agreement"]["checks"][0]["pairs"] == 1
    sfm = read_json(tmp_path / "sfm.json")
    sfm["cross_model_pairs"] = sfm["cross_model_pairs"][1:]  # the weak pair only
    write_json(tmp_path / "sfm.json", sfm)
    report = merge_models(tmp_path / "sfm.json", [tmp_path / "m0/geolocate.json", tmp_path / "m1/geolocate.json"],
                          [tmp_path / "m0/cameras_model.csv", tmp_path / "m1/cameras_model.csv"],
                          tmp_path / "c.csv", tmp_path / "c.geojson", tmp_path / "c.json", SETTINGS)
    assert report["agreement"]["checks"] == [] and [m["verdict"] for m in report["models"]] == ["placed", "ambiguous"]
