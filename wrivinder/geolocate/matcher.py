"""A learned cross-modal keypoint matcher for fine alignment (``fine.backend: learned``).

The paper matches the zenith render to the satellite with MatchAnything; its EfficientLoFTR
variant is published as a transformers checkpoint (``EfficientLoFTRForKeypointMatching``),
and LightGlue / SuperGlue checkpoints load the same way (``AutoModelForKeypointMatching``).
Only a local folder named in config is read; nothing is downloaded."""

import logging

import numpy as np
import torch

from ..checkpoints import load_checkpoint, require_transformers

log = logging.getLogger(__name__)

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
