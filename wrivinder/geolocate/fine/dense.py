"""The ``dense`` backend (the default): a coarse grid over shift and turn inside the bounds,
then Nelder-Mead on the objective, shift and turn first, scale last."""

import numpy as np
from scipy.optimize import minimize

from ...placement import Placement
from ..settings import FineSettings
from .score import Proposal, bounds_zenith, compose, score_placement


def propose(side, sat_rgb, base: Placement, settings: FineSettings, metres_per_sat_px: float) -> Proposal:
    shift = bounds_zenith(base, settings, metres_per_sat_px)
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
