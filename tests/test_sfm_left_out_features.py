"""The photos left out, extracted again with denser SIFT and matched afresh: which pairs, and
that only their features change."""

import cv2  # noqa: F401  (before pycolmap: the other order crashes PNG writes)
import pycolmap
import pytest

from wrivinder.sfm.features import extract
from wrivinder.sfm.left_out_features import match_counts, redetect_left_out, retry_pairs
from wrivinder.sfm.matching import match_all
from wrivinder.sfm.settings import SfmSettings


def test_a_left_out_photo_is_paired_with_its_best_matched_photos_its_capture_neighbours_and_the_other_left_out():
    names = [f"IMG_{i:04d}.jpg" for i in range(1, 11)]
    left = ["IMG_0005.jpg", "IMG_0008.jpg"]
    registered = [n for n in names if n not in left]
    counts = {("IMG_0001.jpg", "IMG_0005.jpg"): 40, ("IMG_0005.jpg", "IMG_0010.jpg"): 25,
              ("IMG_0005.jpg", "IMG_0009.jpg"): 3, ("IMG_0005.jpg", "IMG_0008.jpg"): 12}
    pairs = set(retry_pairs(names, left, registered, counts, candidates=2, sequential=1))
    assert pairs == {("IMG_0001.jpg", "IMG_0005.jpg"), ("IMG_0005.jpg", "IMG_0010.jpg"),  # its two best
                     ("IMG_0005.jpg", "IMG_0008.jpg"),  # the other left-out photo it matched
                     ("IMG_0004.jpg", "IMG_0005.jpg"), ("IMG_0005.jpg", "IMG_0006.jpg"),  # capture order
                     ("IMG_0007.jpg", "IMG_0008.jpg"), ("IMG_0008.jpg", "IMG_0009.jpg")}
    assert not set(retry_pairs(["a.jpg", "b.jpg", "c.jpg"], ["a.jpg"], ["b.jpg", "c.jpg"], {}, 2, 1))  # no numbers


@pytest.fixture(scope="module")
def matched_tiny(tiny_scene, tmp_path_factory):
    work = tmp_path_factory.mktemp("left_out")
    names = sorted(p.name for p in (tiny_scene / "images").iterdir())
    settings = SfmSettings(threads=1)
    extract(work / "database.db", tiny_scene / "images", names, settings.camera_model, settings.max_image_size,
            settings.max_num_features, 1, settings.affine_shape)
    match_all(work / "database.db", 1, 0)
    return work, tiny_scene / "images", names, settings


def _features(database):
    db = pycolmap.Database.open(str(database))
    try:
        images = {image.name: image for image in db.read_all_images()}
        return ({name: (image.image_id, image.camera_id, db.num_keypoints_for_image(image.image_id))
                 for name, image in images.items()}, db.num_cameras())
    finally:
        db.close()


def test_the_left_out_photos_get_denser_features_and_new_matches_and_the_others_keep_theirs(matched_tiny):
    work, images_dir, names, settings = matched_tiny
    left, registered = names[:2], names[2:]
    before, cameras = _features(work / "database.db")
    expected_pairs = retry_pairs(names, left, registered, match_counts(work / "database.db"),
                                 settings.left_out_candidates, settings.graph_sequential_overlap)
    matched = redetect_left_out(work / "database.db", images_dir, names, left, registered, work, settings)
    after, cameras_after = _features(work / "database.db")
    assert matched == len(expected_pairs) > 0 and cameras_after == cameras
    for name in names:
        image_id, camera_id, keypoints = after[name]
        assert (image_id, camera_id) == before[name][:2]  # the same rows, the same camera
        if name in left:
            assert keypoints > 1.2 * before[name][2]
        else:
            assert keypoints == before[name][2]  # the models' points refer to these
    counts = match_counts(work / "database.db")
    with_left = {pair for pair in counts if set(pair) & set(left)}
    assert with_left == set(expected_pairs)  # matched afresh; no match left that points at old keypoints
    assert all(counts[pair] > 0 for pair in expected_pairs)
