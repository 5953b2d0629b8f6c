"""Procedural texture fields and a mip-mapped sampler that filters by pixel footprint.

Photos see the ground from 2 m to 100 m away, so one texel spans from a fraction of a
pixel to many: sampling a mip level chosen from the pixel footprint keeps the close
range detailed (SIFT needs it) and the far range free of aliasing.
"""

import cv2
import numpy as np

from ..sampling import sample_points


def periodic_noise(size: int, rng: np.random.Generator, beta: float = 1.6, min_period_px: float = 2.0) -> np.ndarray:
    """Seamlessly tiling 1/f^beta noise in [0, 1] (spectral synthesis is periodic by construction)."""
    white = rng.standard_normal((size, size))
    fy = np.fft.fftfreq(size)[:, None]
    fx = np.fft.rfftfreq(size)[None, :]
    f = np.sqrt(fx ** 2 + fy ** 2)
    amp = np.where(f > 0, np.maximum(f, 1.0 / size) ** (-beta / 2), 0.0)
    amp *= np.exp(-((f * min_period_px) ** 2))
    field = np.fft.irfft2(np.fft.rfft2(white) * amp, s=(size, size))
    field -= field.min()
    return (field / max(field.max(), 1e-12)).astype(np.float32)


def smooth_noise(shape: tuple[int, int], cell_px: float, rng: np.random.Generator, octaves: int = 4) -> np.ndarray:
    """Multi-octave value noise in [0, 1] of ``shape``, coarsest features about ``cell_px`` wide."""
    h, w = shape
    out = np.zeros(shape, np.float32)
    total = 0.0
    for octave in range(octaves):
        cell = max(cell_px / 2 ** octave, 1.0)
        gh, gw = int(np.ceil(h / cell)) + 2, int(np.ceil(w / cell)) + 2
        grid = rng.random((gh, gw)).astype(np.float32)
        layer = cv2.resize(grid, (int(gw * cell), int(gh * cell)), interpolation=cv2.INTER_CUBIC)[:h, :w]
        weight = 0.55 ** octave
        out += weight * layer
        total += weight
    out /= total
    out -= out.min()
    return out / max(float(out.max()), 1e-6)


def _half(img: np.ndarray, wrap: bool) -> np.ndarray:
    h, w = img.shape[:2]
    if h % 2 or w % 2:
        mode = "wrap" if wrap else "edge"
        pad = [(0, h % 2), (0, w % 2)] + [(0, 0)] * (img.ndim - 2)
        img = np.pad(img, pad, mode=mode)
    return 0.25 * (img[0::2, 0::2] + img[1::2, 0::2] + img[0::2, 1::2] + img[1::2, 1::2])


class MipTexture:
    """A texture with a box-filtered pyramid, sampled in level-0 texel units.

    ``wrap`` makes it tile (detail textures); otherwise edges are clamped.
    """

    def __init__(self, image: np.ndarray, texel_m: float, wrap: bool = False, min_size: int = 4):
        img = image.astype(np.float32)
        self.channels = 1 if img.ndim == 2 else img.shape[2]
        self.texel_m = texel_m
        self.wrap = wrap
        self.border = cv2.BORDER_WRAP if wrap else cv2.BORDER_REPLICATE
        self.levels = [img]
        while min(self.levels[-1].shape[:2]) >= 2 * min_size:
            self.levels.append(_half(self.levels[-1], wrap))

    def _sample_level(self, level: int, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        img = self.levels[level]
        scale = 0.5 ** level
        x = (u * scale - 0.5).astype(np.float32)
        y = (v * scale - 0.5).astype(np.float32)
        if self.wrap:  # keep coordinates small so float32 stays exact
            h, w = img.shape[:2]
            x = np.mod(x, w).astype(np.float32)
            y = np.mod(y, h).astype(np.float32)
        return sample_points(img, x, y, self.border).reshape(x.size, -1)

    def sample(self, u, v, footprint_m) -> np.ndarray:
        """Trilinear sample at texel coords (u, v) for a pixel covering ``footprint_m`` metres."""
        u = np.asarray(u, np.float64).ravel()
        v = np.asarray(v, np.float64).ravel()
        lod = np.log2(np.maximum(np.asarray(footprint_m, np.float64).ravel() / self.texel_m, 1e-9))
        lod = np.clip(lod, 0.0, len(self.levels) - 1.0)
        base = np.minimum(np.floor(lod).astype(int), len(self.levels) - 1)
        frac = (lod - base)[:, None]
        out = np.zeros((u.size, self.channels), np.float32)
        for level in np.unique(base):
            sel = base == level
            lo = self._sample_level(level, u[sel], v[sel])
            if level + 1 < len(self.levels):
                hi = self._sample_level(level + 1, u[sel], v[sel])
                lo = lo * (1 - frac[sel]) + hi * frac[sel]
            out[sel] = lo
        return out if self.channels > 1 else out[:, 0]


class DetailField:
    """Aperiodic fine texture: the sum of three tiling noises with incommensurate periods
    and rotations, so no two places within a scene look alike to SIFT."""

    def __init__(self, rng: np.random.Generator, texel_m: float = 0.006, sizes=(509, 631, 787)):
        self.tiles = [MipTexture(periodic_noise(s, rng), texel_m, wrap=True, min_size=1) for s in sizes]
        self.mean = float(np.mean([tile.levels[-1].mean() for tile in self.tiles]))
        angles = rng.uniform(0, np.pi, len(sizes))
        self.rot = [np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) for a in angles]
        self.texel_m = texel_m

    def sample(self, a_m, b_m, footprint_m) -> np.ndarray:
        """Zero-mean detail in about [-1, 1] at surface coordinates (a, b) in metres."""
        total = 0.0
        for tile, rot in zip(self.tiles, self.rot):
            ua = (rot[0, 0] * a_m + rot[0, 1] * b_m) / self.texel_m
            ub = (rot[1, 0] * a_m + rot[1, 1] * b_m) / self.texel_m
            total = total + tile.sample(ua, ub, footprint_m)
        return (total / len(self.tiles) - self.mean) * 4.0
