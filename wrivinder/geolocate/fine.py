"""Fine alignment: refine the DTM's zenith -> satellite similarity on a satellite patch
around it.

Everything is compared in the zenith render's own frame (shrunk to at most
``work_max_px``): the satellite is warped into it under a candidate placement, and a
cross-modal score says how well the two agree over the covered pixels. A candidate is a
*correction* of the DTM placement, a similarity in zenith pixels about the render's
centre: shift (tx, ty), turn, log-scale.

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

Backends: ``dense`` (the default: coarse grid over shift and turn inside the bounds, then
Nelder-Mead on the score, shift and turn first, scale last), ``ecc`` (OpenCV's ECC, coarse
to fine, translation -> Euclidean -> affine, projected to a similarity: one global
correlation, so shadows pull it), ``features`` (SIFT on enlarged, equalised grey, matching
guided by the DTM placement, ratio test, RANSAC similarity: soft renders give few
matches, so it often refuses), ``learned`` (a keypoint matcher from a local transformers
checkpoint, e.g. MatchAnything's EfficientLoFTR: see :mod:`.matcher`; the same matching
guard and RANSAC as ``features``; without weights the fallback runs, logged) and ``none``. Whatever a backend proposes is kept only when it moves the placement within the
configured bounds and raises the objective by ``min_gain``; otherwise the DTM placement
stands and the result says why.
"""

import logging
import time
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.optimize import minimize

from ..colour import chroma_share
from ..placement import Placement, fit_similarity_2d, wrap_degrees
from .matcher import KeypointMatcher
from .settings import FINE_BACKENDS, FineSettings

log = logging.getLogger(__name__)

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


