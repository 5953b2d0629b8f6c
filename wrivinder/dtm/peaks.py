"""From score maps to placements: the best one (refined between grid cells, angles and
scales), the next distinct peaks, and how much the best stands out."""

from dataclasses import dataclass

import numpy as np

from ..placement import Placement


def _parabola_offset(left: float, mid: float, right: float) -> float:
    """Vertex of the parabola through three equally spaced samples, in sample units (|.| <= 0.5)."""
    if not (np.isfinite(left) and np.isfinite(right)):
        return 0.0
    denom = left - 2 * mid + right
    return float(np.clip(0.5 * (left - right) / denom, -0.5, 0.5)) if denom < 0 else 0.0


@dataclass
class Peak:
    placement: Placement  # in satellite pixels
    score: float
    scale_factor: float

    def as_dict(self) -> dict:
        return {**self.placement.as_dict(), "score": self.score, "scale_factor": self.scale_factor}


def refine_peak(maps, s: int, r: int, y: int, x: int):
    """Sub-cell centre, angle and scale factor around a grid maximum."""
    S, R = maps.shape[:2]
    c = maps.neighbourhood(s, r, y, x)  # c[1, 1, 1, 1] is the maximum
    dx = _parabola_offset(c[1, 1, 1, 0], c[1, 1, 1, 1], c[1, 1, 1, 2])
    dy = _parabola_offset(c[1, 1, 0, 1], c[1, 1, 1, 1], c[1, 1, 2, 1])
    rot = maps.rotations_deg
    dr, step = 0.0, 0.0
    if R > 2:  # between evenly spaced neighbouring angles only (a prior may leave gaps)
        left, right = (rot[r] - rot[(r - 1) % R]) % 360, (rot[(r + 1) % R] - rot[r]) % 360
        if abs(left - right) < 1e-6:
            step = right
            dr = _parabola_offset(c[1, 0, 1, 1], c[1, 1, 1, 1], c[1, 2, 1, 1])
    factor = maps.scale_factors[s]
    if 0 < s < S - 1:
        ds = _parabola_offset(c[0, 1, 1, 1], c[1, 1, 1, 1], c[2, 1, 1, 1])
        neighbour = maps.scale_factors[s + 1] if ds > 0 else maps.scale_factors[s - 1]
        factor = factor * (neighbour / factor) ** abs(ds)
    return maps.centre_of(x + dx, y + dy), float(rot[r] + dr * step), float(factor)


def find_peaks(maps, work_per_sat: float, base_scale_sat: float, zenith_size, count: int, separation_px: float):
    """Best placement and up to ``count`` more, each ``separation_px`` (working pixels) from
    the ones before; placements in satellite pixels."""
    best_over, arg_over = maps.best_and_arg()
    free = np.isfinite(best_over)
    ys, xs = np.mgrid[0:best_over.shape[0], 0:best_over.shape[1]] * maps.stride
    peaks = []
    while len(peaks) < count + 1 and free.any():
        y, x = np.unravel_index(np.where(free, best_over, -np.inf).argmax(), best_over.shape)
        s, r = np.unravel_index(arg_over[y, x], maps.shape[:2])
        centre, rotation, factor = refine_peak(maps, s, r, y, x)
        placement = Placement(tuple(centre / work_per_sat), rotation % 360.0, base_scale_sat * factor,
                              tuple(zenith_size))
        peaks.append(Peak(placement, float(best_over[y, x]), factor))
        free &= np.hypot(xs - x * maps.stride, ys - y * maps.stride) > separation_px
    if not peaks:
        raise ValueError("no candidate placement lies in the search window")
    return peaks


SPLITS = (-0.5, -0.25, 0.0, 0.25, 0.5)  # of the grid's step: the angles and scales tried between its nodes


def _grid_step(values, period=None) -> float:
    """The smallest spacing of a grid axis (angles wrap at ``period``); 0 for one node."""
    v = np.sort(np.asarray(values, float))
    if len(v) < 2:
        return 0.0
    gaps = np.diff(np.append(v, v[0] + period)) if period else np.diff(v)
    return float(gaps[gaps > 1e-9].min())


def _scale_bests(maps, per_scale: int, separation_px: float):
    """(s, r, y, x) of the best ``per_scale`` distinct maxima of each scale's maps."""
    out = []
    for s, row in enumerate(maps.map_maxima()):
        kept = []
        for r in np.argsort(-row[:, 0]):
            score, y, x = row[r]
            if np.isfinite(score) and all(np.hypot(y - ky, x - kx) * maps.stride > separation_px for ky, kx in kept):
                kept.append((y, x))
                out.append((s, int(r), int(y), int(x)))
            if len(kept) == per_scale:
                break
    return out


def refine_between_nodes(peaks, maps, work_per_sat: float, base_scale_sat: float, zenith_size, count: int,
                         separation_px: float, per_scale: int = 3):
    """The peaks, and the best ``per_scale`` of every scale, rescored at angles and scales
    between the grid's nodes (``maps.rescore``; unchanged where the matcher has none); the
    best ``count + 1`` distinct ones returned. A render as sharp as the photos' ground mosaic
    loses its match within a few degrees (V1: NCC 0.615 at the true angle, 0.43 at 2.5 deg off,
    0.31 at 5), so the truth, up to half a 10-degree step away from the nearest node, can rank
    below noise matched by a smaller scale; each scale's bests are taken too, since the
    grid's raw scores favour the smallest template."""
    if maps.rescore is None:
        return peaks
    rot_step = _grid_step(maps.rotations_deg, 360.0)
    lo, hi = float(np.min(maps.scale_factors)), float(np.max(maps.scale_factors))
    scale_step = _grid_step(np.log(maps.scale_factors))
    best_over, _ = maps.best_and_arg()
    seeds = [(p.placement.rotation_deg, p.scale_factor, *np.round(np.asarray(p.placement.centre_px) * work_per_sat
                                                                   / maps.stride)[::-1].astype(int), p)
             for p in peaks]
    seeds += [(float(maps.rotations_deg[r]), float(maps.scale_factors[s]), y, x, None)
              for s, r, y, x in _scale_bests(maps, per_scale, separation_px)]
    refined = []
    for rotation, factor, y, x, peak in seeds:
        angles = sorted({rotation + a * rot_step for a in SPLITS})
        factors = sorted({float(np.clip(factor * np.exp(b * scale_step), lo, hi)) for b in SPLITS})
        tries = [(*maps.rescore(turn, f, y, x, 1), turn, f) for turn in angles for f in factors]
        score, yy, xx, turned, scaled = max(tries, key=lambda t: t[0])
        if peak is not None and peak.score >= score:
            refined.append(peak)
        elif np.isfinite(score) and np.isfinite(best_over[yy, xx]):
            centre = maps.centre_of(xx, yy) / work_per_sat
            refined.append(Peak(Placement(tuple(centre), turned % 360.0, base_scale_sat * scaled, tuple(zenith_size)),
                                score, scaled))
    kept = []
    for p in sorted(refined, key=lambda p: p.score, reverse=True):
        if all(np.hypot(*np.subtract(p.placement.centre_px, k.placement.centre_px)) * work_per_sat > separation_px
               for k in kept):
            kept.append(p)
    return kept[:count + 1]


def confidence(peaks) -> dict:
    """Peak-to-second ratio and margin of the best score."""
    best = peaks[0].score
    second = peaks[1].score if len(peaks) > 1 else float("nan")
    ratio = best / second if len(peaks) > 1 and second > 0 else float("inf")
    return {"peak_to_second": ratio, "margin": best - second}
