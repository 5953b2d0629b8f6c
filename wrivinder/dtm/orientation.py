"""A rotation prior for built-up scenes: facades, kerbs and roads run along a few directions
that repeat every 90 degrees, in the render and in the tile alike. Their dominant direction
(gradient angles quadrupled, magnitude-weighted) fixes the render's rotation up to a
quarter turn when both images show it clearly."""

import cv2
import numpy as np

from .images import erode, grey


def dominant_direction(rgb: np.ndarray, mask: np.ndarray | None = None) -> tuple[float, float]:
    """Dominant edge direction modulo 90 degrees, and its coherence in [0, 1]."""
    g = cv2.GaussianBlur(grey(rgb), (0, 0), 1.0)
    gx, gy = cv2.Sobel(g, cv2.CV_32F, 1, 0), cv2.Sobel(g, cv2.CV_32F, 0, 1)
    weight = np.hypot(gx, gy) * (1.0 if mask is None else erode(mask.astype(np.float32), 3))
    total = float(weight.sum())
    if total <= 0:
        return 0.0, 0.0
    z = (weight * np.exp(4j * np.arctan2(gy, gx))).sum()
    return float(np.degrees(np.angle(z)) / 4 % 90), float(abs(z) / total)


def manhattan_rotations(render_rgb, render_mask, tile_rgb, half_width_deg: float, step_deg: float,
                        min_coherence: float):
    """Candidate rotations around the four quarter-turns that align the render's dominant
    direction with the tile's; None when either image has no clear direction."""
    render_dir, render_coh = dominant_direction(render_rgb, render_mask)
    tile_dir, tile_coh = dominant_direction(tile_rgb)
    info = {"render_direction_deg": render_dir, "render_coherence": render_coh,
            "tile_direction_deg": tile_dir, "tile_coherence": tile_coh}
    if min(render_coh, tile_coh) < min_coherence:
        return None, {**info, "used": False}
    base = (tile_dir - render_dir) % 90
    offsets = np.arange(-half_width_deg, half_width_deg + 1e-9, step_deg)
    rotations = np.sort(np.concatenate([(base + k * 90 + offsets) % 360 for k in range(4)]))
    return rotations, {**info, "used": True, "base_deg": base}