def _lab(rgb: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(np.clip(rgb, 0, 1).astype(np.float32), cv2.COLOR_RGB2Lab)


def chroma(rgb: np.ndarray) -> np.ndarray:
    """(h, w, 2) colour nearly without brightness: CIELAB a*, b*."""
    return _lab(rgb)[..., 1:]


def _blur(img: np.ndarray, sigma: float) -> np.ndarray:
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
        rgb = _blur(rgb, sigma)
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
    sat = _blur(sat_rgb_work, side.sigma)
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


# ----------------------------------------------------------------------------- backends


@dataclass
class Proposal:
    placement: Placement | None
    details: dict


def _bounds_zenith(placement: Placement, settings: FineSettings, metres_per_sat_px: float) -> float:
    """max shift in zenith pixels."""
    return settings.max_shift_m / (metres_per_sat_px * placement.scale)


def _padded_satellite(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float):
    """(max shift in working px, pad, satellite warped into the working frame under ``base``
    with that pad, its validity): what the image-matching backends search in."""
    shift_work = _bounds_zenith(base, settings, metres_per_sat_px) / side.factor
    pad = int(np.ceil(shift_work + side.window))
    return (shift_work, pad, *warp_satellite(sat_rgb, base, side, pad))


def _dense(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float) -> Proposal:
    shift = _bounds_zenith(base, settings, metres_per_sat_px)
    step = max(1.0, settings.coarse_step_frac * side.window) * side.factor  # zenith px
    n = int(np.ceil(shift / step))
    offsets = np.arange(-n, n + 1) * step
    turns = np.linspace(-settings.max_rotation_deg, settings.max_rotation_deg, settings.coarse_rotations + 2)[1:-1] \
        if settings.coarse_rotations > 1 else np.zeros(1)
    coarse = []
    for turn in turns:
        for ty in offsets:
            for tx in offsets:
                if np.hypot(tx, ty) > shift + 1e-9:
                    continue
                c = (tx, ty, turn, 0.0)
                coarse.append((score_placement(side, sat_rgb, compose(base, c))["objective"], c))
    coarse.sort(key=lambda sc: -sc[0])
    starts = []
    for s, c in coarse:  # best distinct candidates (not neighbours of a better one)
        if all(np.hypot(c[0] - o[0], c[1] - o[1]) > 1.5 * step or abs(c[2] - o[2]) > 1e-6 for _, o in starts):
            starts.append((s, c))
        if len(starts) >= settings.starts:
            break
    if (0.0, 0.0, 0.0, 0.0) not in [c for _, c in starts]:
        starts.append((None, (0.0, 0.0, 0.0, 0.0)))  # and the DTM placement itself
    unit = np.array([side.factor, side.factor, 1.0, 0.02])  # one working px, one degree, 2 % scale

    def cost(x):
        c = x * unit
        if (np.hypot(c[0], c[1]) > shift or abs(c[2]) > settings.max_rotation_deg
                or abs(np.expm1(c[3])) > settings.max_scale_change):
            return 1.0  # outside the bounds
        return -score_placement(side, sat_rgb, compose(base, c))["objective"]

    best, evaluations = None, len(coarse)
    for _, c in starts:  # shift and turn first, at the DTM scale: scale is the weakest-determined
        x0 = np.asarray(c, float)[:3] / unit[:3]
        simplex = x0 + np.vstack([np.zeros(3), np.diag([2.0, 2.0, 1.5])])
        res = minimize(lambda x: cost(np.append(x, 0.0)), x0, method="Nelder-Mead",
                       options={"initial_simplex": simplex, "xatol": 0.05, "fatol": 1e-5, "maxfev": 300})
        evaluations += int(res.nfev)
        if best is None or res.fun < best.fun:
            best = res
    x0 = np.append(best.x, 0.0)  # then all four from the best
    simplex = x0 + np.vstack([np.zeros(4), np.diag([1.0, 1.0, 0.75, 1.0])])
    best = minimize(cost, x0, method="Nelder-Mead",
                    options={"initial_simplex": simplex, "xatol": 0.05, "fatol": 1e-5, "maxfev": 400})
    evaluations += int(best.nfev)
    correction = best.x * unit
    return Proposal(compose(base, correction),
                    {"coarse_candidates": len(coarse), "starts": len(starts), "evaluations": evaluations,
                     "correction_zenith_px_deg_logscale": correction})


def _ecc_image(rgb: np.ndarray) -> np.ndarray:
    """ECC's input: grey plus the chroma (a*, b*), scaled so that the chroma carries the
    grass / paving / roof contrasts as strongly as brightness carries shading."""
    lab = _lab(rgb)
    return (lab[..., 0] / 100 + (lab[..., 1] + lab[..., 2]) / 64).astype(np.float32)


def _find_ecc(template, target, W, template_mask, target_mask, motion):
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 200, 1e-6)
    if hasattr(cv2, "findTransformECCWithMask"):  # OpenCV >= 4.12: masks on both sides
        return cv2.findTransformECCWithMask(template, target, template_mask, target_mask, W, motion, criteria, 1)
    return cv2.findTransformECC(template, target, W, motion, criteria, target_mask, 1)


ECC_LEVELS = ((4.0, cv2.MOTION_TRANSLATION, "translation"), (2.0, cv2.MOTION_EUCLIDEAN, "euclidean"),
              (1.0, cv2.MOTION_AFFINE, "affine"))


def _ecc(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float) -> Proposal:
    _, pad, sat_work, valid = _padded_satellite(side, sat_rgb, base, settings, metres_per_sat_px)
    template = _ecc_image(side.rgb)
    target = _ecc_image(sat_work)
    W = np.array([[1, 0, pad], [0, 1, pad]], np.float32)
    tmask, vmask = side.mask.astype(np.uint8), valid.astype(np.uint8)
    levels = []
    for blur, motion, name in ECC_LEVELS:  # coarse to fine (blur in multiples of the score's), freer each time
        sigma = max(side.sigma, 0.5) * blur
        try:
            rho, W_new = _find_ecc(_blur(template, sigma), _blur(target, sigma), W.copy(), tmask, vmask, motion)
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


def _features(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float) -> Proposal:
    shift_work, pad, sat_work, valid = _padded_satellite(side, sat_rgb, base, settings, metres_per_sat_px)
    up = 2 if max(side.shape) < 400 else 1
    sift = cv2.SIFT_create(contrastThreshold=0.01)  # blurred, low-contrast renders
    uz, dz = _keypoints(sift, _structure_grey(side.rgb, up), side.mask, up)
    us, ds = _keypoints(sift, _structure_grey(_blur(sat_work, side.sigma), up), valid, up)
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
    return _ransac_proposal(np.array(src, np.float32), np.array(dst, np.float32), side, base, settings, details)


