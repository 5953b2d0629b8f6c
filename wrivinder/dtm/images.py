"""Image preparation shared by the matchers: the tile at the working resolution, the zenith
render turned and scaled into satellite orientation, and the structure images compared."""

from dataclasses import dataclass

import cv2
import numpy as np

from ..placement import Placement


@dataclass
class Template:
    """The render warped by one candidate (rotation, scale) into an upright canvas whose
    centre is the render's centre."""

    rgb: np.ndarray  # (h, w, 3) float32 in [0, 1], holes filled from their surroundings
    mask: np.ndarray  # (h, w) float32 in [0, 1], where the render saw the ground
    rotation_deg: float
    scale: float  # working pixels per zenith pixel


def resample_tile(rgb: np.ndarray, factor: float) -> np.ndarray:
    """Tile at ``factor`` x its resolution, float32 [0, 1]; continuous coordinates scale by
    ``factor`` exactly (cv2.resize keeps the pixel corners aligned)."""
    img = rgb.astype(np.float32) / 255
    if abs(factor - 1) < 1e-6:
        return img
    size = (max(1, round(img.shape[1] * factor)), max(1, round(img.shape[0] * factor)))
    return cv2.resize(img, size, interpolation=cv2.INTER_AREA if factor < 1 else cv2.INTER_LINEAR)


def ground_extent(rgba: np.ndarray) -> tuple[int, int, int]:
    """The render's covered ground: its bounding box's width and height in render pixels, and
    how many pixels it covers (0, 0, 0 for none)."""
    ys, xs = np.nonzero(rgba[..., 3] > 127)
    if xs.size == 0:
        return 0, 0, 0
    return int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1), int(xs.size)


def fill_off_ground(tile: np.ndarray, valid: np.ndarray | None) -> np.ndarray:
    """The tile with its holes (alpha 0, nodata) in its mean ground colour: flat, so they hold
    no structure to match."""
    if valid is None:
        return tile
    return np.where(valid[..., None], tile, tile[valid].mean(0).astype(tile.dtype))


def fill_holes(rgb: np.ndarray, mask: np.ndarray, sigma: float = 4.0) -> np.ndarray:
    """Normalised convolution: colours under the mask spread into the holes, so edges of the
    mask do not read as image edges."""
    w = cv2.GaussianBlur(mask, (0, 0), sigma)[..., None]
    spread = cv2.GaussianBlur(rgb * mask[..., None], (0, 0), sigma) / np.maximum(w, 1e-6)
    return np.where(mask[..., None] > 0.5, rgb, spread).astype(np.float32)


def warp_template(rgba: np.ndarray, rotation_deg: float, scale: float) -> Template:
    """Zenith RGBA (uint8) -> the canvas it covers on the tile at this rotation and scale."""
    h, w = rgba.shape[:2]
    corners = Placement((0.0, 0.0), rotation_deg, scale, (w, h)).outline()
    half = np.ceil(np.abs(corners).max(0))
    size = (int(2 * half[0]), int(2 * half[1]))  # even, so the centre is a pixel corner
    M = Placement((half[0], half[1]), rotation_deg, scale, (w, h)).matrix_index()
    interp = cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR
    warped = cv2.warpAffine(rgba.astype(np.float32) / 255, M, size, flags=interp, borderValue=0)
    mask = (warped[..., 3] > 0.5).astype(np.float32)
    rgb = warped[..., :3] / np.maximum(warped[..., 3:], 1e-6)
    return Template(fill_holes(np.clip(rgb, 0, 1), mask), mask, rotation_deg, scale)


def grey(rgb: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(rgb.astype(np.float32), cv2.COLOR_RGB2GRAY)


def gradient_magnitude(img: np.ndarray, sigma: float = 1.0) -> np.ndarray:
    """Edge strength of a grey image after a little smoothing (lighting-robust structure)."""
    smooth = cv2.GaussianBlur(img, (0, 0), sigma)
    gx = cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3)
    return np.sqrt(gx * gx + gy * gy)


def erode(mask: np.ndarray, pixels: int) -> np.ndarray:
    if pixels <= 0:
        return mask
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * pixels + 1, 2 * pixels + 1))
    return cv2.erode(mask, kernel)
