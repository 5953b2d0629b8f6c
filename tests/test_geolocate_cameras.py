"""The model -> world similarity over (coplanar) correspondences with outliers, and the cameras' outputs."""

import json

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from wrivinder.errors import StageError
from wrivinder.geodesy import LocalFrame, geodesic_distance_m
from wrivinder.geolocate.cameras import (
    POSE_COLUMNS,
    camera_angles,
    cameras_geojson,
    cameras_to_wgs84,
    fit_model_to_world,
    residual_stats,
    write_cameras_csv,
    write_cameras_geojson,
)
from wrivinder.geolocate.correspond import Correspondences

FRAME = LocalFrame(47.3769, 8.5417, 410.0)


def _truth(seed=0):
    """A model frame tilted arbitrarily: local = s R model + t, with model up = R^T z."""
    R = Rotation.random(random_state=seed).as_matrix()
    return 2.5, R, np.array([4.0, -7.0, 0.0])


def _ground(n=300, outliers=40, seed=0, noise=0.0):
    s, R, t = _truth(seed)
    rng = np.random.default_rng(seed)
    local = np.column_stack([rng.uniform(-15, 15, (n, 2)), np.zeros(n)])  # the ground: z = 0
    model = (local - t) @ R / s
    local_obs = local + np.column_stack([rng.normal(0, noise, (n, 2)), np.zeros(n)])
    local_obs[:outliers, :2] += rng.uniform(3, 10, (outliers, 2)) * rng.choice([-1, 1], (outliers, 2))
    corr = Correspondences(model, local_obs, np.zeros((n, 2)), np.full(n, "ground"))
    return corr, (s, R, t)


def test_similarity_from_coplanar_points_with_outliers():
    corr, (s, R, t) = _ground()
    fit = fit_model_to_world(corr, FRAME, R.T @ [0, 0, 1.0], s, max_error_m=0.3, max_up_error_deg=1.0)
    assert fit.similarity.scale == pytest.approx(s, rel=1e-9)
    np.testing.assert_allclose(fit.similarity.rotation, R, atol=1e-9)
    np.testing.assert_allclose(fit.similarity.translation, t, atol=1e-8)
    assert not fit.inliers[:40].any() and fit.inliers[40:].all()
    assert fit.up_error_deg < 1e-6
    stats = residual_stats(fit.residuals_m[fit.inliers])
    assert stats["n"] == 260 and stats["max_m"] < 1e-8
    d = fit.as_dict()
    assert d["local_frame"]["lat0"] == FRAME.lat0 and d["scale_m_per_unit"] == pytest.approx(s)


def test_noisy_ground_still_keeps_up_up():
    corr, (s, R, t) = _ground(noise=0.05, seed=4)
    fit = fit_model_to_world(corr, FRAME, R.T @ [0, 0, 1.0], s, max_error_m=0.3, max_up_error_deg=1.0)
    assert fit.similarity.scale == pytest.approx(s, rel=5e-3)
    assert fit.up_error_deg < 1e-6  # in-plane noise cannot tilt a plane mapped onto z = 0


def test_a_mirrored_placement_is_an_error_not_a_result():
    corr, (s, R, t) = _ground(outliers=0)
    corr.local[:, 0] *= -1  # east <-> west: no proper similarity keeps up up
    with pytest.raises(StageError, match="local up"):
        fit_model_to_world(corr, FRAME, R.T @ [0, 0, 1.0], s, max_error_m=0.3, max_up_error_deg=2.0)


def test_too_few_correspondences():
    corr, (s, R, _) = _ground(n=2, outliers=0)
    with pytest.raises(StageError, match="3"):
        fit_model_to_world(corr, FRAME, R.T @ [0, 0, 1.0], s, 0.3, 2.0)


