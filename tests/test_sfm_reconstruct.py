"""SfM on the tiny synthetic scene, and its refusal to go on with too little."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pycolmap
import pytest
from PIL import Image

from wrivinder.errors import StageError
from wrivinder.io import read_json
from wrivinder.sfm.features import camera_groups
from wrivinder.sfm.reconstruct import incremental_options, keeps_two_view_tracks, run_sfm
from wrivinder.sfm.settings import SfmSettings
from wrivinder.world2model import camera_centres, world2model


def test_tiny_scene_registers_all_photos_accurately(tiny_sfm, tiny_scene):
    out, report = tiny_sfm
    assert report["images_registered"] == report["images_given"] == 12
    assert report["ground_posed"] == []  # the mapper registered every photo: nothing left to pose
    assert (out / "sparse" / "ground_posed.txt").read_text() == ""  # beside the model, for the later stages
    assert report["mean_reprojection_error_px"] < 1.0
    assert report["cameras"][0]["focal_source"] == "exif" and len(report["cameras"]) == 1
    assert read_json(out / "sfm.json")["version"] == 1
    rec = pycolmap.Reconstruction(out / "sparse")
    assert rec.num_reg_images() == 12 and rec.num_points3D() > 200
    result = world2model(camera_centres(rec), pd.read_csv(tiny_scene / "cameras_gt.csv"), 12, max_error_m=1.0)
    assert result.p67_m < 0.05  # metres, after the similarity brings the model to metric scale
    assert abs(rec.cameras[1].focal_length - 311.11) / 311.11 < 0.02


def test_photos_of_one_camera_share_intrinsics(tiny_scene, tmp_path):
    names = sorted(p.name for p in (tiny_scene / "images").iterdir())
    Image.fromarray(np.zeros((300, 400, 3), np.uint8)).save(tmp_path / "other.png")
    groups = camera_groups(tiny_scene / "images", names)
    assert len(groups) == 1 and len(next(iter(groups.values()))) == 12
    no_exif = camera_groups(tmp_path, ["other.png"])
    assert list(no_exif)[0][4] is None  # no EXIF focal: its own camera, COLMAP's default prior


def test_unrelated_photos_are_a_clear_error(tmp_path):
    rng = np.random.default_rng(0)
    (tmp_path / "images").mkdir()
    for i in range(4):
        Image.fromarray(rng.integers(0, 255, (240, 320, 3), dtype=np.uint8)).save(tmp_path / "images" / f"{i}.png")
    with pytest.raises(StageError, match="no model|registered only"):
        run_sfm(tmp_path / "images", tmp_path / "out" / "sparse", tmp_path / "out" / "sfm.json", SfmSettings())
    assert not (tmp_path / "out" / "sparse").exists() and not (tmp_path / "out" / "sfm.json").exists()


@pytest.mark.parametrize("overrides", [
    {"exhaustive_max_images": 5, "retrieval_k": 4, "sequential_overlap": 3},  # VLAD + sequential pairs
    {"mapper": "global"},  # pycolmap's GLOMAP
    {"ba_global_ignore_redundant_points": True},  # growing BA without redundant points, then one full BA
])
def test_other_pairing_and_mapper_paths(tiny_scene, tmp_path, overrides):
    report = run_sfm(tiny_scene / "images", tmp_path / "sparse", tmp_path / "sfm.json", SfmSettings(**overrides))
    assert report["images_registered"] >= 11 and report["mean_reprojection_error_px"] < 1.0
    if "exhaustive_max_images" in overrides:
        assert report["pair_selection"] == "vlad_top4+sequential3" and report["pairs"] < 66


def test_two_view_tracks_are_triangulated_when_asked(tiny_scene, tmp_path):
    """Points seen by two photos only are kept (sfm.two_view_tracks) while some photo has fewer
    verified partners than sfm.two_view_tracks_below_partners; COLMAP's default drops them."""
    points, reports = {}, {}
    for keep, below in ((False, 1000), (True, 1000), (True, 1)):
        out = tmp_path / f"{keep}{below}"
        settings = SfmSettings(two_view_tracks=keep, two_view_tracks_below_partners=below,
                               two_view_tracks_dropped_from_images=3, threads=1)
        reports[keep, below] = run_sfm(tiny_scene / "images", out / "sparse", out / "sfm.json", settings)
        rec = pycolmap.Reconstruction(out / "sparse")
        points[keep, below] = [p.track.length() for p in rec.points3D.values()]
    assert len(points[True, 1000]) > len(points[False, 1000])
    assert sum(n == 2 for n in points[True, 1000]) > sum(n == 2 for n in points[False, 1000])
    two_view = {key: sum(n == 2 for n in lengths) for key, lengths in points.items()}
    assert two_view[True, 1] < two_view[True, 1000], "every photo has a partner: two-view points are dropped"
    assert [reports[k]["two_view_tracks"] for k in sorted(reports)] == [False, False, True]


@pytest.mark.parametrize("partners, below, dropped_from, keep", [
    ({"a": 5, "b": 9, "c": 0}, 4, 3, False),  # the photo without a verified pair does not count
    ({"a": 3, "b": 9, "c": 9}, 4, 3, True),
    ({"a": 0, "b": 0}, 4, 2, False),
    ({"a": 3, "b": 9}, 0, 2, False),
    ({"a": 5, "b": 9, "c": 9}, 4, 4, True),  # too few photos to drop them
])
def test_two_view_tracks_follow_the_weakest_matched_photo(partners, below, dropped_from, keep):
    settings = SfmSettings(two_view_tracks_below_partners=below, two_view_tracks_dropped_from_images=dropped_from)
    assert keeps_two_view_tracks(partners, settings) is keep
    assert not keeps_two_view_tracks(partners, replace(settings, two_view_tracks=False))


def test_mapper_settings_reach_pycolmap():
    options = incremental_options(SfmSettings(ba_global_ignore_redundant_points=True, two_view_tracks=False,
                                              abs_pose_min_num_inliers=20, seed=4))
    assert options.mapper.ba_global_ignore_redundant_points3D
    assert options.triangulation.ignore_two_view_tracks
    assert options.mapper.abs_pose_min_num_inliers == 20 and options.mapper.random_seed == 4
