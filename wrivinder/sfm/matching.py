"""Which photo pairs are matched, and matching them into the COLMAP database.

Up to ``pair_graph_min_images`` photos every pair is matched. Above that, and up to
``exhaustive_max_images``, matching all pairs wastes most of its time: on V2 (150 photos of
a walk, not ours) 805 of 11,175 pairs verify, and matching them all takes 80 % of SfM. So
the pairs are grown instead: a cheap exhaustive pass on each photo's ``prepass_features``
largest-scale keypoints (in a copy of the database) and the next few photos in capture
order seed the graph. That pass first screens every pair on each photo's
``prepass_screen_features`` largest-scale features, an exact search 3x cheaper per pair, and
matches only the pairs with ``prepass_screen_min_matches`` mutual matches there (preemptive
matching, as in Wu's VisualSFM), less the capture-order pairs, which are matched with every
feature anyway. The pairs verified so far propose their two-hop neighbours (two photos that both
see a third often see each other), which are matched next, until no new pair is proposed. On
V2 that matches 3,320 pairs and keeps 98 % of the pairs all-pairs matching verifies, every
photo with any verified pair among them (benchmarks/README.md).
A photo proposes pairs among only its ``graph_max_partners`` strongest partners: on our
dense 160-photo walk, where a photo has dozens, proposing among all of them matched 6,625
pairs for 1,960 verified; 12 partners match 2,132 and keep every photo. A two-hop pair is
matched only where a keypoint of the photo between them is matched in both its pairs
(``pairs.keypoint_chained``), or where one of the two has fewer than
``graph_chain_free_below`` partners yet: on V2, 2,280 pairs -> 1,768, 6 of 769 verified pairs
lost (none with 30 inliers or more), 145 of 150 photos posed as before.
Above ``exhaustive_max_images``, VLAD retrieval plus sequential neighbours.
Listed pairs are matched as COLMAP matches them, by ``descriptor_index``, which builds each photo's
descriptor index once for all the graph's rounds (on V2 matching 118 -> 87 s, session 30).
"""

import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pycolmap

from .descriptor_index import IndexMatcher
from .pairs import (
    exhaustive_pairs,
    keypoint_chained,
    names_look_sequential,
    retrieval_pairs,
    sequential_pairs,
    two_hop_pairs,
    unique_pairs,
)
from .settings import SfmSettings

# a pair is verified from this many two-view inliers (COLMAP's default, which the stage keeps)
MIN_VERIFIED_INLIERS = pycolmap.TwoViewGeometryOptions().min_num_inliers


@dataclass
class MatchReport:
    """What the matching did, for sfm.json."""
    pairs: int  # pairs matched with every feature
    method: str
    rounds: int = 1  # graph growth rounds (1 for a fixed pair list)
    prepass_pairs: int = 0  # pairs matched on the reduced features only (screened, not in capture order)
    prepass_verified: int = 0


def _verification(seed: int) -> pycolmap.TwoViewGeometryOptions:
    """Seeded: unseeded RANSAC changes which weak pairs pass from run to run."""
    verification = pycolmap.TwoViewGeometryOptions()
    verification.ransac.random_seed = seed
    return verification


def _matching(threads: int) -> pycolmap.FeatureMatchingOptions:
    """COLMAP's matching on ``threads`` cores, with one thread more: its threads wait while one
    of them builds a photo's descriptor index or reads the database, and 2 threads kept 1.8 of
    2 cores busy. 3 on 2 cores matched 444 pairs of V2 in 20.4-21.0 s against 22.6-22.9 s, for
    the same CPU seconds and the same verified pairs (benchmarks/README.md, session 24)."""
    matching = pycolmap.FeatureMatchingOptions()
    matching.num_threads = threads + 1
    return matching


def match_all(database, threads: int, seed: int) -> None:
    pycolmap.match_exhaustive(database, matching_options=_matching(threads), verification_options=_verification(seed),
                              device=pycolmap.Device.cpu)


def match_listed(database, pairs, pairs_file: Path, threads: int, seed: int) -> None:
    """Match and verify the name pairs ``pairs`` into ``database``, as COLMAP does
    (``descriptor_index``)."""
    IndexMatcher(database, threads).match(pairs, pairs_file, _verification(seed))


def named_pair_values(database, read) -> list[tuple[str, str, object]]:
    """(name a, name b, value) of each pair that ``read`` (a ``pycolmap.Database`` reader such as
    ``read_all_matches``) returns as pair ids and values."""
    db = pycolmap.Database.open(str(database))
    try:
        name_of = {img.image_id: img.name for img in db.read_all_images()}
        pair_ids, values = read(db)
    finally:
        db.close()
    return [(*(name_of[i] for i in pycolmap.pair_id_to_image_pair(pair_id)), value)
            for pair_id, value in zip(pair_ids, values)]


