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


def confidence(peaks) -> dict:
    """Peak-to-second ratio and margin of the best score."""
    best = peaks[0].score
    second = peaks[1].score if len(peaks) > 1 else float("nan")
    ratio = best / second if len(peaks) > 1 and second > 0 else float("inf")
    return {"peak_to_second": ratio, "margin": best - second}
