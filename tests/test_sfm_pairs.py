import numpy as np

from wrivinder.sfm.pairs import (
    exhaustive_pairs,
    keypoint_chained,
    names_look_sequential,
    retrieval_pairs,
    sequential_pairs,
    two_hop_pairs,
    unique_pairs,
)


def test_exhaustive_and_unique():
    names = ["a", "b", "c", "d"]
    assert len(exhaustive_pairs(names)) == 6
    assert unique_pairs([("b", "a"), ("a", "b"), ("a", "a"), ("c", "d")]) == [("a", "b"), ("c", "d")]


def test_sequential_pairs_follow_natural_order():
    names = ["IMG_10.jpg", "IMG_2.jpg", "IMG_1.jpg", "IMG_3.jpg"]
    assert names_look_sequential(names)
    assert not names_look_sequential(["front.jpg", "back.jpg"])
    assert sequential_pairs(names, 1) == [("IMG_1.jpg", "IMG_2.jpg"), ("IMG_2.jpg", "IMG_3.jpg"),
                                          ("IMG_3.jpg", "IMG_10.jpg")]


def test_vlad_retrieval_finds_images_of_the_same_place():
    """Three 'places', each with its own visual words: retrieval pairs images within a place."""
    rng = np.random.default_rng(0)
    words = rng.integers(0, 255, (3, 6, 128)).astype(np.float32)
    names, descriptors = [], []
    for place in range(3):
        for view in range(5):
            pick = words[place][rng.integers(0, 6, 400)]
            descriptors.append(np.clip(pick + rng.normal(0, 20, pick.shape), 0, 255).astype(np.uint8))
            names.append(f"p{place}_v{view}")
    pairs = retrieval_pairs(names, descriptors, k=3, n_words=16, rng=np.random.default_rng(1))
    assert len(pairs) == 15 * 3
    assert all(a[:2] == b[:2] for a, b in pairs)


def test_two_hop_pairs_link_photos_that_share_a_neighbour():
    chain = [("a", "b"), ("c", "b"), ("c", "d")]
    assert two_hop_pairs(chain) == {("a", "c"), ("b", "d")}
    assert two_hop_pairs([("a", "b")]) == set()


def test_two_hop_pairs_link_only_the_strongest_partners():
    """A photo with many partners links only those it shares most inliers with."""
    hub = [("hub", "weak", 16), ("strong", "hub", 300), ("hub", "middle", 80)]
    assert two_hop_pairs(hub) == {("middle", "strong"), ("middle", "weak"), ("strong", "weak")}
    assert two_hop_pairs(hub, max_partners=2) == {("middle", "strong")}
    assert two_hop_pairs(hub + [("weak", "other", 20)], max_partners=2) == {("middle", "strong"), ("hub", "other")}


def _matches(*pairs):
    return np.array(pairs, np.int64).reshape(-1, 2)


def test_keypoint_chained_keeps_pairs_linked_through_one_keypoint():
    """a and c both match b's keypoint 7 (a chain through b); d matches other keypoints of b."""
    verified = [("a", "b", _matches((1, 7), (2, 8))), ("b", "c", _matches((7, 3))), ("b", "d", _matches((9, 4))),
                ("a", "x", _matches((5, 0))), ("c", "x", _matches((6, 1))), ("d", "x", _matches((0, 2)))]
    proposals = {("a", "c"), ("a", "d"), ("c", "d")}
    assert keypoint_chained(proposals, verified, free_below=0) == {("a", "c")}
    # a photo with fewer than free_below partners keeps all of its proposals: d has 2
    assert keypoint_chained(proposals, verified, free_below=3) == proposals
    # the link may be through any partner the two share: here x's keypoint 1, matched by c and d
    through_x = verified[:-1] + [("d", "x", _matches((3, 1)))]
    assert keypoint_chained(proposals, through_x, free_below=0) == {("a", "c"), ("c", "d")}
