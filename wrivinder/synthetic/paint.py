"""Paint the ground albedo of a planned world into a top-down raster (RGB + detail amplitude)."""

import cv2
import numpy as np

from .plan import WorldPlan
from .textures import smooth_noise

# albedo (linear RGB) and how strongly the fine detail texture modulates it
MATERIALS = {
    "asphalt": ((0.20, 0.20, 0.21), 0.5),
    "parking": ((0.24, 0.24, 0.25), 0.5),
    "sidewalk": ((0.56, 0.55, 0.52), 0.45),
    "lawn": ((0.20, 0.36, 0.12), 0.8),
    "plaza": ((0.62, 0.52, 0.42), 0.45),
    "gravel": ((0.55, 0.50, 0.42), 0.8),
    "brick": ((0.46, 0.21, 0.15), 0.45),
    "flowers_red": ((0.58, 0.09, 0.14), 1.0),
    "flowers_yellow": ((0.78, 0.62, 0.08), 1.0),
}
SHIFT = 4  # sub-pixel bits for cv2 drawing


class GroundRaster:
    """World xy <-> raster pixels for a north-up raster centred on the origin."""

    def __init__(self, half_extent: float, texel_m: float):
        self.half_extent = half_extent
        self.texel_m = texel_m
        self.size = int(np.ceil(2 * half_extent / texel_m))
        self.image = np.zeros((self.size, self.size, 4), np.uint8)

    def to_px(self, xy) -> np.ndarray:
        xy = np.asarray(xy, float)
        return np.stack([(xy[..., 0] + self.half_extent) / self.texel_m,
                         (self.half_extent - xy[..., 1]) / self.texel_m], -1)

    def _pts(self, xy):
        return np.round(self.to_px(xy) * (1 << SHIFT)).astype(np.int32)

    def polygon(self, xy, rgb, amp):
        cv2.fillPoly(self.image, [self._pts(xy)], _rgba(rgb, amp), cv2.LINE_AA, SHIFT)

    def line(self, p0, p1, width_m, rgb, amp=0.2):
        thickness = max(int(round(width_m / self.texel_m)), 1)
        a, b = self._pts(p0), self._pts(p1)
        cv2.line(self.image, tuple(int(v) for v in a), tuple(int(v) for v in b), _rgba(rgb, amp), thickness,
                 cv2.LINE_AA, SHIFT)


def _rgba(rgb, amp):
    return tuple(int(round(255 * np.clip(c, 0, 1))) for c in rgb) + (int(round(255 * amp)),)


def _seams(raster, plan, polygon, spacing, rgb, width=0.04):
    """Tile or paver joints: a grid of thin lines clipped to the patch."""
    px = raster.to_px(polygon)
    x0, y0 = np.clip(np.floor(px.min(0)).astype(int), 0, raster.size)
    x1, y1 = np.clip(np.ceil(px.max(0)).astype(int) + 1, 0, raster.size)
    if x1 <= x0 or y1 <= y0:
        return
    mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
    cv2.fillPoly(mask, [np.round(px - [x0, y0]).astype(np.int32)], 1)
    ys, xs = np.nonzero(mask)
    ys, xs = ys + y0, xs + x0
    x = -raster.half_extent + (xs + 0.5) * raster.texel_m
    y = raster.half_extent - (ys + 0.5) * raster.texel_m
    c, s = np.cos(plan.grid_rotation), np.sin(plan.grid_rotation)
    u, v = c * x + s * y, -s * x + c * y
    on = ((np.abs((u / spacing + 0.5) % 1 - 0.5) * spacing < width)
          | (np.abs((v / spacing + 0.5) % 1 - 0.5) * spacing < width))
    raster.image[ys[on], xs[on], :3] = (raster.image[ys[on], xs[on], :3] * np.asarray(rgb)).astype(np.uint8)


def paint_ground(plan: WorldPlan, texel_m: float, rng: np.random.Generator) -> GroundRaster:
    raster = GroundRaster(plan.half_extent, texel_m)
    for patch in plan.patches:
        rgb, amp = MATERIALS[patch.kind]
        raster.polygon(patch.polygon, rgb, amp)
        if patch.kind == "sidewalk":
            _seams(raster, plan, patch.polygon, 1.5, (0.8, 0.8, 0.8))
        elif patch.kind == "plaza":
            _seams(raster, plan, patch.polygon, 0.6, (0.75, 0.72, 0.7), 0.03)
        elif patch.kind == "brick":
            _seams(raster, plan, patch.polygon, 0.25, (0.8, 0.8, 0.8), 0.02)
    for p0, p1, width, rgb in plan.lines:
        raster.line(p0, p1, width, rgb)
    stains = np.full((raster.size, raster.size), 255, np.uint8)  # oil stains, repairs, wear
    n_stains = int((2 * plan.half_extent) ** 2 / 150)
    for xy, r, dark in zip(rng.uniform(-plan.half_extent, plan.half_extent, (n_stains, 2)),
                           rng.uniform(0.4, 2.5, n_stains), rng.uniform(0.7, 0.92, n_stains)):
        px = raster.to_px(xy)
        axes = (max(int(r / texel_m), 1), max(int(r * rng.uniform(0.3, 1.0) / texel_m), 1))
        cv2.ellipse(stains, (int(px[0]), int(px[1])), axes, float(rng.uniform(0, 180)), 0, 360, int(255 * dark), -1)
    variation = smooth_noise((raster.size // 8 + 1, raster.size // 8 + 1), 12.0 / (8 * texel_m), rng)
    shade = cv2.resize(0.8 + 0.4 * variation, (raster.size, raster.size), interpolation=cv2.INTER_LINEAR)
    shade *= stains.astype(np.float32) / 255.0
    for ch in range(3):
        raster.image[..., ch] = np.clip(raster.image[..., ch] * shade, 0, 255).astype(np.uint8)
    return raster
