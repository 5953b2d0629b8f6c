"""The ``features`` backend: SIFT on enlarged, equalised grey, matching guided by the DTM
placement, ratio test, RANSAC similarity (:func:`ransac_proposal`, which the learned backend
shares). Soft renders give few matches, so it often refuses."""

import cv2
import numpy as np

from ...placement import Placement, fit_similarity_2d
from ..settings import FineSettings
from .score import Proposal, blur, padded_satellite


def _structure_grey(rgb: np.ndarray, up: int) -> np.ndarray:
    """8-bit grey, contrast-equalised, enlarged ``up`` times (SIFT finds few keypoints on a small, soft image)."""
    grey = cv2.cvtColor(np.clip(rgb, 0, 1).astype(np.float32), cv2.COLOR_RGB2GRAY)
    grey = cv2.createCLAHE(clipLimit=3.0, tileGridSize=(4, 4)).apply((grey * 255).astype(np.uint8))
    return cv2.resize(grey, None, fx=up, fy=up, interpolation=cv2.INTER_CUBIC) if up > 1 else grey


def _keypoints(sift, grey, mask, up):
    mask = cv2.resize(mask.astype(np.uint8) * 255, (grey.shape[1], grey.shape[0]), interpolation=cv2.INTER_NEAREST)
    kps, desc = sift.detectAndCompute(grey, mask)
    pts = (np.array([k.pt for k in kps]).reshape(-1, 2) + 0.5) / up  # continuous working pixels
    return pts, desc


def propose(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float) -> Proposal:
    shift_work, pad, sat_work, valid = padded_satellite(side, sat_rgb, base, settings, metres_per_sat_px)
    up = 2 if max(side.shape) < 400 else 1
    sift = cv2.SIFT_create(contrastThreshold=0.01)  # blurred, low-contrast renders
    uz, dz = _keypoints(sift, _structure_grey(side.rgb, up), side.mask, up)
    us, ds = _keypoints(sift, _structure_grey(blur(sat_work, side.sigma), up), valid, up)
    us = us - pad  # satellite keypoints in the render's working pixels (under the DTM placement)
    details = {"keypoints_zenith": len(uz), "keypoints_satellite": len(us)}
    if dz is None or ds is None or len(uz) < 2 or len(us) < 2:
        return Proposal(None, {**details, "reason": "too few keypoints"})
    # guided matching: a render keypoint only looks at satellite keypoints within the shift
    # bound of where the DTM placement puts it, and the ratio test runs among those
    dz, ds = dz.astype(np.float32), ds.astype(np.float32)
    src, dst = [], []
    for i in range(len(uz)):
        near = np.flatnonzero(np.hypot(*(us - uz[i]).T) <= shift_work + 2)
        if len(near) == 0:
            continue
        d = np.linalg.norm(ds[near] - dz[i], axis=1)
        order = np.argsort(d)
        if len(order) == 1 or d[order[0]] < settings.sift_ratio * d[order[1]]:
            src.append(uz[i])
            dst.append(us[near[order[0]]])
    details["ratio_matches"] = len(src)
    if len(src) < settings.min_matches:
        return Proposal(None, {**details, "reason": f"{len(src)} matches pass the ratio test and shift bound"})
    return ransac_proposal(np.array(src, np.float32), np.array(dst, np.float32), side, base, settings, details)


def ransac_proposal(src, dst, side, base: Placement, settings: FineSettings, details: dict) -> Proposal:
    """The placement from matches between the render (``src``) and the satellite under the
    DTM placement (``dst``), both in working pixels: a RANSAC similarity, refitted on its inliers."""
    thr = settings.ransac_px / (base.scale * side.factor)
    A, inliers = cv2.estimateAffinePartial2D(src, dst, method=cv2.RANSAC, ransacReprojThreshold=thr,
                                             maxIters=5000, confidence=0.999)
    n_in = int(inliers.sum()) if inliers is not None else 0
    details["ransac_inliers"] = n_in
    if A is None or n_in < settings.min_matches:
        return Proposal(None, {**details, "reason": f"{n_in} RANSAC inliers"})
    keep = inliers.ravel() > 0
    A = fit_similarity_2d(src[keep] * side.factor, dst[keep] * side.factor)  # zenith px -> corrected zenith px
    M = base.matrix()
    combined = np.column_stack([M[:, :2] @ A[:, :2], M[:, :2] @ A[:, 2] + M[:, 2]])
    return Proposal(Placement.from_matrix(combined, base.zenith_size), details)
