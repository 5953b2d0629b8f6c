"""Zenith and metric stages on the tiny scene, against its exact ground truth."""

import cv2
import numpy as np
import pandas as pd
import pycolmap

from wrivinder.metric.footprint import run_metric
from wrivinder.metric.settings import MetricSettings
from wrivinder.world2model import camera_centres, world2model
from wrivinder.zenith.settings import ZenithSettings
from wrivinder.zenith.stage import run_zenith


def test_vertical_scale_and_footprint_match_the_truth(tiny_splat, tiny_scene, tmp_path):
    z = run_zenith(tiny_splat / "sparse", tiny_splat / "splat.ply", tiny_scene / "satellite.tif", tmp_path / "z.png",
                   tmp_path / "zp.png", tmp_path / "z.json", ZenithSettings())
    rec = pycolmap.Reconstruction(tiny_splat / "sparse")
    truth = world2model(camera_centres(rec), pd.read_csv(tiny_scene / "cameras_gt.csv"), 12, 1.0).similarity
    true_up = truth.rotation.T @ [0, 0, 1.0]
    # 12 small photos, ~100 ground points: 1.1 deg here; the benchmark scenes' target is 1 deg (met: <= 0.79)
    assert np.degrees(np.arccos(np.clip(np.dot(z["vertical"]["up_model"], true_up), -1, 1))) < 1.5
    rgba = cv2.imread(str(tmp_path / "z.png"), cv2.IMREAD_UNCHANGED)
    assert rgba.shape[2] == 4 and (rgba[..., 3] > 128).mean() > 0.05  # the ground shows up
    f = run_metric(tmp_path / "z.json", tmp_path / "z.png", tiny_scene / "satellite.tif", tmp_path / "fp.json",
                   MetricSettings())
    assert abs(f["scale"]["metres_per_unit"] / truth.scale - 1) < 0.05
    assert abs(f["metres_per_zenith_px"] - 0.25) < 0.02  # half the 0.5 m GSD
    assert f["W_px"] == f["W_m"] / f["satellite_gsd_m"][0]
