"""Make a clean satellite crop look like a splat render: blur, blobby intensity jitter,
colour shifts, noise, and holes where no photo saw the ground."""

import cv2
import numpy as np


def smooth_field(rng, shape, cells: int, amplitude: float, channels: int = 1) -> np.ndarray:
    """Low-frequency random field ~ N(0, amplitude) on ``cells`` x ``cells`` control points."""
    coarse = rng.normal(0, amplitude, (cells, cells, channels)).astype(np.float32)
    field = cv2.resize(coarse, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)
    return field.reshape(shape[0], shape[1], channels)


def random_holes(rng, mask: np.ndarray, max_holes: int = 3) -> np.ndarray:
    """Cut up to ``max_holes`` ellipses out of the mask (roofs, occluders, unseen ground)."""
    out = mask.copy()
    h, w = mask.shape
    for _ in range(rng.integers(0, max_holes + 1)):
        centre = (int(rng.uniform(0, w)), int(rng.uniform(0, h)))
        axes = (int(rng.uniform(0.05, 0.25) * w), int(rng.uniform(0.05, 0.25) * h))
        cv2.ellipse(out, centre, axes, float(rng.uniform(0, 180)), 0, 360, 0.0, -1)
    return out


def degrade(rng, rgb: np.ndarray, mask: np.ndarray):
    """(h, w, 3) float32 [0, 1] crop and its mask -> (rendered-looking crop, reduced mask)."""
    out = cv2.GaussianBlur(rgb, (0, 0), float(rng.uniform(0.3, 2.0)))
    out = out * np.exp(smooth_field(rng, out.shape[:2], int(rng.integers(3, 9)), 0.15, 1))
    gain = rng.uniform(0.8, 1.2, 3).astype(np.float32)
    bias = rng.uniform(-0.08, 0.08, 3).astype(np.float32)
    out = np.clip(out * gain + bias, 0, 1) ** float(rng.uniform(0.7, 1.4))
    grey = out.mean(axis=2, keepdims=True)
    out = grey + float(rng.uniform(0.6, 1.3)) * (out - grey)
    out = out + rng.normal(0, 0.02, out.shape).astype(np.float32)
    return np.clip(out, 0, 1).astype(np.float32), random_holes(rng, mask)
