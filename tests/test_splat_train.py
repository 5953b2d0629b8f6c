"""Training on the tiny scene: the splats learn the photos and stay in the SfM frame."""

import numpy as np
import pycolmap

from wrivinder.io import read_json
from wrivinder.splat.ply import read_ply
from wrivinder.splat.settings import DensifySettings, SplatSettings
from wrivinder.splat.train import train_splats


def test_tiny_scene_trains_densifies_and_saves_in_the_sfm_frame(tiny_sfm, tiny_scene, tmp_path):
    out, _ = tiny_sfm
    settings = SplatSettings(iterations=120, downscale=4.0, holdout_every=6, densify=DensifySettings(every=30))
    report = train_splats(out / "sparse", tiny_scene / "images", tmp_path / "splat.ply", tmp_path / "splat.json",
                          settings)
    assert report["train"]["psnr"] > 20.0 and report["held_out"]["views"] == 2
    assert report["gaussians"] > report["initial_gaussians"]  # densification added Gaussians
    assert read_json(tmp_path / "splat.json")["iterations"] == 120
    cloud = read_ply(tmp_path / "splat.ply")
    assert len(cloud) == report["gaussians"] and cloud.sh.shape[1] == 16
    points = np.array([p.xyz for p in pycolmap.Reconstruction(out / "sparse").points3D.values()])
    lo, hi = np.percentile(points, 2, axis=0), np.percentile(points, 98, axis=0)
    inside = np.all((cloud.means > lo - 0.2 * (hi - lo)) & (cloud.means < hi + 0.2 * (hi - lo)), axis=1)
    assert inside.mean() > 0.95  # no hidden normalisation: the splats sit where the sparse points are


def test_large_photos_train_at_a_bounded_size():
    from wrivinder.splat.views import training_size

    assert training_size(1024, 768, 4.0, 50_000) == (256, 192)  # under the bound: photo size / downscale
    w, h = training_size(2000, 1125, 4.0, 50_000)  # a drone photo: /4 would be 500x281
    assert w * h <= 50_500 and abs(w / h - 2000 / 1125) < 0.02 and (w, h) == (298, 168)
    assert training_size(2000, 1125, 4.0, None) == (500, 281)