def _ransac_proposal(src, dst, side, base: Placement, settings: FineSettings, details: dict) -> Proposal:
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


BACKENDS = {"dense": _dense, "ecc": _ecc, "features": _features}


def _to_uint8(rgb: np.ndarray) -> np.ndarray:
    return (np.clip(rgb, 0, 1) * 255).round().astype(np.uint8)


def learned_backend(matcher):
    """The ``learned`` backend around a keypoint matcher (``(rgb0, rgb1) -> pts0, pts1,
    scores``): the render against the satellite warped under the DTM placement (so the
    matcher sees both the same way up), matches kept inside the coverage and the shift
    bound, then the features backend's RANSAC similarity."""

    def _learned(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float) -> Proposal:
        shift_work, pad, sat_work, valid = _padded_satellite(side, sat_rgb, base, settings, metres_per_sat_px)
        uz, us, scores = matcher(_to_uint8(side.rgb), _to_uint8(sat_work))
        details = {"learned_matches": len(uz)}
        keep = scores >= settings.learned_min_score
        for pts, mask in ((uz, side.mask), (us, valid)):  # on the covered render, on the tile
            ij = np.floor(pts).astype(int)
            inside = (ij[:, 0] >= 0) & (ij[:, 1] >= 0) & (ij[:, 0] < mask.shape[1]) & (ij[:, 1] < mask.shape[0])
            keep &= inside
            keep[inside] &= mask[ij[inside, 1], ij[inside, 0]]
        us = us - pad  # satellite matches in the render's working pixels (under the DTM placement)
        keep &= np.hypot(*(us - uz).T) <= shift_work + 2
        details["kept_matches"] = int(keep.sum())
        if keep.sum() < settings.min_matches:
            return Proposal(None, {**details, "reason": f"{int(keep.sum())} matches score >= "
                                                        f"{settings.learned_min_score} inside the coverage and shift bound"})
        return _ransac_proposal(uz[keep].astype(np.float32), us[keep].astype(np.float32), side, base, settings, details)

    return _learned


# ----------------------------------------------------------------------------- the stage's entry point


@dataclass
class FineResult:
    placement: Placement  # what the geolocation uses
    placement_dtm: Placement
    backend: str  # what ran
    requested: str  # what config asked for
    accepted: bool
    reason: str
    score_before: dict
    score_after: dict | None
    change: dict | None  # proposal vs DTM placement
    details: dict
    seconds: float

    def as_dict(self) -> dict:
        return {"backend": self.backend, "requested_backend": self.requested, "accepted": self.accepted,
                "reason": self.reason, "score_before": self.score_before, "score_after": self.score_after,
                "change": self.change, "details": self.details, "seconds": self.seconds}


def satellite_patch(sat_rgb: np.ndarray, placement: Placement, margin_px: float):
    """The satellite around the placed render's outline (grown by ``margin_px``) and the
    placement re-expressed in the patch's pixels; the patch is clipped to the tile."""
    outline = placement.outline()
    x0, y0 = np.floor(outline.min(0) - margin_px).astype(int)
    x1, y1 = np.ceil(outline.max(0) + margin_px).astype(int)
    h, w = sat_rgb.shape[:2]
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
    if x1 - x0 < 2 or y1 - y0 < 2:
        return None, placement, (x0, y0)
    shifted = Placement((placement.centre_px[0] - x0, placement.centre_px[1] - y0), placement.rotation_deg,
                        placement.scale, placement.zenith_size)
    return sat_rgb[y0:y1, x0:x1], shifted, (x0, y0)


def _unshift(p: Placement, origin) -> Placement:
    return Placement((p.centre_px[0] + origin[0], p.centre_px[1] + origin[1]), p.rotation_deg, p.scale, p.zenith_size)


