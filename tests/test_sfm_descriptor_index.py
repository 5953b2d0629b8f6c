"""COLMAP's matching with kept descriptor indices: the same matches and two-view geometries as
pycolmap's own matcher, each photo's index built once."""

import shutil

import numpy as np
import pycolmap

import wrivinder.sfm.descriptor_index as descriptor_index
from wrivinder.scene import check_images
from wrivinder.sfm.descriptor_index import IndexMatcher, build_index, nearest_passing
from wrivinder.sfm.features import extract
from wrivinder.sfm.matching import _verification, match_listed
from wrivinder.sfm.settings import SfmSettings


def _geometries(database) -> dict:
    """pair id -> (configuration, inlier matches, raw matches) of every matched pair."""
    db = pycolmap.Database.open(str(database))
    try:
        ids, geometries = db.read_two_view_geometries()
        matches = dict(zip(*db.read_all_matches()))
    finally:
        db.close()
    return {k: (int(g.config), np.asarray(g.inlier_matches).tolist(), np.asarray(matches[k]).tolist())
            for k, g in zip(ids, geometries)}


def test_the_matches_and_geometries_are_colmaps_own(tiny_scene, tmp_path, monkeypatch):
    settings = SfmSettings(threads=2)
    images = tiny_scene / "images"
    names = check_images(images, 3)
    features = tmp_path / "features.db"
    extract(features, images, names, settings.camera_model, settings.max_image_size, settings.max_num_features,
            settings.threads, settings.affine_shape)
    db = pycolmap.Database.open(str(features))
    counts = [db.num_descriptors_for_image(image.image_id) for image in db.read_all_images()]
    db.close()
    assert min(counts) >= descriptor_index.MIN_INDEXED_DESCRIPTORS  # the inverted file, not the exact search
    first = [(a, b) for i, a in enumerate(names[:6]) for b in names[i + 1:6]]
    second = [(a, b) for a in names[:6] for b in names[6:9]]  # photos indexed in the first call, and new ones
    for label in ("colmap", "ours"):
        shutil.copy(features, tmp_path / f"{label}.db")
    for k, pairs in enumerate((first, second)):
        match_listed(tmp_path / "colmap.db", pairs, tmp_path / f"colmap{k}.txt", 2, 0)
    built = []
    monkeypatch.setattr(descriptor_index, "build_index", lambda d: built.append(len(d)) or build_index(d))
    matcher = IndexMatcher(tmp_path / "ours.db", 2)
    for k, pairs in enumerate((first, second)):
        matcher.match(pairs, tmp_path / f"ours{k}.txt", _verification(0))
    assert len(built) == 9  # once per photo over both calls
    matcher.match(first[:2], tmp_path / "again.txt", _verification(0))  # matched already: skipped, as COLMAP does
    assert (tmp_path / "again.txt").read_text() == "" and len(built) == 9
    ours, colmap = _geometries(tmp_path / "ours.db"), _geometries(tmp_path / "colmap.db")
    assert len(ours) == len(first) + len(second)
    assert ours == colmap
    assert sum(config == 2 for config, _, _ in ours.values()) >= 10  # most are verified (calibrated)


def test_the_ratio_and_distance_tests_are_colmaps():
    rng = np.random.default_rng(0)
    indexed = rng.integers(0, 60, (20, 128)).astype(np.uint8)
    near = indexed[3].astype(np.int64) + np.r_[1, np.zeros(127, int)]  # one unit from photo's 3rd
    twin = np.vstack([indexed, indexed[5]])  # two equally near: the ratio test refuses both
    far = np.full(128, 255)  # nearest more than 0.7 descriptor norms away
    found = nearest_passing(build_index(twin), np.vstack([near, indexed[5], far]).astype(np.uint8))
    assert found.tolist() == [3, -1, -1]
    assert nearest_passing(build_index(indexed), np.zeros((0, 128), np.uint8)).tolist() == []
