import numpy as np
import pytest

from wrivinder.scale import scale_from_camera_heights, scale_from_known


def test_camera_height_prior_with_outliers():
    rng = np.random.default_rng(0)
    heights_m = rng.uniform(1.45, 1.85, 60)
    heights_m[:5] = [0.2, 4.0, 3.5, 0.1, 6.0]  # on steps, on a wall, bad poses
    units_per_metre = 0.42
    est = scale_from_camera_heights(heights_m * units_per_metre, prior_m=1.65)
    assert est.inliers == 55 and est.total == 60
    assert est.metres_per_unit == pytest.approx(1 / units_per_metre, rel=0.03)


def test_known_scale_and_distance():
    assert scale_from_known(2.5).metres_per_unit == 2.5
    assert scale_from_known(distance_m=10.0, distance_units=4.0).metres_per_unit == 2.5
    with pytest.raises(ValueError):
        scale_from_known()
    with pytest.raises(ValueError, match="camera-height prior"):
        scale_from_camera_heights([1.0, -1.0], 1.65)


def test_the_scenes_camera_height_comes_before_configs(tmp_path):
    from wrivinder.io import write_json
    from wrivinder.metric.footprint import estimate_scale
    from wrivinder.metric.settings import MetricSettings
    from wrivinder.scale import camera_height_prior

    zenith = {"camera_heights_units": [2.0, 2.1, 1.9, 2.0]}
    assert camera_height_prior(1.65) == (1.65, "config metric.camera_height_m")
    said = {"camera_height_m": 50.0, "source": "scene.yaml camera_height_m"}
    write_json(tmp_path / "scene.json", {"camera_height": said})
    heights = zenith["camera_heights_units"]
    estimate = estimate_scale(heights, MetricSettings(camera_height_m=1.65), scene_json=tmp_path / "scene.json")
    assert estimate.metres_per_unit == pytest.approx(25.0)
    assert estimate.details["camera_height_source"] == "scene.yaml camera_height_m"
    write_json(tmp_path / "eye.json", {"camera_height": None})
    eye = estimate_scale(heights, MetricSettings(), scene_json=tmp_path / "eye.json")
    assert eye.metres_per_unit == pytest.approx(0.825)
