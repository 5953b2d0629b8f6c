"""Lists of image pairs to match: all of them, capture-order neighbours, the top-k neighbours
by a VLAD descriptor built from the scene's own SIFT features, and the two-hop neighbours of
pairs already verified (``matching`` decides which a scene gets)."""

import re
from collections import defaultdict

import numpy as np
from scipy.cluster.vq import kmeans2


def exhaustive_pairs(names) -> list[tuple[str, str]]:
    return [(a, b) for i, a in enumerate(names) for b in names[i + 1:]]


def _natural_key(name: str):
    return [int(tok) if tok.isdigit() else tok for tok in re.split(r"(\d+)", name)]


def names_look_sequential(names) -> bool:
    """True when every name carries a number and the numbers are distinct (e.g. IMG_0001.jpg...)."""
    numbers = [re.findall(r"\d+", n) for n in names]
    if not all(numbers):
        return False
    last = [int(n[-1]) for n in numbers]
    return len(set(last)) == len(last)


def capture_order(names) -> list[str]:
    """The names by their numbers (IMG_2.jpg before IMG_10.jpg)."""
    return sorted(names, key=_natural_key)


def sequential_pairs(names, overlap: int) -> list[tuple[str, str]]:
    ordered = capture_order(names)
    return [(ordered[i], ordered[j]) for i in range(len(ordered))
            for j in range(i + 1, min(i + 1 + overlap, len(ordered)))]


def vlad(descriptors: list[np.ndarray], n_words: int, rng: np.random.Generator,
         sample_per_image: int = 300) -> np.ndarray:
    """One L2-normalised VLAD vector per image (intra-normalised, signed square root)."""
    root = [np.sqrt(np.abs(d.astype(np.float32)) / max(float(np.abs(d).sum(1).mean()), 1e-9)) for d in descriptors]
    sample = np.vstack([d[rng.choice(len(d), min(len(d), sample_per_image), replace=False)] for d in root if len(d)])
    k = int(min(n_words, max(2, len(sample) // 20)))
    centroids, _ = kmeans2(sample, k, iter=20, minit="++", seed=rng)
    out = np.zeros((len(root), k * sample.shape[1]), np.float32)
    for i, d in enumerate(root):
        if not len(d):
            continue
        assign = np.argmin((centroids ** 2).sum(1)[None] - 2 * d @ centroids.T, axis=1)
        resid = np.zeros_like(centroids)
        np.add.at(resid, assign, d - centroids[assign])
        resid /= np.maximum(np.linalg.norm(resid, axis=1, keepdims=True), 1e-12)
        v = resid.ravel()
        v = np.sign(v) * np.sqrt(np.abs(v))
        out[i] = v / max(np.linalg.norm(v), 1e-12)
    return out


def retrieval_pairs(names, descriptors, k: int, n_words: int, rng) -> list[tuple[str, str]]:
    """Each image paired with its ``k`` most similar images by VLAD cosine similarity."""
    g = vlad(descriptors, n_words, rng)
    sim = g @ g.T
    np.fill_diagonal(sim, -np.inf)
    nearest = np.argsort(-sim, axis=1)[:, :k]
    return [(names[i], names[j]) for i in range(len(names)) for j in nearest[i]]


def unique_pairs(pairs) -> list[tuple[str, str]]:
    seen, out = set(), []
    for a, b in pairs:
        key = (a, b) if a < b else (b, a)
        if a != b and key not in seen:
            seen.add(key)
            out.append(key)
    return out


def two_hop_pairs(pairs, max_partners: int | None = None) -> set[tuple[str, str]]:
    """Sorted name pairs (a, c), a != c, linked through some b by ``pairs``: photos that both
    overlap a third are the likeliest to overlap each other. ``pairs``: (a, b) or (a, b,
    inliers). With ``max_partners``, b links only that many of its partners, those it shares
    most inliers with: a photo of a dense walk has dozens of partners, and linking them all
    proposes pairs by the square of that, most of which do not overlap."""
    partners: dict[str, list] = {}
    for a, b, *inliers in pairs:
        strength = inliers[0] if inliers else 0
        partners.setdefault(a, []).append((-strength, b))
        partners.setdefault(b, []).append((-strength, a))
    out = set()
    for linked in partners.values():
        ordered = sorted(b for _, b in sorted(set(linked))[:max_partners])
        out.update((a, c) for i, a in enumerate(ordered) for c in ordered[i + 1:])
    return out


def keypoint_chained(proposals, verified, free_below: int) -> set[tuple[str, str]]:
    """The proposed pairs (a, c) that a keypoint of some photo b links: matched with a keypoint
    of a in the verified pair (a, b) and with one of c in (b, c). Two photos that see the same
    spot of a third are likely to see each other; two that see different ends of it rarely are
    (on V2, 3 % of such two-hop pairs verify). A photo with fewer than ``free_below`` verified
    partners keeps every pair proposed to it: its few links are where a walk breaks.
    ``verified``: (name a, name b, (M, 2) inlier matches: a's keypoint, b's)."""
    matched_with = defaultdict(dict)  # photo -> partner -> the photo's keypoints matched with it
    for a, b, matches in verified:
        matched_with[a][b] = set(np.asarray(matches)[:, 0].tolist())
        matched_with[b][a] = set(np.asarray(matches)[:, 1].tolist())
    out = set()
    for a, c in proposals:
        if min(len(matched_with[a]), len(matched_with[c])) < free_below or any(
                not matched_with[b][a].isdisjoint(matched_with[b][c])
                for b in matched_with[a].keys() & matched_with[c].keys()):
            out.add((a, c))
    return out
