"""The synthetic generator: ground truth agrees with what was rendered, and it is deterministic."""

import cv2
import numpy as np
import pandas as pd
import pytest
from PIL import Image

from wrivinder.geodesy import LocalFrame
from wrivinder.io import read_json
from wrivinder.satellite import load_satellite
from wrivinder.synthetic.make_scene import make_scene
from wrivinder.synthetic.plan import plan_world
from wrivinder.synthetic.settings import SyntheticSettings


def _truth(scene):
    truth = read_json(scene / "synthetic_truth.json")
    frame = LocalFrame(truth["frame"]["lat0"], truth["frame"]["lon0"], truth["frame"]["alt0"])
    return truth, frame


def test_ground_truth_csv_holds_the_exact_camera_centres(tiny_scene):
    truth, frame = _truth(tiny_scene)
    gt = pd.read_csv(tiny_scene / "cameras_gt.csv")
    centres = np.array([p["C_world"] for p in truth["poses"]])
    assert list(gt["image"]) == [p["image"] for p in truth["poses"]]
    np.testing.assert_allclose(frame.from_wgs84(gt["lat"], gt["lon"], gt["alt"]), centres, atol=1e-3)
    assert np.all((centres[:, 2] >= 1.4) & (centres[:, 2] <= 1.9))  # photos taken 1.4-1.9 m up


def test_entrance_sign_projects_onto_yellow_pixels(tiny_scene):
    """The yellow sign above the main door, projected with each true pose, lands on yellow."""
    truth, _ = _truth(tiny_scene)
    settings = truth["settings"]
    plan = plan_world(np.random.default_rng(settings["seed"]), 100.0, settings["grid_rotation_deg"], settings["kind"])
    sign = np.r_[plan.entrance_xy - 0.05 * plan.entrance_normal, 3.05]
    cam = truth["camera"]
    K = np.array([[cam["focal_px"], 0, cam["width"] / 2], [0, cam["focal_px"], cam["height"] / 2], [0, 0, 1]])
    hits = checked = 0
    for pose in truth["poses"]:
        x = np.asarray(pose["R_cam_from_world"]) @ (sign - np.asarray(pose["C_world"]))
        u, v = (K @ x)[:2] / x[2]
        if x[2] <= 0 or not (5 <= u < cam["width"] - 5 and 5 <= v < cam["height"] - 5):
            continue
        rgb = np.asarray(Image.open(tiny_scene / "images" / pose["image"]), int)[int(v), int(u)]
        checked += 1
        hits += rgb[0] > rgb[2] + 40 and rgb[1] > rgb[2] + 25
    assert checked >= 8 and hits / checked >= 0.8


def test_satellite_is_georegistered_where_the_truth_says(tiny_scene):
    truth, frame = _truth(tiny_scene)
    sat = load_satellite(tiny_scene / "satellite.tif")
    lat, lon, _ = frame.to_wgs84(np.r_[truth["tile_centre_xy"], 0.0])
    col, row = sat.grid.lonlat_to_pixel(lon, lat)
    n = truth["satellite"]["size_px"]
    np.testing.assert_allclose([col[0], row[0]], [n / 2, n / 2], atol=1e-3)
    assert sat.grid.crs.to_epsg() == 32632  # Zurich is in UTM zone 32N
    assert sat.grid.ground_sampling_distance_m() == pytest.approx((0.5, 0.5), rel=2e-3)
    gt = pd.read_csv(tiny_scene / "cameras_gt.csv")
    assert sat.grid.bounds_lonlat_contains(gt["lon"], gt["lat"], margin_px=10).all()


def test_same_seed_same_scene(tmp_path):
    settings = SyntheticSettings(n_images=2, image_size=(96, 72), tile_m=30.0, gsd_m=0.5, ground_texel_m=0.1,
                                 arc_radii=(6.0,), arc_spread_deg=10.0, satellite_supersample=1, seed=5)
    make_scene(settings, tmp_path / "a")
    make_scene(settings, tmp_path / "b")
    for rel in ("images/IMG_0001.jpg", "images/IMG_0002.jpg", "satellite.tif", "cameras_gt.csv"):
        assert (tmp_path / "a" / rel).read_bytes() == (tmp_path / "b" / rel).read_bytes(), rel


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_entrance_plaza_differs_from_itself_mirrored_and_turned(seed):
    """An entrance whose plaza looked the same mirrored about the door, or turned half a
    turn, could not be placed by anything that sees only the plaza."""
    from wrivinder.synthetic.paint import paint_ground

    rng = np.random.default_rng(seed)
    plan = plan_world(rng, 40.0, 0.0, "image_density")  # grid axes along the raster's
    kinds = [p.kind for p in plan.patches]
    assert "brick" in kinds and sum(k.startswith("flowers") or k == "lawn" for k in kinds[-6:]) >= 1
    raster = paint_ground(plan, 0.1, rng)
    plaza = next(p.polygon for p in plan.patches if p.kind == "plaza" and np.allclose(p.polygon[:, 0].min(), -11))
    (x0, y0), (x1, y1) = (np.round(raster.to_px(plaza).min(0)).astype(int) + 2,
                          np.round(raster.to_px(plaza).max(0)).astype(int) - 2)
    chroma = cv2.cvtColor(raster.image[y0:y1, x0:x1, :3].astype(np.float32) / 255, cv2.COLOR_RGB2Lab)[..., 1:]
    door_col = raster.to_px(plan.entrance_xy)[0] - x0
    assert abs(door_col - chroma.shape[1] / 2) < 3  # the door is at the middle of the plaza's long side

    def mean_gap(other):
        return float(np.abs(chroma - other).mean())

    # a* b* (stains and shading only darken): a plain plaza scores 0.5-1.3 both ways
    assert mean_gap(chroma[:, ::-1]) > 3 and mean_gap(chroma[::-1, ::-1]) > 3
