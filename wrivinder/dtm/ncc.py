"""The classical baseline: masked zero-mean normalised cross-correlation of the render and
the tile over rotations and scales, on chroma (CIE Lab a*, b*: what shadows and sun leave
alone), intensity or gradient magnitude."""

import cv2
import numpy as np

from ..colour import chroma_share
from .images import erode, gradient_magnitude, grey, warp_template
from .scores import ReducedScores, ScoreMaps

MODES = {"ncc": ("chroma",), "ncc_intensity": ("intensity",), "ncc_gradient": ("gradient",),
         "ncc_all": ("chroma", "intensity", "gradient"), "ncc_auto": ("chroma", "intensity", "gradient")}


def _structure(img: np.ndarray, mode: str) -> np.ndarray:
    if mode == "chroma":
        return np.ascontiguousarray(cv2.cvtColor(img.astype(np.float32), cv2.COLOR_RGB2Lab)[..., 1:])
    g = grey(img)
    return g if mode == "intensity" else gradient_magnitude(g)


def _match(image, template, mask) -> np.ndarray:
    if template.ndim == 3:
        mask = np.repeat(mask[..., None], template.shape[2], axis=2)
    res = cv2.matchTemplate(image, template, cv2.TM_CCOEFF_NORMED, mask=mask)
    return np.where(np.isfinite(res), np.clip(res, -1, 1), -1).astype(np.float32)


def _centres_on_tile(res, pad, tile_shape, template_shape) -> np.ndarray:
    """The part of a padded-image match result whose template centres lie on the tile."""
    h, w = template_shape[:2]
    y0, x0 = pad - h // 2, pad - w // 2
    return res[y0:y0 + tile_shape[0] + 1, x0:x0 + tile_shape[1] + 1]


def _masked_ncc(image_padded, pad, tile_shape, template, mask) -> np.ndarray:
    """Score for every centre (integer continuous coordinate 0..W, 0..H) of the tile."""
    return _centres_on_tile(_match(image_padded, template, mask), pad, tile_shape, template.shape)


def _masked_ncc_at(image_padded, pad, tile_shape, template, mask, y: int, x: int, radius: int = 1) -> np.ndarray:
    """The same scores for the (2 radius + 1)^2 centres around (y, x) only (NaN off the tile's grid)."""
    h, w = template.shape[:2]
    n = 2 * radius + 1
    top, left = pad - h // 2 + y - radius, pad - w // 2 + x - radius
    out = np.full((n, n), np.nan, np.float32)
    r0, c0 = max(top, 0), max(left, 0)
    r1, c1 = min(top + h + n - 1, image_padded.shape[0]), min(left + w + n - 1, image_padded.shape[1])
    if r1 - r0 < h or c1 - c0 < w:
        return out
    res = _match(image_padded[r0:r1, c0:c1], template, mask)
    out[r0 - top:r0 - top + res.shape[0], c0 - left:c0 - left + res.shape[1]] = res
    rows, cols = np.arange(y - radius, y + radius + 1)[:, None], np.arange(x - radius, x + radius + 1)[None, :]
    out[(rows < 0) | (rows > tile_shape[0]) | (cols < 0) | (cols > tile_shape[1])] = np.nan
    return out


MIN_TILE_COVER = 0.5  # placements whose render falls less than this on the tile's ground score -1


def _tile_cover(valid_padded, pad, tile_shape, mask) -> np.ndarray:
    """Share of the template's mask that lands on the tile's ground, for every centre."""
    return _centres_on_tile(cv2.matchTemplate(valid_padded, mask.astype(np.float32), cv2.TM_CCORR)
                            / max(float(mask.sum()), 1.0), pad, tile_shape, mask.shape)


def _weighted_by_cover(score: np.ndarray, cover: np.ndarray) -> np.ndarray:
    return np.where(cover >= MIN_TILE_COVER, score * cover, -1.0).astype(np.float32)


def channel_weights(backend: str, zenith_rgba: np.ndarray) -> dict:
    """Weight of each channel in the score: a fixed backend's modes alike, or for ``ncc_auto``
    chroma by the colour the render holds (:func:`~wrivinder.colour.chroma_share`) and the
    rest shared by intensity and gradient."""
    if backend != "ncc_auto":
        return {m: 1.0 / len(MODES[backend]) for m in MODES[backend]}
    c = chroma_share(zenith_rgba)
    return {m: w for m, w in (("chroma", c), ("intensity", (1 - c) / 2), ("gradient", (1 - c) / 2)) if w > 0}


