"""Bilinear sampling of an image at arbitrary points with cv2.remap.

cv2.remap needs 2-D maps below 32767 in each dimension, so the points go in rows of a
fixed width."""

import cv2
import numpy as np

BLOCK = 1024


def sample_points(img: np.ndarray, x, y, border=cv2.BORDER_CONSTANT) -> np.ndarray:
    """Values of ``img`` at (x, y) in cv2 pixel coordinates (pixel centres at integers): (N, C) or (N,)."""
    x = np.asarray(x, np.float32).ravel()
    y = np.asarray(y, np.float32).ravel()
    n = x.size
    rows = int(np.ceil(n / BLOCK)) or 1
    pad = rows * BLOCK - n
    xm = np.pad(x, (0, pad)).reshape(rows, BLOCK)
    ym = np.pad(y, (0, pad)).reshape(rows, BLOCK)
    out = cv2.remap(img, xm, ym, cv2.INTER_LINEAR, borderMode=border)
    return out.reshape(rows * BLOCK, -1)[:n] if out.ndim == 3 else out.reshape(-1)[:n]
