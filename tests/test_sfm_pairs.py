import numpy as np

from wrivinder.sfm.pairs import (
    exhaustive_pairs,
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