class TooLittleGround(ValueError):
    """The render, as turned and scaled, leaves too little ground to match."""


def _channel(t, mode: str):
    """One channel of a warped template and the mask it is matched under."""
    mask = erode(t.mask, 2) if mode == "gradient" else t.mask
    if mask.sum() < 16:
        raise TooLittleGround("the zenith render covers too little ground to match")
    return _structure(t.rgb, mode), mask


class NccSearch:
    """Masked NCC of one render's turned and scaled templates against the tile, map by map.

    ``tile_valid`` ((H, W) bool, or None for all): the tile's ground pixels; its holes (alpha 0,
    nodata) must already be flat (:func:`~wrivinder.dtm.images.fill_off_ground`). Each score is
    weighted by the share of the render that lands on ground (-1 below ``MIN_TILE_COVER``),
    so a hole never matches the render's own dark or flat parts."""

    def __init__(self, tile: np.ndarray, zenith_rgba: np.ndarray, base_scale: float, rotations_deg, scale_factors,
                 weights: dict, tile_valid: np.ndarray | None = None):
        self.weights = weights
        self.zenith_rgba, self.base_scale = zenith_rgba, base_scale
        self.rotations_deg = np.asarray(rotations_deg, float)
        self.scale_factors = np.asarray(scale_factors, float)
        self.templates = [[warp_template(zenith_rgba, r, base_scale * f) for r in rotations_deg]
                          for f in scale_factors]
        self.pad = max(max(t.mask.shape) for row in self.templates for t in row) // 2 + 1
        fill = [float(v) for v in tile.reshape(-1, 3).mean(0)]
        padded = cv2.copyMakeBorder(tile, *(4 * [self.pad]), cv2.BORDER_CONSTANT, value=fill)
        self.images = {m: _structure(padded, m) for m in weights}
        self.tile_shape = tile.shape[:2]
        self.valid_padded = None if tile_valid is None else cv2.copyMakeBorder(
            tile_valid.astype(np.float32), *(4 * [self.pad]), cv2.BORDER_CONSTANT, value=0.0)


    @property
    def map_shape(self) -> tuple[int, int]:
        return self.tile_shape[0] + 1, self.tile_shape[1] + 1

    def _template(self, si: int, ri: int, mode: str):
        return _channel(self.templates[si][ri], mode)

    def score_map(self, si: int, ri: int) -> np.ndarray:
        out = np.zeros(self.map_shape, np.float32)
        for m, w in self.weights.items():
            out += w * _masked_ncc(self.images[m], self.pad, self.tile_shape, *self._template(si, ri, m))
        if self.valid_padded is None:
            return out
        return _weighted_by_cover(out, _tile_cover(self.valid_padded, self.pad, self.tile_shape,
                                                   self.templates[si][ri].mask))

    def _score_window(self, t, y: int, x: int, radius: int) -> np.ndarray:
        """Template ``t``'s scores at the (2 radius + 1)^2 centres around (y, x)."""
        out = np.zeros((2 * radius + 1,) * 2, np.float32)
        for m, w in self.weights.items():
            out += w * _masked_ncc_at(self.images[m], self.pad, self.tile_shape, *_channel(t, m), y, x, radius)
        if self.valid_padded is None:
            return out
        return _weighted_by_cover(out, self._cover_near(t.mask, y, x, radius))

    def score_near(self, si: int, ri: int, y: int, x: int) -> np.ndarray:
        return self._score_window(self.templates[si][ri], y, x, 1)

    def score_around(self, rotation_deg: float, factor: float, y: int, x: int, radius: int):
        """The best score of the render turned by any ``rotation_deg`` and scaled by any
        ``factor`` (not only the grid's), over the centres within ``radius`` working pixels of
        grid centre (y, x): (score, y, x), -inf where none lies on the tile."""
        t = warp_template(self.zenith_rgba, rotation_deg, self.base_scale * factor)
        out = self._score_window(t, y, x, radius)
        out = np.where(np.isfinite(out), out, -np.inf)
        dy, dx = np.unravel_index(out.argmax(), out.shape)
        return float(out[dy, dx]), y + int(dy) - radius, x + int(dx) - radius

    def _cover_near(self, mask, y: int, x: int, radius: int = 1) -> np.ndarray:
        """The tile cover of the (2 radius + 1)^2 centres around (y, x)."""
        h, w = mask.shape
        n = 2 * radius + 1
        top, left = self.pad - h // 2 + y - radius, self.pad - w // 2 + x - radius
        out = np.zeros((n, n), np.float32)
        window = self.valid_padded[max(top, 0):top + h + n - 1, max(left, 0):left + w + n - 1]
        if window.shape[0] < h + n - 1 or window.shape[1] < w + n - 1 or top < 0 or left < 0:
            return out
        out[:] = cv2.matchTemplate(window, mask.astype(np.float32), cv2.TM_CCORR) / max(float(mask.sum()), 1.0)
        return out

    def neighbourhood(self, s: int, r: int, y: int, x: int, inside=None) -> np.ndarray:
        """(3, 3, 3, 3) scores at (s, r, y, x) +- 1 (rotations wrap; NaN off the grid, -inf
        outside the searched window ``inside``)."""
        S, R = len(self.scale_factors), len(self.rotations_deg)
        cube = np.full((3, 3, 3, 3), np.nan, np.float32)
        for i, ss in enumerate(range(s - 1, s + 2)):
            if 0 <= ss < S:
                for j, rr in enumerate(range(r - 1, r + 2)):
                    cube[i, j] = self.score_near(ss, rr % R, y, x)
        if inside is not None:
            ys, xs = np.arange(y - 1, y + 2), np.arange(x - 1, x + 2)
            on_grid = ((ys >= 0) & (ys < inside.shape[0]))[:, None] & ((xs >= 0) & (xs < inside.shape[1]))[None, :]
            searched = np.zeros((3, 3), bool)
            searched[on_grid] = inside[np.clip(ys, 0, inside.shape[0] - 1)[:, None],
                                       np.clip(xs, 0, inside.shape[1] - 1)[None, :]][on_grid]
            cube[:, :, ~searched] = -np.inf
        return cube


