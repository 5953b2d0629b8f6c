"""Overlap of rotated rectangles: the quantity the Deep Template Matcher learns to predict."""

import cv2
import numpy as np


def rotated_iou(centre_a, size_a, angle_a, centre_b, size_b, angle_b) -> float:
    """Intersection over union of two rotated boxes (exact polygon intersection)."""
    area_a, area_b = size_a[0] * size_a[1], size_b[0] * size_b[1]
    if area_a <= 0 or area_b <= 0:
        return 0.0
    rect_a = (tuple(map(float, centre_a)), tuple(map(float, size_a)), float(angle_a))
    rect_b = (tuple(map(float, centre_b)), tuple(map(float, size_b)), float(angle_b))
    kind, points = cv2.rotatedRectangleIntersection(rect_a, rect_b)
    if kind == cv2.INTERSECT_NONE or points is None:
        return 0.0
    inter = cv2.contourArea(cv2.convexHull(points.astype(np.float32)))
    return float(inter / (area_a + area_b - inter))


def window_ious(footprint, window_size, window_angle, window_centres) -> np.ndarray:
    """IoU of one ``footprint`` (centre, size, angle) with boxes of ``window_size`` turned by
    ``window_angle`` at each of ``window_centres`` (N, 2)."""
    return np.array([rotated_iou(*footprint, c, window_size, window_angle) for c in np.asarray(window_centres, float)])
