"""Shared by the dtm tests: a textured tile with a render-like crop pasted at a known placement."""

import cv2
import numpy as np

from wrivinder.placement import Placement


def textured_tile(seed: int, size: int = 320) -> np.ndarray:
    """(size, size, 3) float32: coloured blobs at several scales (no repeating structure)."""
    rng = np.random.default_rng(seed)
    tile = np.zeros((size, size, 3), np.float32)
    for cells, amp in ((4, 0.4), (12, 0.25), (40, 0.15)):
        coarse = rng.uniform(-amp, amp, (cells, cells, 3)).astype(np.float32)
        tile += cv2.resize(coarse, (size, size), interpolation=cv2.INTER_CUBIC)
    return np.clip(tile + 0.5, 0, 1)


def render_like(seed: int, w: int = 60, h: int = 40) -> np.ndarray:
    """(h, w, 4) uint8 RGBA: a texture with an irregular covered region."""
    rgb = textured_tile(seed, max(w, h))[:h, :w]
    alpha = np.zeros((h, w), np.uint8)
    cv2.ellipse(alpha, (w // 2, h // 2), (w // 2 - 2, h // 2 - 2), 0, 0, 360, 255, -1)
    alpha[: h // 4, : w // 3] = 0
    return np.dstack([(rgb * 255).astype(np.uint8), alpha])


def paste(tile: np.ndarray, rgba: np.ndarray, placement: Placement) -> np.ndarray:
    """The tile with the render drawn at ``placement`` (working pixels)."""
    size = (tile.shape[1], tile.shape[0])
    warped = cv2.warpAffine(rgba.astype(np.float32) / 255, placement.matrix_index(), size, flags=cv2.INTER_LINEAR)
    a = warped[..., 3:]
    return (tile * (1 - a) + warped[..., :3] * a).astype(np.float32)