def pair_inliers(database) -> list[tuple[str, str, int]]:
    """(name a, name b, two-view inliers) of every matched pair in ``database``, failed ones
    included (0 or a few inliers)."""
    read = pycolmap.Database.read_two_view_geometry_num_inliers
    return [(a, b, int(n)) for a, b, n in named_pair_values(database, read)]


def verified_pair_inliers(database) -> list[tuple[str, str, int]]:
    """(name a, name b, inliers) of the pairs that passed verification."""
    return [(a, b, n) for a, b, n in pair_inliers(database) if n >= MIN_VERIFIED_INLIERS]


def verified_pair_matches(database) -> list[tuple[str, str, np.ndarray]]:
    """(name a, name b, (M, 2) inlier matches: a's keypoint, b's) of the pairs that passed
    verification."""
    return [(a, b, np.asarray(g.inlier_matches)) for a, b, g in
            named_pair_values(database, pycolmap.Database.read_two_view_geometries)
            if len(g.inlier_matches) >= MIN_VERIFIED_INLIERS]


def verified_pairs(database) -> set[tuple[str, str]]:
    """Name pairs (sorted) whose two-view geometry passed verification."""
    return {(a, b) if a < b else (b, a) for a, b, _ in verified_pair_inliers(database)}


def partner_counts(pairs, names) -> dict[str, int]:
    """How many partners each photo of ``names`` has in ``pairs`` (name pairs; 0: none)."""
    counts = dict.fromkeys(names, 0)
    for pair in pairs:
        for name in pair:
            counts[name] = counts.get(name, 0) + 1
    return counts


def fewest_partners(counts: dict[str, int]) -> int:
    """The fewest partners of a photo that has any (0 when none has): a photo with no verified
    pair cannot register, so it is not the weakest link of the ones that can."""
    return min((n for n in counts.values() if n > 0), default=0)


def largest_scale(keypoints: np.ndarray, n: int) -> np.ndarray:
    """Indices (ascending) of the ``n`` keypoints of largest scale: the most repeatable
    across viewpoints, and the ones a coarse look at the photo would see. Columns are
    COLMAP's x, y then scale/orientation (4) or the affine frame a11, a12, a21, a22 (6)."""
    if keypoints.shape[1] == 6:
        scale = np.abs(keypoints[:, 2] * keypoints[:, 5] - keypoints[:, 3] * keypoints[:, 4])
    else:
        scale = keypoints[:, 2]
    return np.sort(np.argsort(-scale, kind="stable")[:n])


def write_reduced_database(database, reduced, n_features: int) -> None:
    """A copy of ``database`` in which each photo keeps its ``n_features`` largest-scale features."""
    shutil.copy(database, reduced)
    db = pycolmap.Database.open(str(reduced))
    try:
        ids = [img.image_id for img in db.read_all_images()]
        features = {i: (np.asarray(db.read_keypoints(i)), db.read_descriptors(i)) for i in ids}
        db.clear_keypoints()
        db.clear_descriptors()
        for i, (keypoints, descriptors) in features.items():
            keep = largest_scale(keypoints, n_features)
            db.write_keypoints(i, keypoints[keep].astype(np.float32))
            db.write_descriptors(i, pycolmap.FeatureDescriptors(descriptors.type, np.asarray(descriptors.data)[keep]))
    finally:
        db.close()


def screen_matches(database, work: Path, settings: SfmSettings) -> dict[tuple[str, str], int]:
    """Mutual ratio-test matches of each pair (sorted names; those with any) on each photo's
    ``prepass_screen_features`` largest-scale features, matched exhaustively and not verified.
    COLMAP's descriptor index searches exactly below 512 descriptors a photo and builds an
    inverted file (k-means) from 512 on, so 511 features cost 14 s on V2 against 20 s for 512
    and 46 s for 1,024 (benchmarks/README.md, session 24)."""
    screen = work / "screen.db"
    write_reduced_database(database, screen, settings.prepass_screen_features)
    matching = _matching(settings.threads)
    matching.skip_geometric_verification = True
    every_match = _verification(settings.seed)
    every_match.min_num_inliers = 1  # COLMAP writes a pair's matches only from this many
    pycolmap.match_exhaustive(screen, matching_options=matching, verification_options=every_match,
                              device=pycolmap.Device.cpu)
    counts = named_pair_values(screen, pycolmap.Database.read_num_matches)
    screen.unlink()
    return {((a, b) if a < b else (b, a)): int(n) for a, b, n in counts}