def refine_placement(zenith_rgba: np.ndarray, sat_rgb: np.ndarray, dtm: Placement, settings: FineSettings,
                     metres_per_sat_px: float, footprint_scale: float | None = None, matcher=None) -> FineResult:
    """Refine ``dtm`` (zenith -> satellite pixels); ``metres_per_sat_px`` converts the bounds;
    ``footprint_scale`` (satellite px per zenith px from the metric stage) centres the scale prior;
    ``matcher``: the learned backend's keypoint matcher, if already loaded (else it is loaded
    from ``settings.learned_weights``)."""
    t0 = time.perf_counter()
    if settings.backend not in FINE_BACKENDS:
        raise ValueError(f"fine.backend must be one of {FINE_BACKENDS}, got {settings.backend!r}")
    if settings.fallback not in (*BACKENDS, "none"):
        raise ValueError(f"fine.fallback must be one of {(*BACKENDS, 'none')}, got {settings.fallback!r}")
    requested, backend, notes = settings.backend, settings.backend, {}
    backends = dict(BACKENDS)
    if backend == "learned" and settings.learned_weights:
        backends["learned"] = learned_backend(matcher or KeypointMatcher(settings.learned_weights))
    elif backend == "learned":
        why = "no fine.learned_weights given in config"
        log.warning("fine alignment: learned backend skipped (%s); using %s", why, settings.fallback)
        notes["learned_skipped"] = why
        backend = settings.fallback
    margin_px = settings.margin_m / metres_per_sat_px
    patch, local_dtm, origin = satellite_patch(sat_rgb, dtm, margin_px)
    if patch is None:
        return FineResult(dtm, dtm, backend, requested, False, "the DTM placement lies off the satellite tile",
                          {"score": None}, None, None, notes, time.perf_counter() - t0)
    side = ZenithSide.build(zenith_rgba, dtm, settings, footprint_scale)
    before = score_placement(side, patch, local_dtm)
    notes.update(patch_px=[int(patch.shape[1]), int(patch.shape[0])], patch_origin_px=list(origin),
                 work_px=[side.shape[1], side.shape[0]], window_work_px=side.window)
    if backend == "none":
        return FineResult(dtm, dtm, "none", requested, False, "fine alignment off (fine.backend: none)",
                          before, None, None, notes, time.perf_counter() - t0)
    if before["pixels"] < MIN_PIXELS:
        return FineResult(dtm, dtm, backend, requested, False,
                          f"only {before['pixels']} covered render pixels fall on the tile", before, None, None, notes,
                          time.perf_counter() - t0)
    proposal = backends[backend](side, patch, local_dtm, settings, metres_per_sat_px)
    notes.update(proposal.details)
    if proposal.placement is None:
        reason = f"{backend} found no alignment ({proposal.details.get('reason', 'failed')}); DTM placement kept"
        log.info("fine alignment: %s", reason)
        return FineResult(dtm, dtm, backend, requested, False, reason, before, None, None, notes,
                          time.perf_counter() - t0)
    after = score_placement(side, patch, proposal.placement)
    refined = _unshift(proposal.placement, origin)
    change = placement_change(dtm, refined, metres_per_sat_px)
    problems = []
    if change["shift_m"] > settings.max_shift_m:
        problems.append(f"moves the centre {change['shift_m']:.2f} m > max_shift_m {settings.max_shift_m}")
    if abs(change["rotation_deg"]) > settings.max_rotation_deg:
        problems.append(f"turns it {change['rotation_deg']:.2f} deg > max_rotation_deg {settings.max_rotation_deg}")
    if abs(change["scale_change"]) > settings.max_scale_change:
        problems.append(f"rescales it {change['scale_change']:+.3f} > max_scale_change {settings.max_scale_change}")
    if after["objective"] < before["objective"] + settings.min_gain:
        problems.append(f"objective {after['objective']:.4f} does not beat the DTM placement's "
                        f"{before['objective']:.4f} by min_gain {settings.min_gain}")
    accepted = not problems
    reason = ("refined placement accepted" if accepted
              else "refinement refused, DTM placement kept: " + "; ".join(problems))
    log.info("fine alignment (%s): score %.4f -> %.4f, shift %.2f m, turn %.2f deg, scale %+.3f: %s", backend,
             before["score"], after["score"], change["shift_m"], change["rotation_deg"], change["scale_change"], reason)
    return FineResult(refined if accepted else dtm, dtm, backend, requested, accepted, reason, before, after, change,
                      notes, time.perf_counter() - t0)
