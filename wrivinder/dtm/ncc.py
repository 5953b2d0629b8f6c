"""The classical baseline: masked zero-mean normalised cross-correlation of the render and
the tile over rotations and scales, on chroma (CIE Lab a*, b*: what shadows and sun leave
alone), intensity or gradient magnitude."""

import cv2
import numpy as np

from .images import erode, gradient_magnitude, grey, warp_template
from .scores import ScoreMaps

MODES = {"ncc": ("chroma",), "ncc_intensity": ("intensity",), "ncc_gradient": ("gradient",),
         "ncc_all": ("chroma", "intensity", "gradient")}


def _structure(img: np.ndarray, mode: str) -> np.ndarray:
    if mode == "chroma":
        return np.ascontiguousarray(cv2.cvtColor(img.astype(np.float32), cv2.COLOR_RGB2Lab)[..., 1:])
    g = grey(img)
    return g if mode == "intensity" else gradient_magnitude(g)


def _masked_ncc(image_padded, pad, tile_shape, template, mask) -> np.ndarray:
    """Score for every centre (integer continuous coordinate 0..W, 0..H) of the tile."""
    h, w = template.shape[:2]
    if template.ndim == 3:
        mask = np.repeat(mask[..., None], template.shape[2], axis=2)
    res = cv2.matchTemplate(image_padded, template, cv2.TM_CCOEFF_NORMED, mask=mask)
    res = np.where(np.isfinite(res), np.clip(res, -1, 1), -1).astype(np.float32)
    y0, x0 = pad - h // 2, pad - w // 2
    return res[y0:y0 + tile_shape[0] + 1, x0:x0 + tile_shape[1] + 1]


def ncc_score_maps(tile: np.ndarray, zenith_rgba: np.ndarray, base_scale: float, rotations_deg, scale_factors,
                   backend: str = "ncc", progress=None) -> ScoreMaps:
    """``tile``: (H, W, 3) float32 at the working resolution; ``base_scale``: working pixels
    per zenith pixel. Modes of the backend are averaged."""
    modes = MODES[backend]
    templates = [[warp_template(zenith_rgba, r, base_scale * s) for r in rotations_deg] for s in scale_factors]
    pad = max(max(t.mask.shape) for row in templates for t in row) // 2 + 1
    fill = [float(v) for v in tile.reshape(-1, 3).mean(0)]
    padded = cv2.copyMakeBorder(tile, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=fill)
    images = {m: _structure(padded, m) for m in modes}
    H, W = tile.shape[:2]
    scores = np.zeros((len(scale_factors), len(rotations_deg), H + 1, W + 1), np.float32)
    for si, row in enumerate(templates):
        for ri, t in enumerate(row):
            for m in modes:
                mask = erode(t.mask, 2) if m == "gradient" else t.mask
                if mask.sum() < 16:
                    raise ValueError("the zenith render covers too little ground to match")
                scores[si, ri] += _masked_ncc(images[m], pad, (H, W), _structure(t.rgb, m), mask) / len(modes)
            if progress is not None:
                progress.update(1)
    return ScoreMaps(scores, 1.0, np.asarray(rotations_deg, float), np.asarray(scale_factors, float))
