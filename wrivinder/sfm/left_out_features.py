"""A second look at the photos the mapper and the ground resection left out: their SIFT again,
denser, matched with the registered photos they matched best and with each other.

What keeps V2's last photos out is too few matches, not too few pairs (benchmarks/README.md,
session 18): they look across a road at bare asphalt, where SIFT at its default contrast
threshold finds little. At a lower threshold the same photos match their neighbours two to
four times as often (IMG_0054-IMG_0052: 23 -> 93 verified matches with denser features on
both; 26 with this photo's alone). Only the left-out photos are extracted again, so the
registered photos' keypoints, which the models' points refer to, stay as they are, and the
cost stays with the few photos that need it (12 photos of V2: about 25 s).
"""

import sqlite3
from pathlib import Path

import pycolmap

from .features import extraction_options
from .matching import match_listed, named_pair_values
from .pairs import names_look_sequential, sequential_pairs, unique_pairs


def match_counts(database) -> dict[tuple[str, str], int]:
    """Raw (not verified) matches of every matched pair, by sorted names."""
    return {tuple(sorted((a, b))): len(matches)
            for a, b, matches in named_pair_values(database, pycolmap.Database.read_all_matches)}


def strongest_partners(photo, others, counts, n: int) -> list[str]:
    """The ``n`` of ``others`` that ``photo`` had the most raw matches with (``counts``, by sorted
    names; ties by name), leaving out those it did not match at all."""
    count = lambda other: counts.get((photo, other) if photo < other else (other, photo), 0)  # noqa: E731
    return [other for other in sorted(others, key=lambda o: (-count(o), o))[:n] if count(other) > 0]


def retry_pairs(names, left_out, registered, counts, candidates: int, sequential: int) -> list[tuple[str, str]]:
    """Each left-out photo with the ``candidates`` registered photos it had the most raw
    matches with, its ``sequential`` capture-order neighbours either side when the names follow
    the capture, and every left-out photo it matched at all: a photo reached through another
    left-out photo needs that pair too."""
    count = lambda a, b: counts.get((a, b) if a < b else (b, a), 0)  # noqa: E731
    pairs = []
    for photo in left_out:
        pairs += [(photo, other) for other in strongest_partners(photo, registered, counts, candidates)]
        pairs += [(photo, other) for other in left_out if other != photo and count(photo, other) > 0]
    if sequential and names_look_sequential(names):
        left = set(left_out)
        pairs += [(a, b) for a, b in sequential_pairs(names, sequential) if (a in left) != (b in left)]
    return unique_pairs(pairs)


def forget_features(database, names) -> None:
    """Delete the photos' keypoints, descriptors, matches and two-view geometries, so that they
    are extracted and matched afresh. pycolmap deletes these per pair or for all photos only, so
    this goes through COLMAP's SQLite schema (pair_id = smaller id * 2147483647 + larger id)."""
    db = pycolmap.Database.open(str(database))
    try:
        ids = [db.read_image_with_name(name).image_id for name in names]
    finally:
        db.close()
    listed = ",".join(str(int(i)) for i in ids)
    with sqlite3.connect(database) as con:
        for table in ("keypoints", "descriptors"):
            con.execute(f"DELETE FROM {table} WHERE image_id IN ({listed})")
        for table in ("matches", "two_view_geometries"):
            con.execute(f"DELETE FROM {table} WHERE pair_id / 2147483647 IN ({listed}) "
                        f"OR pair_id % 2147483647 IN ({listed})")
    con.close()


def redetect_left_out(database, images_dir, names, left_out, registered, work: Path, settings) -> int:
    """Extract ``left_out`` again with denser SIFT (``settings.left_out_peak_threshold``,
    ``left_out_max_num_features``) into ``database`` and match them (``retry_pairs``); return
    how many pairs were matched."""
    pairs = retry_pairs(names, left_out, registered, match_counts(database), settings.left_out_candidates,
                        settings.graph_sequential_overlap)
    forget_features(database, left_out)
    extraction = extraction_options(settings.max_image_size, settings.left_out_max_num_features, settings.threads,
                                    settings.affine_shape, settings.left_out_peak_threshold)
    # the photos keep their database rows and cameras; only their features are new
    pycolmap.extract_features(database, images_dir, image_names=list(left_out), extraction_options=extraction,
                              device=pycolmap.Device.cpu)
    if pairs:
        match_listed(database, pairs, work / "pairs_left_out.txt", settings.threads, settings.seed)
    return len(pairs)
