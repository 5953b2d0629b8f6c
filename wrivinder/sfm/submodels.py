"""The models SfM found beside the largest: which are geolocated on their own, and what links
them: photos registered in two models, and photo pairs verified across models.

A photo in two models must be placed at one place by both; a photo pair verified by
two-view geometry with many inliers sees the same ground, so its photos must be placed near
each other. The merge of the models' geolocations checks both (``geolocate.merge``). Weak
verified pairs across models are mostly look-alikes (on a split V2 walk, every pair across
two separate corners had 15-21 inliers and photos 44-64 m apart), so every pair is recorded
with its inliers and the merge decides which to trust.
"""

from pathlib import Path

import pycolmap

from ..io import atomic_dir
from .matching import pair_inliers
from .model import write_ground_posed

# enough to judge agreement; a split walk can share hundreds of weak pairs
MAX_PAIRS_PER_MODEL_PAIR = 20


def model_image_names(rec: pycolmap.Reconstruction) -> list[str]:
    return sorted(rec.image(i).name for i in rec.reg_image_ids())


def cross_model_pairs(database, models: list[pycolmap.Reconstruction]) -> list[dict]:
    """What links models (indices as in ``models``): the photos registered in both (COLMAP's
    mapper may register one photo in several models: ``shared``) and the verified photo pairs
    whose photos lie in different models, the strongest ``MAX_PAIRS_PER_MODEL_PAIR`` of each
    pair of models."""
    models_of: dict[str, set] = {}
    for k, rec in enumerate(models):
        for name in model_image_names(rec):
            models_of.setdefault(name, set()).add(k)
    by_models: dict[tuple, list] = {}
    for name, ks in models_of.items():
        for ka in ks:
            for kb in ks:
                if ka < kb:
                    by_models.setdefault((ka, kb), []).append((name, name, None))
    for a, b, count in pair_inliers(database):
        if count <= 0:
            continue
        for ka in models_of.get(a, ()):
            for kb in models_of.get(b, ()):
                if ka < kb:
                    by_models.setdefault((ka, kb), []).append((a, b, count))
                elif kb < ka:
                    by_models.setdefault((kb, ka), []).append((b, a, count))
    pairs = []
    for (ka, kb), found in sorted(by_models.items()):
        shared = sorted(p for p in found if p[2] is None)
        pairs += [{"models": [ka, kb], "images": [a, a], "shared": True} for a, _, _ in shared]
        verified = sorted({p for p in found if p[2] is not None}, key=lambda p: (-p[2], p[0], p[1]))
        pairs += [{"models": [ka, kb], "images": [a, b], "inliers": count}
                  for a, b, count in verified[:MAX_PAIRS_PER_MODEL_PAIR]]
    return pairs


def models_to_geolocate(models: list[pycolmap.Reconstruction], min_images: int) -> list[int]:
    """The largest model (index 0), and every other that adds ``min_images`` photos or more
    to those already chosen (largest first): COLMAP's mapper may register one photo in
    several models, and a model of photos placed already is not worth its splat."""
    chosen, covered = [], set()
    for k, rec in enumerate(models):
        names = set(model_image_names(rec))
        if k == 0 or len(names - covered) >= min_images:
            chosen.append(k)
            covered |= names
    return chosen


def write_submodels(models: list[pycolmap.Reconstruction], indices, out_dir, ground_posed: dict) -> None:
    """Write the models ``indices`` other than the largest to ``out_dir/<index>`` (COLMAP
    binary, with the names of its photos posed on the ground, ``ground_posed[index]``); the
    folder exists, maybe empty, either way."""
    with atomic_dir(out_dir) as tmp:
        for k in indices:
            if k > 0:
                (Path(tmp) / str(k)).mkdir()
                models[k].write(Path(tmp) / str(k))
                write_ground_posed(Path(tmp) / str(k), ground_posed.get(k, []))
