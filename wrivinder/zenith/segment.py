"""Ground segmentation of the SfM points: which backend runs, and the learned one.

``geometric`` (default) leaves the ground to :func:`~wrivinder.zenith.vertical.find_vertical`
alone (the plane below the cameras). ``learned`` runs a local transformers semantic
segmentation checkpoint (SegFormer, BEiT, DPT, UperNet, ... through
``AutoModelForSemanticSegmentation``; Mask2Former / MaskFormer through
``AutoModelForUniversalSegmentation``) on every registered photo, labels each SfM point by
majority vote of the classes at its observations, and calls a point ground when its class
is one of the paper's ground classes. Without weights the geometric backend runs and the
reason is reported; weights named but unusable are an InputError."""

import logging
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from ..checkpoints import load_checkpoint, read_rgb, require_transformers
from ..errors import InputError
from .settings import SegmentationSettings

log = logging.getLogger(__name__)

# The paper's ground-relevant classes (COCO-Stuff names): traversable ground, floor materials, bridges.
GROUND_CLASSES = ("road", "sidewalk", "grass", "dirt", "gravel", "pavement", "ground-other", "sand", "playingfield",
                  "marble", "stone", "tile", "wood", "carpet", "platform", "bridge",
                  "floor-marble", "floor-stone", "floor-tile", "floor-wood")


def normalise_label(name: str) -> str:
    """Case, "-"/"_"/" " separators and COCO panoptic's "-merged" suffix do not matter:
    "Ground_Other", "ground other" and "ground-other" all give "groundother"."""
    words = [w for w in re.split(r"[\s_\-/]+", str(name).strip().lower()) if w]
    if words and words[-1] == "merged":
        words = words[:-1]
    return "".join(words)


def ground_label_ids(id2label: dict, ground_classes=None) -> set[int]:
    """Class ids of a model whose label names are ground classes (default: the paper's)."""
    wanted = {normalise_label(n) for n in (GROUND_CLASSES if ground_classes is None else ground_classes)}
    return {int(i) for i, name in id2label.items() if normalise_label(name) in wanted}