def screened_pairs(database, work: Path, settings: SfmSettings) -> list[tuple[str, str]]:
    """The pairs with at least ``prepass_screen_min_matches`` ``screen_matches``, the pairs worth
    the cheap pass: at 3 matches, on V2 2,236 of 11,175, holding all 332 that the cheap pass on
    every pair verifies; on our 160-photo walk 8,220 of 12,720, all 1,192; on our 100-photo
    synth_density_03 3,812 of 3,814 (benchmarks/README.md, sessions 24 and 26)."""
    return sorted(pair for pair, n in screen_matches(database, work, settings).items()
                  if n >= settings.prepass_screen_min_matches)


def screens(settings: SfmSettings) -> bool:
    """Whether the cheap pass is screened: only where the screen's features are fewer."""
    return 0 < settings.prepass_screen_features < settings.prepass_features


def cheap_pass(database, names, work: Path, settings: SfmSettings, matched_anyway=frozenset()) -> tuple[set, int]:
    """(name pairs verified, pairs matched) on each photo's ``prepass_features`` largest-scale
    features: every pair, or those ``screened_pairs`` keeps but ``matched_anyway`` (sorted name
    pairs that the first round matches with every feature whatever this pass finds)."""
    reduced = work / "prepass.db"
    write_reduced_database(database, reduced, settings.prepass_features)
    if screens(settings):  # the screen's features are the largest of these: a sixth of V2's to copy
        pairs = [pair for pair in screened_pairs(reduced, work, settings) if pair not in matched_anyway]
        if pairs:
            match_listed(reduced, pairs, work / "prepass_pairs.txt", settings.threads, settings.seed)
        matched = len(pairs)
    else:
        match_all(reduced, settings.threads, settings.seed)
        matched = len(exhaustive_pairs(names))
    verified = verified_pairs(reduced)
    reduced.unlink()
    return verified, matched


def grow_pairs(database, names, work: Path, settings: SfmSettings) -> MatchReport:
    """Seed with the reduced-feature pass (and capture-order neighbours), then match the
    two-hop neighbours of the verified pairs until none is new."""
    in_order = set()
    if names_look_sequential(names) and settings.graph_sequential_overlap:
        in_order = set(unique_pairs(sequential_pairs(names, settings.graph_sequential_overlap)))
    seed, prepass_pairs = cheap_pass(database, names, work, settings, in_order)
    prepass_verified = len(seed)
    method = f"prepass{settings.prepass_features}"
    method += f"_screen{settings.prepass_screen_features}" if screens(settings) else ""
    if in_order:
        seed |= in_order
        method += f"+sequential{settings.graph_sequential_overlap}"
    matched, new, rounds = set(), seed, 0
    matcher = IndexMatcher(database, settings.threads)  # each photo's index built once for every round
    while new and rounds < settings.max_graph_rounds:
        rounds += 1
        matcher.match(sorted(new), work / f"pairs{rounds}.txt", _verification(settings.seed))
        matched |= new
        verified = verified_pair_matches(database)
        new = two_hop_pairs([(a, b, len(m)) for a, b, m in verified], settings.graph_max_partners) - matched
        if settings.graph_keypoint_chains:
            new = keypoint_chained(new, verified, settings.graph_chain_free_below)
    return MatchReport(len(matched), method + "+two_hop", rounds, prepass_pairs, prepass_verified)


def retrieved_pairs(names, database, settings: SfmSettings, rng) -> tuple[list, str]:
    """VLAD top-k neighbours, plus capture-order neighbours when the names follow it."""
    db = pycolmap.Database.open(str(database))
    try:
        by_name = {img.name: img.image_id for img in db.read_all_images()}
        descriptors = [np.asarray(db.read_descriptors(by_name[n]).data) for n in names]
    finally:
        db.close()
    pairs = retrieval_pairs(names, descriptors, settings.retrieval_k, settings.vlad_words, rng)
    method = f"vlad_top{settings.retrieval_k}"
    if names_look_sequential(names):
        pairs += sequential_pairs(names, settings.sequential_overlap)
        method += f"+sequential{settings.sequential_overlap}"
    return unique_pairs(pairs), method


def match_scene(names, database, work: Path, settings: SfmSettings, rng) -> MatchReport:
    """Match the photos' pairs by the method their number calls for (module docstring)."""
    if len(names) > settings.exhaustive_max_images:
        pairs, method = retrieved_pairs(names, database, settings, rng)
        match_listed(database, pairs, work / "pairs.txt", settings.threads, settings.seed)
        return MatchReport(len(pairs), method)
    if len(names) >= settings.pair_graph_min_images:
        return grow_pairs(database, names, work, settings)
    match_all(database, settings.threads, settings.seed)
    return MatchReport(len(exhaustive_pairs(names)), "exhaustive")
