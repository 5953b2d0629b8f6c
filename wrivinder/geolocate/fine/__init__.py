"""Fine alignment: refine the DTM's zenith -> satellite similarity on a satellite patch
around it.

Everything is compared in the zenith render's own frame (shrunk to at most
``work_max_px``): the satellite is warped into it under a candidate placement, and a
cross-modal score (:mod:`.score`) says how well the two agree over the covered pixels. A
candidate is a *correction* of the DTM placement, a similarity in zenith pixels about the
render's centre: shift (tx, ty), turn, log-scale.

Backends, one module each: ``dense`` (the default), ``ecc``, ``features``, ``learned``
(without weights the fallback runs, logged) and ``none``. Whatever a backend proposes is
kept only when it moves the placement within the configured bounds and raises the objective
by ``min_gain``; otherwise the DTM placement stands and the result says why.
"""

import logging
import time
from dataclasses import dataclass

import numpy as np

from ...placement import Placement
from ..settings import FineSettings
from . import dense, ecc, features
from .learned import KeypointMatcher, learned_backend
from .score import MIN_PIXELS, ZenithSide, placement_change, score_placement

log = logging.getLogger(__name__)

# name -> (side, sat_rgb, base, settings, metres_per_sat_px) -> Proposal
PROPOSERS = {"dense": dense.propose, "ecc": ecc.propose, "features": features.propose}
# what fine.backend may name; learned is built around its matcher at run time
BACKENDS = (*PROPOSERS, "learned", "none")
FALLBACKS = (*PROPOSERS, "none")  # what fine.fallback may name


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
    if settings.backend not in BACKENDS:
        raise ValueError(f"fine.backend must be one of {BACKENDS}, got {settings.backend!r}")
    if settings.fallback not in FALLBACKS:
        raise ValueError(f"fine.fallback must be one of {FALLBACKS}, got {settings.fallback!r}")
    requested, backend, notes = settings.backend, settings.backend, {}
    backends = dict(PROPOSERS)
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
