"""The ``ecc`` backend: OpenCV's ECC, coarse to fine, translation -> Euclidean -> affine,
projected to a similarity. It maximises one global correlation, so shadows pull it."""

import cv2
import numpy as np

from ...placement import Placement
from ..settings import FineSettings
from .score import Proposal, blur, continuous_matrix, lab, padded_satellite


def _ecc_image(rgb: np.ndarray) -> np.ndarray:
    """ECC's input: grey plus the chroma (a*, b*), scaled so that the chroma carries the
    grass / paving / roof contrasts as strongly as brightness carries shading."""
    cielab = lab(rgb)
    return (cielab[..., 0] / 100 + (cielab[..., 1] + cielab[..., 2]) / 64).astype(np.float32)


def _find_ecc(template, target, W, template_mask, target_mask, motion):
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 200, 1e-6)
    if hasattr(cv2, "findTransformECCWithMask"):  # OpenCV >= 4.12: masks on both sides
        return cv2.findTransformECCWithMask(template, target, template_mask, target_mask, W, motion, criteria, 1)
    return cv2.findTransformECC(template, target, W, motion, criteria, target_mask, 1)


ECC_LEVELS = ((4.0, cv2.MOTION_TRANSLATION, "translation"), (2.0, cv2.MOTION_EUCLIDEAN, "euclidean"),
              (1.0, cv2.MOTION_AFFINE, "affine"))


def propose(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float) -> Proposal:
    _, pad, sat_work, valid = padded_satellite(side, sat_rgb, base, settings, metres_per_sat_px)
    template = _ecc_image(side.rgb)
    target = _ecc_image(sat_work)
    W = np.array([[1, 0, pad], [0, 1, pad]], np.float32)
    tmask, vmask = side.mask.astype(np.uint8), valid.astype(np.uint8)
    levels = []
    for widen, motion, name in ECC_LEVELS:  # coarse to fine (blur in multiples of the score's), freer each time
        sigma = max(side.sigma, 0.5) * widen
        try:
            rho, W_new = _find_ecc(blur(template, sigma), blur(target, sigma), W.copy(), tmask, vmask, motion)
            W = W_new
            levels.append({"motion": name, "blur_work_px": sigma, "rho": float(rho)})
        except cv2.error as err:
            levels.append({"motion": name, "blur_work_px": sigma, "error": str(err).strip().splitlines()[-1][:200]})
    if all("error" in lv for lv in levels):
        return Proposal(None, {"levels": levels, "reason": "ECC did not converge at any level"})
    # v_index = W u_index over working pixels; zenith z = f * u; satellite = base(f (v - pad))
    Wc = continuous_matrix(W.astype(float))
    A = Wc[:, :2]
    t = side.factor * (Wc[:, 2] - pad)
    M = base.matrix()
    combined = np.column_stack([M[:, :2] @ A, M[:, :2] @ t + M[:, 2]])
    try:
        placement = Placement.from_matrix(combined, base.zenith_size)
    except ValueError as err:
        return Proposal(None, {"levels": levels, "reason": str(err)})
    return Proposal(placement, {"levels": levels, "affine_work": W})