def ncc_score_maps(tile: np.ndarray, zenith_rgba: np.ndarray, base_scale: float, rotations_deg, scale_factors,
                   backend: str = "ncc", progress=None, weights: dict | None = None,
                   tile_valid: np.ndarray | None = None) -> ScoreMaps:
    """Every score map kept. ``tile``: (H, W, 3) float32 at the working resolution;
    ``base_scale``: working pixels per zenith pixel. The channels' scores are averaged with
    ``weights`` (mode -> weight; default: :func:`channel_weights` of the backend)."""
    search = NccSearch(tile, zenith_rgba, base_scale, rotations_deg, scale_factors,
                       channel_weights(backend, zenith_rgba) if weights is None else weights, tile_valid)
    S, R = len(search.scale_factors), len(search.rotations_deg)
    scores = np.zeros((S, R) + search.map_shape, np.float32)
    for si in range(S):
        for ri in range(R):
            scores[si, ri] = search.score_map(si, ri)
            if progress is not None:
                progress.update(1)
    return ScoreMaps(scores, 1.0, search.rotations_deg, search.scale_factors, search.score_around)


def ncc_reduced_search(tile: np.ndarray, zenith_rgba: np.ndarray, base_scale: float, rotations_deg, scale_factors,
                       pooler, inside=None, backend: str = "ncc", progress=None,
                       tile_valid: np.ndarray | None = None) -> ReducedScores:
    """The same search in memory that grows with the tile, not with rotations x scales:
    each map is folded into the best-so-far, pooled into the heatmap and dropped; a peak's
    neighbourhood is recomputed when asked for. ``inside``: (H+1, W+1) bool window (prior)."""
    search = NccSearch(tile, zenith_rgba, base_scale, rotations_deg, scale_factors,
                       channel_weights(backend, zenith_rgba), tile_valid)
    S, R = len(search.scale_factors), len(search.rotations_deg)
    best = np.full(search.map_shape, -np.inf, np.float32)
    arg = np.zeros(search.map_shape, np.int32)
    heat = None
    maxima = np.zeros((S, R, 3))
    for si in range(S):
        for ri in range(R):
            score = search.score_map(si, ri)
            if inside is not None:
                score[~inside] = -np.inf
            y, x = np.unravel_index(score.argmax(), score.shape)
            maxima[si, ri] = score[y, x], y, x
            better = score > best
            best[better], arg[better] = score[better], si * R + ri
            pooled = pooler(score)
            heat = np.full((S, R) + pooled.shape, -np.inf, np.float32) if heat is None else heat
            heat[si, ri] = pooled
            if progress is not None:
                progress.update(1)
    return ReducedScores(best, arg, heat, 1.0, search.rotations_deg, search.scale_factors,
                         lambda s, r, y, x: search.neighbourhood(s, r, y, x, inside), maxima,
                         search.score_around)
