"""Pair matching on the tiny scene: the grown pair graph against all pairs."""

import shutil
from dataclasses import replace

import cv2
import numpy as np
import pycolmap

from wrivinder.scene import check_images
from wrivinder.sfm.features import extract
from wrivinder.sfm.matching import (
    cheap_pass,
    fewest_partners,
    largest_scale,
    match_scene,
    partner_counts,
    verified_pairs,
    write_reduced_database,
)
from wrivinder.sfm.settings import SfmSettings


def test_largest_scale_reads_affine_and_similarity_keypoints():
    affine = np.array([[0, 0, 1, 0, 0, 1], [0, 0, 3, 0, 0, 3], [0, 0, 2, 0, 0, 2]], np.float32)
    assert largest_scale(affine, 2).tolist() == [1, 2]
    similarity = np.array([[0, 0, 5, 0], [0, 0, 1, 0], [0, 0, 4, 0]], np.float32)
    assert largest_scale(similarity, 1).tolist() == [0]


def test_partner_counts_count_each_photo_of_a_pair():
    counts = partner_counts({("a", "b"), ("a", "c"), ("b", "c"), ("a", "d")}, ["a", "b", "c", "d", "e"])
    assert counts == {"a": 3, "b": 2, "c": 2, "d": 1, "e": 0}
    assert fewest_partners(counts) == 1 and fewest_partners({"a": 0}) == 0


def _features(images, tmp_path, settings):
    names = check_images(images, 3)
    database = tmp_path / "features.db"
    extract(database, images, names, settings.camera_model, settings.max_image_size,
            settings.max_num_features, settings.threads, settings.affine_shape)
    return names, database


def test_reduced_database_keeps_the_largest_features(tiny_scene, tmp_path):
    settings = SfmSettings(threads=1)
    _, database = _features(tiny_scene / "images", tmp_path, settings)
    write_reduced_database(database, tmp_path / "reduced.db", 100)
    full, reduced = pycolmap.Database.open(str(database)), pycolmap.Database.open(str(tmp_path / "reduced.db"))
    image = full.read_all_images()[0].image_id
    keypoints = np.asarray(full.read_keypoints(image))
    kept = largest_scale(keypoints, 100)
    assert np.allclose(np.asarray(reduced.read_keypoints(image)), keypoints[kept])
    assert np.array_equal(np.asarray(reduced.read_descriptors(image).data),
                          np.asarray(full.read_descriptors(image).data)[kept])
    assert reduced.num_keypoints_for_image(image) == 100 < full.num_keypoints_for_image(image)
    full.close()
    reduced.close()


def _with_elsewhere(tiny_scene, tmp_path):
    """The tiny scene's photos and 6 textured ones that no other photo sees."""
    images = tmp_path / "images"
    shutil.copytree(tiny_scene / "images", images)
    rng = np.random.default_rng(0)
    for i in range(6):
        noise = cv2.GaussianBlur(rng.integers(0, 255, (240, 320, 3), dtype=np.uint8), (5, 5), 2)
        cv2.imwrite(str(images / f"elsewhere_{i}.png"), noise)
    return images


def test_screened_cheap_pass_keeps_the_pairs_the_whole_pass_verifies(tiny_scene, tmp_path):
    """The screen on fewer features drops pairs before the cheap pass, but none that the cheap
    pass on every pair verifies; pairs matched in full anyway are not matched cheaply too."""
    whole = SfmSettings(threads=1, prepass_features=256, prepass_screen_features=0)
    names, features = _features(_with_elsewhere(tiny_scene, tmp_path), tmp_path, whole)
    for label in ("whole", "screened"):
        (tmp_path / label).mkdir()
    verified, matched = cheap_pass(features, names, tmp_path / "whole", whole)
    assert matched == 153 and len(verified) >= 20
    anyway = set(sorted(verified)[:5])  # as the capture-order pairs are
    screened, screened_matched = cheap_pass(features, names, tmp_path / "screened",
                                            replace(whole, prepass_screen_features=128), anyway)
    listed = {tuple(line.split()) for line in (tmp_path / "screened" / "prepass_pairs.txt").read_text().splitlines()}
    assert screened_matched == len(listed) < 153 - 5 and not listed & anyway
    assert verified - anyway <= listed  # on the tiny scene these have 7+ screen matches, 3 needed
    # a pair at COLMAP's 15 inliers may pass in one run and fail in another
    assert screened <= listed and len(screened ^ (verified - anyway)) <= 2
    assert sorted(p.name for p in (tmp_path / "screened").iterdir()) == ["prepass_pairs.txt"]  # no database left


def test_grown_pairs_find_what_all_pairs_verify(tiny_scene, tmp_path):
    """With photos of somewhere else beside the scene's, the grown graph matches far fewer
    pairs than all of them yet keeps >= 90 % of the pairs that all-pairs matching verifies."""
    images = _with_elsewhere(tiny_scene, tmp_path)
    settings = SfmSettings(threads=1, pair_graph_min_images=5, prepass_features=256)
    names, features = _features(images, tmp_path, settings)
    verified = {}
    for grow in (False, True):
        database = tmp_path / f"{grow}.db"
        shutil.copy(features, database)
        (tmp_path / str(grow)).mkdir()
        chosen = settings if grow else SfmSettings(threads=1)
        report = match_scene(names, database, tmp_path / str(grow), chosen, np.random.default_rng(0))
        verified[grow] = verified_pairs(database)
    assert report.method.startswith("prepass256") and report.rounds >= 1
    assert report.prepass_pairs == 153 and report.pairs <= 0.6 * 153 and report.prepass_verified > 0
    assert len(verified[False]) <= 66  # the pairs with a photo of elsewhere are matched but fail
    assert verified[True] <= verified[False]
    assert len(verified[True]) >= 0.9 * len(verified[False])
