"""Self-supervised training pairs from the satellite tile alone: a template crop with the
render's shape (turned, rescaled, degraded) and a larger candidate region around it, with
the true IoU of the template's footprint and every window the search would score."""

from dataclasses import dataclass

import cv2
import numpy as np

from ..placement import Placement
from .boxes import window_ious
from .degrade import degrade
from .images import fill_holes


@dataclass
class PairBatch:
    templates: np.ndarray  # (B, h, w, 3) float32
    masks: np.ndarray  # (B, h, w) float32
    regions: np.ndarray  # (B, H, W, 3) float32
    ious: np.ndarray  # (B, n_y, n_x) true IoU of the footprint with each window


@dataclass
class PairSampler:
    """``canvases``: masks of the render at each search rotation (all the same padded size);
    ``footprint_size``: the render's w, h in working pixels; the windows step by ``stride``."""

    tile: np.ndarray  # (H, W, 3) float32 working resolution
    canvases: list  # [(rotation_deg, mask (h, w))]
    footprint_size: tuple
    stride: int
    margin: int  # working pixels of region around the template on each side (multiple of stride)
    rotation_jitter_deg: float
    scale_jitter: float
    degrade: bool = True

    def region_size(self) -> tuple:
        h, w = self.canvases[0][1].shape
        return h + 2 * self.margin, w + 2 * self.margin

    def window_centres(self, region_origin) -> np.ndarray:
        """(n_y, n_x, 2) tile coordinates of every window centre in a region."""
        h, w = self.canvases[0][1].shape
        H, W = self.region_size()
        xs = region_origin[0] + w / 2 + np.arange(0, W - w + 1, self.stride)
        ys = region_origin[1] + h / 2 + np.arange(0, H - h + 1, self.stride)
        return np.stack(np.meshgrid(xs, ys), axis=-1)

    def sample(self, rng):
        """One pair: template, mask, region, IoU per window."""
        rotation, canvas_mask = self.canvases[rng.integers(len(self.canvases))]
        h, w = canvas_mask.shape
        H, W = self.region_size()
        tile_h, tile_w = self.tile.shape[:2]
        jitter = float(rng.uniform(-self.rotation_jitter_deg, self.rotation_jitter_deg))
        scale = float(np.exp(rng.uniform(-np.log1p(self.scale_jitter), np.log1p(self.scale_jitter))))
        shift = rng.uniform(-self.margin, self.margin, 2)
        origin = np.array([rng.integers(0, tile_w - W + 1), rng.integers(0, tile_h - H + 1)], float)
        centre = origin + np.array([W, H]) / 2 + shift
        # template pixel u shows tile point centre + scale R(jitter) (u - canvas centre)
        M = Placement(tuple(centre), jitter, scale, (w, h)).matrix_index()
        crop = cv2.warpAffine(self.tile, M, (w, h), flags=cv2.WARP_INVERSE_MAP | cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_REFLECT)
        mask = canvas_mask
        if self.degrade:
            crop, mask = degrade(rng, crop, canvas_mask)
        template = fill_holes(crop, mask)
        x0, y0 = int(origin[0]), int(origin[1])
        region = self.tile[y0:y0 + H, x0:x0 + W]
        footprint = (centre, tuple(scale * np.asarray(self.footprint_size, float)), rotation + jitter)
        centres = self.window_centres(origin)
        ious = window_ious(footprint, self.footprint_size, rotation, centres.reshape(-1, 2)).reshape(centres.shape[:2])
        return template, mask, region, ious.astype(np.float32)

    def batch(self, rng, size: int) -> PairBatch:
        parts = [self.sample(rng) for _ in range(size)]
        return PairBatch(*(np.stack(p) for p in zip(*parts)))
