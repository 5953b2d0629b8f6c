"""What every fine-alignment backend is judged by and builds on: the correction geometry,
the render at working resolution (:class:`ZenithSide`), the satellite warped into its frame,
the score, and what a backend proposes (:class:`Proposal`).

The score is ``chroma_weight`` x chroma NCC + the rest x local NCC (with ``chroma_adaptive``
the weight is scaled by the colour the render holds: a grey car park has no chroma to
align); what is maximised (and
the guard every backend answers to) is the score less a Gaussian prior on the log-scale
around the metric stage's footprint scale (``scale_prior_sigma``), which the score alone
determines worst:
  * local NCC: windowed normalised cross-correlation of the R, G, B images, averaged over
    the covered pixels. Each window normalises its own gain and offset, so shading and
    colour response matter far less than in one global correlation; it is sharp (a
    fraction of a satellite pixel) but has side peaks where a shadow edge of the photos
    meets a roof edge of the satellite;
  * chroma NCC: global correlation of the CIELAB a* and b* images, nearly blind to
    shading, telling grass from paving from roofs; broad, it gives the basin and breaks
    the local term's ties. (On synth_density_01 a global grey or gradient correlation
    peaks 3 m off, on the render's photo-shadow band against the dark roof.)
"""

from dataclasses import dataclass

import cv2
import numpy as np

from ...colour import chroma_share
from ...placement import Placement, wrap_degrees
from ..settings import FineSettings

MIN_PIXELS = 200  # a score over fewer covered pixels is meaningless
NCC_EPS = 1e-4  # variance added in the local NCC (images in [0, 1])


# ----------------------------------------------------------------------------- geometry


def compose(placement: Placement, correction) -> Placement:
    """The placement after a correction (tx, ty [zenith px], turn [deg], log-scale) in zenith pixels."""
    tx, ty, turn, log_s = (float(v) for v in correction)
    centre = placement.zenith_to_satellite(placement.zenith_centre + [tx, ty])[0]
    return Placement(tuple(centre), float(wrap_degrees(placement.rotation_deg + turn)),
                     placement.scale * float(np.exp(log_s)), placement.zenith_size)


def correction_between(base: Placement, other: Placement) -> np.ndarray:
    """(tx, ty, turn, log-scale) with compose(base, c) == other."""
    t = base.satellite_to_zenith(other.centre_px)[0] - base.zenith_centre
    return np.array([t[0], t[1], float(wrap_degrees(other.rotation_deg - base.rotation_deg)),
                     np.log(other.scale / base.scale)])


def index_matrix(M: np.ndarray) -> np.ndarray:
    """A 2x3 map between continuous pixel coordinates -> the same between array indices."""
    M = np.asarray(M, float)
    return np.column_stack([M[:, :2], M[:, 2] + M[:, :2] @ [0.5, 0.5] - 0.5])


def continuous_matrix(M_index: np.ndarray) -> np.ndarray:
    """Inverse of ``index_matrix``."""
    M = np.asarray(M_index, float)
    return np.column_stack([M[:, :2], M[:, 2] - M[:, :2] @ [0.5, 0.5] + 0.5])


def placement_change(before: Placement, after: Placement, metres_per_sat_px: float) -> dict:
    d = np.subtract(after.centre_px, before.centre_px)
    return {"shift_m": float(np.hypot(*d) * metres_per_sat_px),
            "rotation_deg": float(wrap_degrees(after.rotation_deg - before.rotation_deg)),
            "scale_change": float(after.scale / before.scale - 1)}


# ----------------------------------------------------------------------------- images