def majority_vote(point_index: np.ndarray, labels: np.ndarray, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Per point, the most frequent of the labels seen at its observations (-1 where it has
    none; a tie goes to the lower class id) and that label's share of the votes."""
    point_index = np.asarray(point_index, np.int64)
    labels = np.asarray(labels, np.int64)
    winner = np.full(n_points, -1, np.int64)
    share = np.zeros(n_points)
    if point_index.size == 0:
        return winner, share
    pairs, counts = np.unique(np.stack([point_index, labels], 1), axis=0, return_counts=True)
    # per point: highest count first, then lowest label
    order = np.lexsort((pairs[:, 1], -counts, pairs[:, 0]))
    pairs, counts = pairs[order], counts[order]
    first = np.r_[True, pairs[1:, 0] != pairs[:-1, 0]]
    totals = np.bincount(point_index, minlength=n_points)
    winner[pairs[first, 0]] = pairs[first, 1]
    share[pairs[first, 0]] = counts[first] / totals[pairs[first, 0]]
    return winner, share


class Segmenter:
    """A local semantic-segmentation checkpoint: RGB photo -> (H, W) class ids."""

    def __init__(self, weights, key: str = "zenith.segmentation.weights"):
        require_transformers(weights, key)
        from transformers import AutoModelForSemanticSegmentation, AutoModelForUniversalSegmentation

        self.model, self.processor = load_checkpoint(
            weights, key, [AutoModelForSemanticSegmentation, AutoModelForUniversalSegmentation])
        self.id2label = {int(k): str(v) for k, v in self.model.config.id2label.items()}

    @torch.inference_mode()
    def __call__(self, rgb: np.ndarray) -> np.ndarray:
        h, w = rgb.shape[:2]
        inputs = self.processor(images=rgb, return_tensors="pt")
        outputs = self.model(**inputs)
        if hasattr(self.processor, "post_process_semantic_segmentation"):
            seg = self.processor.post_process_semantic_segmentation(outputs, target_sizes=[(h, w)])[0]
        else:  # logits (1, C, h', w') -> class ids at photo size
            seg = torch.nn.functional.interpolate(outputs.logits, size=(h, w), mode="bilinear",
                                                  align_corners=False)[0].argmax(0)
        return np.asarray(seg.cpu().numpy(), np.int64)


def label_points(observations, images_dir, segment, n_points: int, downscale: float = 1.0):
    """Class of each SfM point by majority vote over the photos that see it.

    ``observations``: :func:`~wrivinder.splat.views.image_observations`; ``segment``: RGB ->
    class-id map at the size it was given. Returns (labels, vote share, photos used)."""
    point_rows, point_labels = [], []
    for obs in observations:
        if len(obs.point_index) == 0:
            continue
        classes = segment(read_rgb(Path(images_dir) / obs.name, downscale))
        point_rows.append(obs.point_index)
        point_labels.append(obs.values_in(classes))
    if not point_rows:
        return np.full(n_points, -1, np.int64), np.zeros(n_points), 0
    labels, share = majority_vote(np.concatenate(point_rows), np.concatenate(point_labels), n_points)
    return labels, share, len(point_rows)


BACKENDS = ("geometric", "learned")  # zenith.segmentation.backend: the plane below the cameras, or a local model


@dataclass
class GroundLabels:
    """What the segmentation backend says about the SfM points."""
    backend: str  # the one that ran: geometric | learned
    mask: np.ndarray | None  # (N,) bool, learned ground labels; None for geometric
    report: dict = field(default_factory=dict)


def segment_ground(settings: SegmentationSettings, rec, images_dir, n_points: int) -> GroundLabels:
    """Run the configured backend. ``learned`` without weights falls back to geometric (logged
    and reported); weights that cannot be loaded raise InputError."""
    report = {"requested": settings.backend, "weights": settings.weights}
    if settings.backend not in BACKENDS:
        raise ValueError(f"zenith.segmentation.backend must be one of {BACKENDS}, got {settings.backend!r}")
    if settings.backend == "geometric":
        reason = "zenith.segmentation.backend is geometric (no learned model)"
        log.info("zenith: geometric ground: %s", reason)
        return GroundLabels("geometric", None, {**report, "backend": "geometric", "reason": reason})
    if not settings.weights:
        reason = ("zenith.segmentation.weights is not set (no local checkpoint; nothing is downloaded): "
                  "geometric ground used")
        log.warning("zenith: learned segmentation skipped: %s", reason)
        return GroundLabels("geometric", None, {**report, "backend": "geometric", "reason": reason})
    if images_dir is None:
        raise ValueError("learned ground segmentation needs the photos (images_dir)")
    from ..sfm.model import image_observations

    t0 = time.perf_counter()
    segmenter = Segmenter(settings.weights)
    ground_ids = ground_label_ids(segmenter.id2label, settings.ground_classes)
    if not ground_ids:
        raise InputError(settings.weights, "none of the model's class names is a ground class "
                                           f"({sorted(segmenter.id2label.values())[:12]}...); "
                                           "list them in zenith.segmentation.ground_classes")
    labels, share, photos = label_points(image_observations(rec), images_dir, segmenter, n_points,
                                         settings.downscale)
    mask = np.isin(labels, sorted(ground_ids))
    counts = np.bincount(labels[labels >= 0], minlength=max(segmenter.id2label) + 1)
    report.update(backend="learned", reason="local checkpoint loaded", model=type(segmenter.model).__name__,
                  photos=photos, labelled_points=int((labels >= 0).sum()), ground_points=int(mask.sum()),
                  of_points=n_points, mean_vote_share=float(share[labels >= 0].mean()) if photos else None,
                  ground_classes={segmenter.id2label[i]: int(counts[i]) for i in sorted(ground_ids)},
                  seconds=time.perf_counter() - t0)
    log.info("zenith: learned segmentation labelled %d of %d SfM points ground (%d photos)", mask.sum(), n_points,
             photos)
    return GroundLabels("learned", mask, report)
