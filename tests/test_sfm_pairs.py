import numpy as np

from wrivinder.sfm.pairs import (exhaustive_pairs, names_look_sequential, retrieval_pairs, sequential_pairs,
                                 skeleton_pairs, unique_pairs)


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


def test_skeleton_pairs_span_the_walk_at_a_bounded_cost():
    names = [f"walk_{i:04d}.jpg" for i in range(1, 301)]
    pairs = skeleton_pairs(names[::-1], 60)
    members = sorted({n for pair in pairs for n in pair})
    assert len(members) == 60 and len(pairs) == 60 * 59 // 2
    assert members[0] == "walk_0001.jpg" and members[-1] == "walk_0296.jpg"  # every 5th, start to end
    assert ("walk_0001.jpg", "walk_0296.jpg") in pairs  # the loop's closure
    assert len(skeleton_pairs(names[:40], 60)) == 40 * 39 // 2  # small scenes: all of them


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