def lab(rgb: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(np.clip(rgb, 0, 1).astype(np.float32), cv2.COLOR_RGB2Lab)


def chroma(rgb: np.ndarray) -> np.ndarray:
    """(h, w, 2) colour nearly without brightness: CIELAB a*, b*."""
    return lab(rgb)[..., 1:]


def blur(img: np.ndarray, sigma: float) -> np.ndarray:
    return cv2.GaussianBlur(img, (0, 0), sigma) if sigma > 0.05 else img


@dataclass
class ZenithSide:
    """The render at working resolution, with what the score needs precomputed."""

    rgb: np.ndarray  # (h, w, 3) float32 in [0, 1], blurred
    mask: np.ndarray  # (h, w) bool: covered (and away from the coverage edge)
    factor: float  # zenith pixels per working pixel
    zenith_size: tuple[int, int]
    sigma: float  # blur in working pixels
    window: int  # local-NCC window in working pixels (odd)
    chroma: np.ndarray  # (h, w, 2) a*, b* (of the blurred render)
    chroma_weight: float  # weight of the chroma NCC in the score (local NCC: the rest)
    prior_scale: float | None = None  # the metric stage's satellite px per zenith px
    prior_sigma: float | None = None  # its trust, a fraction (None: no prior)
    prior_weight: float = 0.0

    def scale_penalty(self, scale: float) -> float:
        """What a placement's scale costs under the footprint's Gaussian log-scale prior."""
        if self.prior_scale is None or not self.prior_sigma:
            return 0.0
        z = np.log(scale / self.prior_scale) / self.prior_sigma
        return float(0.5 * self.prior_weight * z * z)

    @property
    def shape(self) -> tuple[int, int]:
        return self.mask.shape

    @classmethod
    def build(cls, zenith_rgba: np.ndarray, placement: Placement, settings: FineSettings,
              footprint_scale: float | None = None) -> "ZenithSide":
        """``zenith_rgba``: (H, W, 4) uint8 RGBA render; the blur and window sizes are set in
        satellite pixels, converted with the placement's scale. ``footprint_scale``: the
        metric stage's satellite px per zenith px, the centre of the scale prior."""
        h0, w0 = zenith_rgba.shape[:2]
        factor = max(1.0, max(h0, w0) / settings.work_max_px)
        size = (max(8, int(round(w0 / factor))), max(8, int(round(h0 / factor))))
        rgba = zenith_rgba.astype(np.float32) / 255
        if factor > 1:
            rgba = cv2.resize(rgba, size, interpolation=cv2.INTER_AREA)
            factor = w0 / size[0]
        alpha = rgba[..., 3]
        rgb = rgba[..., :3]
        work_per_sat = 1.0 / (placement.scale * factor)  # working pixels per satellite pixel
        sigma = settings.blur_sat_px * work_per_sat
        window = int(2 * round(settings.window_sat_px * work_per_sat / 2) + 1)
        window = max(window, 5)
        covered = (alpha > settings.alpha_threshold).astype(np.uint8)
        edge = max(1, int(round(2 * sigma)))  # blur mixes the uncovered black in near the edge
        mask = cv2.erode(covered, np.ones((2 * edge + 1, 2 * edge + 1), np.uint8)) > 0
        if mask.sum() < MIN_PIXELS:  # small renders: keep what there is
            mask = covered > 0
        # fill the uncovered pixels with the covered mean before blurring, so black does not bleed in
        fill = rgb[covered > 0].mean(0) if covered.any() else np.zeros(3, np.float32)
        rgb = np.where(covered[..., None] > 0, rgb, fill).astype(np.float32)
        rgb = blur(rgb, sigma)
        chroma_weight = settings.chroma_weight * (chroma_share(zenith_rgba) if settings.chroma_adaptive else 1.0)
        return cls(rgb, mask, float(factor), (w0, h0), float(sigma), window, chroma(rgb), chroma_weight,
                   footprint_scale, settings.scale_prior_sigma, settings.scale_prior_weight)


def warp_satellite(sat_rgb: np.ndarray, placement: Placement, side: ZenithSide, pad: int = 0):
    """The satellite seen in the working frame under ``placement`` (with ``pad`` extra working
    pixels on every side): float32 RGB in [0, 1] and a validity mask (on the tile, and on its
    ground where ``sat_rgb`` has a 4th channel marking it, as :meth:`Satellite.rgba` gives)."""
    h, w = side.shape
    f = side.factor
    M = placement.matrix()
    # working pixel v (continuous) -> zenith f (v - pad) -> satellite M
    A = M[:, :2] * f
    t = M[:, 2] - A @ [pad, pad]
    Mi = index_matrix(np.column_stack([A, t]))
    size = (w + 2 * pad, h + 2 * pad)
    src = sat_rgb.astype(np.float32) / 255 if sat_rgb.dtype == np.uint8 else sat_rgb
    ground = np.ones(src.shape[:2], np.float32)
    if src.shape[2] == 4:
        src, ground = np.ascontiguousarray(src[..., :3]), np.ascontiguousarray(src[..., 3])
    out = cv2.warpAffine(src, Mi, size, flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                         borderMode=cv2.BORDER_REPLICATE)
    valid = cv2.warpAffine(ground, Mi, size,
                           flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_CONSTANT) > 0.99
    return out, valid


# ----------------------------------------------------------------------------- score


def _box(x: np.ndarray, k: int) -> np.ndarray:
    return cv2.boxFilter(x, -1, (k, k), normalize=False, borderType=cv2.BORDER_CONSTANT)


def local_ncc(a: np.ndarray, b: np.ndarray, mask: np.ndarray, window: int) -> float:
    """Windowed NCC of two (h, w, C) images over ``mask`` (stats of each window over the mask),
    averaged over channels and masked pixels."""
    m = mask.astype(np.float32)
    n = _box(m, window)
    ok = mask & (n >= 0.25 * window * window)
    if ok.sum() < MIN_PIXELS // 4:
        return -1.0
    n = np.maximum(n, 1.0)
    total = 0.0
    for c in range(a.shape[2]):
        x, y = a[..., c] * m, b[..., c] * m
        mx, my = _box(x, window) / n, _box(y, window) / n
        vx = _box(x * a[..., c], window) / n - mx * mx
        vy = _box(y * b[..., c], window) / n - my * my
        cxy = _box(x * b[..., c], window) / n - mx * my
        # the added variance (a 0.01 std) bounds |r| by 1 and lets flat windows count as
        # uncorrelated instead of amplifying their noise
        r = cxy / np.sqrt((np.maximum(vx, 0) + NCC_EPS) * (np.maximum(vy, 0) + NCC_EPS))
        total += float(r[ok].mean())
    return total / a.shape[2]


def global_ncc(a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> float:
    vals = []
    for c in range(a.shape[2]):
        x, y = a[..., c][mask], b[..., c][mask]
        x, y = x - x.mean(), y - y.mean()
        vals.append(float((x * y).sum() / np.sqrt((x * x).sum() * (y * y).sum() + 1e-12)))
    return float(np.mean(vals))


def score_images(side: ZenithSide, sat_rgb_work: np.ndarray, valid: np.ndarray) -> dict:
    """The alignment score of a satellite image already in the working frame."""
    mask = side.mask & valid
    if mask.sum() < MIN_PIXELS:
        return {"score": -1.0, "local_ncc": -1.0, "chroma_ncc": -1.0, "pixels": int(mask.sum())}
    sat = blur(sat_rgb_work, side.sigma)
    lncc = local_ncc(side.rgb, sat, mask, side.window)
    c = global_ncc(side.chroma, chroma(sat), mask)
    return {"score": (1 - side.chroma_weight) * lncc + side.chroma_weight * c, "local_ncc": lncc, "chroma_ncc": c,
            "pixels": int(mask.sum())}


def score_placement(side: ZenithSide, sat_rgb: np.ndarray, placement: Placement) -> dict:
    """The image score, the scale prior's penalty and what is maximised: their difference."""
    warped, valid = warp_satellite(sat_rgb, placement, side)
    out = score_images(side, warped, valid)
    out["scale_penalty"] = side.scale_penalty(placement.scale)
    out["objective"] = out["score"] - out["scale_penalty"]
    return out


# ----------------------------------------------------------------------------- what a backend proposes


@dataclass
class Proposal:
    placement: Placement | None
    details: dict


def bounds_zenith(placement: Placement, settings: FineSettings, metres_per_sat_px: float) -> float:
    """max shift in zenith pixels."""
    return settings.max_shift_m / (metres_per_sat_px * placement.scale)


def padded_satellite(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float):
    """(max shift in working px, pad, satellite warped into the working frame under ``base``
    with that pad, its validity): what the image-matching backends search in."""
    shift_work = bounds_zenith(base, settings, metres_per_sat_px) / side.factor
    pad = int(np.ceil(shift_work + side.window))
    return (shift_work, pad, *warp_satellite(sat_rgb, base, side, pad))

