"""The ``learned`` backend: a cross-modal keypoint matcher from a local transformers
checkpoint, then the features backend's matching guard and RANSAC similarity.

The paper matches the zenith render to the satellite with MatchAnything; its EfficientLoFTR
variant is published as a transformers checkpoint (``EfficientLoFTRForKeypointMatching``),
and LightGlue / SuperGlue checkpoints load the same way (``AutoModelForKeypointMatching``).
Only a local folder named in config is read; nothing is downloaded."""

import numpy as np
import torch

from ...checkpoints import load_checkpoint, require_transformers
from ...placement import Placement
from ..settings import FineSettings
from .features import ransac_proposal
from .score import Proposal, padded_satellite

KEY = "geolocate.fine.learned_weights"
SUBPIXEL = 16  # keypoint resolution asked of the post-processing


class KeypointMatcher:
    """A local keypoint-matching checkpoint: two RGB images -> matched points and scores."""

    def __init__(self, weights, key: str = KEY):
        require_transformers(weights, key)
        from transformers import AutoModelForKeypointMatching

        self.model, self.processor = load_checkpoint(weights, key, [AutoModelForKeypointMatching])

    @torch.inference_mode()
    def __call__(self, rgb0: np.ndarray, rgb1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(n, 2) points of ``rgb0``, (n, 2) matched points of ``rgb1`` (continuous pixels of
        each image as given, sub-pixel) and (n,) scores. Images: (h, w, 3) uint8."""
        inputs = self.processor([[rgb0, rgb1]], return_tensors="pt")
        outputs = self.model(**inputs)
        # each model pairs its keypoints its own way, which its processor's post-processing
        # knows; it truncates to whole pixels of the sizes given, so ask for 1/SUBPIXEL pixels
        sizes = [[(rgb0.shape[0] * SUBPIXEL, rgb0.shape[1] * SUBPIXEL),
                  (rgb1.shape[0] * SUBPIXEL, rgb1.shape[1] * SUBPIXEL)]]
        pair = self.processor.post_process_keypoint_matching(outputs, sizes, threshold=0.0)[0]
        pts0, pts1 = (pair[k].float().cpu().numpy().reshape(-1, 2) for k in ("keypoints0", "keypoints1"))
        # + 0.5: a truncated coordinate stands for its sub-pixel cell's centre
        return ((pts0 + 0.5) / SUBPIXEL, (pts1 + 0.5) / SUBPIXEL,
                pair["matching_scores"].float().cpu().numpy().reshape(-1))


def _to_uint8(rgb: np.ndarray) -> np.ndarray:
    return (np.clip(rgb, 0, 1) * 255).round().astype(np.uint8)


def learned_backend(matcher):
    """The ``learned`` backend around a keypoint matcher (``(rgb0, rgb1) -> pts0, pts1,
    scores``): the render against the satellite warped under the DTM placement (so the
    matcher sees both the same way up), matches kept inside the coverage and the shift
    bound, then the features backend's RANSAC similarity."""

    def _learned(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float) -> Proposal:
        shift_work, pad, sat_work, valid = padded_satellite(side, sat_rgb, base, settings, metres_per_sat_px)
        uz, us, scores = matcher(_to_uint8(side.rgb), _to_uint8(sat_work))
        details = {"learned_matches": len(uz)}
        keep = scores >= settings.learned_min_score
        for pts, mask in ((uz, side.mask), (us, valid)):  # on the covered render, on the tile
            ij = np.floor(pts).astype(int)
            inside = (ij[:, 0] >= 0) & (ij[:, 1] >= 0) & (ij[:, 0] < mask.shape[1]) & (ij[:, 1] < mask.shape[0])
            keep &= inside
            keep[inside] &= mask[ij[inside, 1], ij[inside, 0]]
        us = us - pad  # satellite matches in the render's working pixels (under the DTM placement)
        keep &= np.hypot(*(us - uz).T) <= shift_work + 2
        details["kept_matches"] = int(keep.sum())
        if keep.sum() < settings.min_matches:
            return Proposal(None, {**details,
                                   "reason": f"{int(keep.sum())} matches score >= {settings.learned_min_score} "
                                             "inside the coverage and shift bound"})
        return ransac_proposal(uz[keep].astype(np.float32), us[keep].astype(np.float32), side, base, settings, details)

    return _learned