def _look(heading_deg, pitch_deg, roll_deg=0.0):
    """(3, 3) camera-to-ENU rotation (columns: right, down, forward) of a camera turned so."""
    h, p, r = np.radians([heading_deg, pitch_deg, roll_deg])
    forward = np.array([np.sin(h) * np.cos(p), np.cos(h) * np.cos(p), np.sin(p)])
    right = np.array([np.cos(h), -np.sin(h), 0.0])
    down = np.cross(forward, right)
    turn = lambda v: v * np.cos(r) + np.cross(forward, v) * np.sin(r)  # noqa: E731  (about the optical axis)
    return np.column_stack([turn(right), turn(down), forward])


@pytest.mark.parametrize("heading, pitch, roll", [(0, 0, 0), (90, -30, 0), (225, -55, 5), (300, 10, -12)])
def test_camera_angles_read_back(heading, pitch, roll):
    got = camera_angles(_look(heading, pitch, roll))
    assert got == pytest.approx((heading, pitch, roll), abs=1e-6)


def test_a_camera_looking_straight_down_heads_where_its_image_top_points():
    nadir = np.column_stack([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])  # right east, image top north
    assert camera_angles(nadir) == pytest.approx((0.0, -90.0, 0.0), abs=1e-6)


def test_cameras_go_to_wgs84_and_out_as_csv_and_geojson(tmp_path):
    corr, (s, R, t) = _ground(outliers=0)
    fit = fit_model_to_world(corr, FRAME, R.T @ [0, 0, 1.0], s, 0.3, 2.0)
    local_cams = np.array([[1.0, 2.0, 1.6], [-8.0, 5.0, 1.7], [10.0, -3.0, 1.5]])
    centres = {f"IMG_{i}.jpg": (c - t) @ R / s for i, c in zip((2, 0, 1), local_cams)}
    looks = {"IMG_0.jpg": (90, -10, 0), "IMG_1.jpg": (200, 0, 3), "IMG_2.jpg": (10, -60, 0)}
    cam_from_model = {n: (R.T @ _look(*a)).T for n, a in looks.items()}  # model = R^T local (scale aside)
    table = cameras_to_wgs84(centres, fit, cam_from_model)
    assert list(table.columns) == ["image", "lat", "lon", "alt", *POSE_COLUMNS] and list(table.image) == sorted(centres)
    lat, lon, _ = FRAME.to_wgs84(local_cams[[1, 2, 0]])
    assert geodesic_distance_m(table.lat, table.lon, lat, lon).max() < 1e-6
    assert table.alt.isna().all()  # no ground altitude configured: blank, not a guess
    np.testing.assert_allclose(table.height_above_ground_m, local_cams[[1, 2, 0], 2], atol=1e-9)
    for name, (heading, pitch, roll) in looks.items():
        row = table.set_index("image").loc[name]
        assert (row.heading_deg, row.pitch_deg, row.roll_deg) == pytest.approx((heading, pitch, roll), abs=1e-6)
    with_ground = cameras_to_wgs84(centres, fit, cam_from_model, ground_altitude_m=400.0)
    np.testing.assert_allclose(with_ground.alt, 400.0 + local_cams[[1, 2, 0], 2], atol=1e-9)
    write_cameras_csv(table, tmp_path / "c.csv")
    back = pd.read_csv(tmp_path / "c.csv")
    assert list(back.columns) == list(table.columns) and back.alt.isna().all()
    assert geodesic_distance_m(back.lat, back.lon, table.lat, table.lon).max() < 1e-3
    write_cameras_geojson(table, tmp_path / "c.geojson")
    gj = json.loads((tmp_path / "c.geojson").read_text())
    assert gj == cameras_geojson(table) and gj["type"] == "FeatureCollection" and len(gj["features"]) == 3
    f0 = gj["features"][0]
    assert f0["geometry"]["type"] == "Point" and f0["properties"]["image"] == "IMG_0.jpg"
    assert f0["geometry"]["coordinates"] == pytest.approx([table.lon[0], table.lat[0]], abs=1e-8)  # lon, lat
    assert f0["properties"]["alt"] is None and f0["properties"]["heading_deg"] == pytest.approx(90.0, abs=1e-3)
    assert f0["properties"]["height_above_ground_m"] == pytest.approx(1.7, abs=1e-3)
    assert not list(tmp_path.glob(".*"))  # no temporaries left behind
