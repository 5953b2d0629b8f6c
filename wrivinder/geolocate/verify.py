"""Which placement to trust, and how much.

The placement search's best peaks of every render (the photos' ground mosaic and the splat
render) are each refined by fine alignment, and compared by the objective they reach there.
A right placement tends to (1) be found by both renders, which share the geometry but not
the pixels (where their bests disagree, each is refined on the other render too, so a
search that missed a place its own pixels prefer is not read as dissent), (2) stand clear
of the next distinct candidate of every render after refinement, and (3) sit inside the
searched scale range: a best peak at the edge of the range means the search wanted a scale
it was not allowed, the mark of a match to the wrong place. A fourth reads the scale from
the tile: where the dtm stage's coarse wide-scale search
(:mod:`~wrivinder.dtm.scale_check`) matches clearly better outside the searched band, the
footprint's scale (the camera height) is wrong, and a placement within the band, however
clear, is a match elsewhere. The search's own peak-to-second ratio could not tell by itself
on plain NCC (wrong walks and right entrances scored alike); on the fused channels and the
rescored peaks a right match stands out of the search, and a look-alike on a tile of
another place does not, so it enters beside the leads (:func:`search_prominence`)."""

from dataclasses import dataclass

import numpy as np

from ..handoff.dtm_json import DtmJson
from ..placement import Placement, placement_error
from .fine import FineResult, refine_placement
from .settings import FineSettings, VerdictSettings


@dataclass
class Candidate:
    source: str  # the render it was found in and is refined on
    rank: int  # among that render's peaks (0: the search's best; -1: a cross-check, see seeded_by)
    search: Placement
    search_score: float
    scale_factor: float  # x the footprint's scale
    fine: FineResult | None = None
    found_by: str = "search"  # or "scale_check": the best of the wide-scale check, outside the searched band
    seeded_by: str | None = None  # a cross-check: another render's refined best, refined again on this one

    @property
    def placement(self) -> Placement:
        return self.search if self.fine is None else self.fine.placement

    @property
    def objective(self) -> float:
        if self.fine is None:
            return float("-inf")
        score = self.fine.score_after if self.fine.accepted else self.fine.score_before
        value = (score or {}).get("objective")
        return float("-inf") if value is None or not np.isfinite(value) else float(value)

    def as_dict(self) -> dict:
        return {"source": self.source, "rank": self.rank, "search_score": self.search_score,
                "scale_factor": self.scale_factor, "objective": self.objective,
                "found_by": self.found_by, "seeded_by": self.seeded_by,
                "refined": bool(self.fine is not None and self.fine.accepted),
                "placement": self.placement.as_dict()}


def candidates_from_dtm(dtm: DtmJson, per_source: int) -> list[Candidate]:
    """The best ``per_source`` peaks of every render the search ran on."""
    out = []
    for name, found in dtm.renders.items():
        for rank, peak in enumerate(found.peaks[:per_source]):
            out.append(Candidate(name, rank, Placement.from_dict(peak), float(peak["score"]),
                                 float(peak.get("scale_factor", 1.0))))
    return out


def disputed_scales(scale_checks: dict, ratio: float) -> dict:
    """Source -> its wide-scale check, where every render checked prefers a scale outside
    the searched band by ``ratio`` or more; else empty. A render that matches nothing has a
    flat profile whose ratio is about 1 either way (V1's mosaic: 0.97), so one render alone
    does not dispute what another confirms."""
    checked = {n: c for n, c in (scale_checks or {}).items() if c and c.get("checked")}
    if checked and all(c["outside_to_band"] >= ratio for c in checked.values()):
        return checked
    return {}


def scale_evidence(dtm: DtmJson, dispute_ratio: float) -> tuple[list, dict]:
    """From dtm.json: the scale factors the search covered, and :func:`disputed_scales` of its
    renders' wide-scale checks."""
    checks = {n: r.scale_check for n, r in dtm.renders.items()}
    return dtm.scale_factors, disputed_scales(checks, dispute_ratio)


def candidates_from_scale_checks(disputed: dict) -> list[Candidate]:
    """The wide-scale check's best of every render that disputes the footprint's scale: the
    best guess where the camera height behind that scale is wrong."""
    return [Candidate(name, 0, Placement.from_dict(c["outside_best"]), float(c["outside_best"]["score"]),
                      float(c["outside_best"]["scale_factor"]), found_by="scale_check")
            for name, c in disputed.items()]


def refine_candidates(candidates, renders: dict, sat_rgb, settings: FineSettings, metres_per_sat_px: float,
                      footprint_scale, matcher=None) -> list[Candidate]:
    """Each candidate refined on its own render (in place); returned best objective first. A
    scale check's candidate has its scale prior centred on its own scale, not the footprint's."""
    for c in candidates:
        prior = footprint_scale * c.scale_factor if footprint_scale and c.found_by == "scale_check" \
            else footprint_scale
        c.fine = refine_placement(renders[c.source], sat_rgb, c.search, settings, metres_per_sat_px, prior, matcher)
    return sorted(candidates, key=lambda c: c.objective, reverse=True)


def best_per_source(ranked: list[Candidate]) -> dict:
    """Source -> its best candidate (``ranked`` is best objective first)."""
    best_of = {}
    for c in ranked:
        best_of.setdefault(c.source, c)
    return best_of


def cross_candidates(ranked: list[Candidate], gsd: float, settings: VerdictSettings) -> list[Candidate]:
    """Where the renders' bests disagree, each best placement seeded on every other render, to
    be refined there. A render's search can miss a place its pixels prefer (V1's mosaic put its
    peaks 66 m off at the x0.8 edge while the splat render found the truth); refined at the
    other render's best, it says by its own objective whether it prefers that place to its
    own. Renders that already agree need no cross-check."""
    best_of = best_per_source(ranked)
    if len(best_of) < 2 or _agreeing(best_of, gsd, settings):
        return []
    return [Candidate(other, -1, best.placement, best.search_score, best.scale_factor, found_by=best.found_by,
                      seeded_by=best.source)
            for best in best_of.values() for other in best_of if other != best.source]


def _same_place(a: Candidate, b: Candidate, gsd: float, settings: VerdictSettings) -> bool:
    error = placement_error(a.placement, b.placement, gsd)
    return error["centre_error_m"] <= settings.agree_m and error["rotation_error_deg"] <= settings.agree_deg


def _agreeing(best_of: dict, gsd: float, settings: VerdictSettings) -> list[Candidate]:
    """The renders' bests that are at the same place as another render's best."""
    return [c for c in best_of.values()
            if any(_same_place(c, o, gsd, settings) for o in best_of.values() if o.source != c.source)]


def _split_at(cands: list[Candidate], place: Candidate, gsd: float, settings: VerdictSettings, value) -> tuple:
    """``value`` of each candidate at ``place``, and of each elsewhere."""
    here, away = [], []
    for c in cands:
        (here if _same_place(c, place, gsd, settings) else away).append(value(c))
    return here, away


def leads_at(ranked: list[Candidate], place: Candidate, gsd: float, settings: VerdictSettings) -> dict:
    """Render -> how far its best objective at ``place`` beats its best anywhere else: what
    each render says of that place on its own (-inf: no candidate of it there, its best is
    elsewhere; inf: it has no candidate elsewhere)."""
    leads = {}
    for source in dict.fromkeys(c.source for c in ranked):
        here, away = _split_at([c for c in ranked if c.source == source], place, gsd, settings,
                               lambda c: c.objective)
        lead = max(here) - max(away) if here and away else (np.inf if here else -np.inf)
        leads[source] = -np.inf if np.isnan(lead) else float(lead)
    return leads


def search_prominence(ranked: list[Candidate], place: Candidate, gsd: float, settings: VerdictSettings) -> float:
    """How far the placement search itself singled the place out: the highest, over the
    renders whose own search peaks include it, of its search score over that render's best
    peak elsewhere (inf: no peak elsewhere; 1.0 where no render's search found the place).
    A look-alike on a tile that does not show the scene wins the search by little (x1.00-1.29
    over ten such runs, benchmarks/off_tile.py); right matches stood out at x1.38-1.97."""
    best = 1.0
    for source in dict.fromkeys(c.source for c in ranked):
        own = [c for c in ranked if c.source == source and c.found_by == "search" and c.seeded_by is None]
        here, away = _split_at(own, place, gsd, settings, lambda c: c.search_score)
        if here:
            best = max(best, max(here) / max(away) if away and max(away) > 0 else np.inf)
    return float(best)


def judge(ranked: list[Candidate], gsd: float, scale_range, settings: VerdictSettings,
          disputed: dict | None = None) -> tuple[Candidate, dict]:
    """The chosen candidate and the verdict on it: ``placed`` or ``ambiguous``, with the
    evidence and a confidence in [0, 1]. ``disputed``: :func:`disputed_scales` of the dtm's
    scale checks (empty or None: the footprint's scale stands).

    The confidence is the weaker of two leads, each scaled to [0, 1]: every render's lead at
    the chosen place over its other candidates after refinement (the weakest render's, in
    units of ``margin_full``: a render that only just prefers the place, or prefers another,
    does not confirm it, however clear the other's lead: synth_density_03's renders on V1's
    tile settled on one look-alike by 0.11 and 0.036), and how far the search singled the
    place out (:func:`search_prominence`, full at ``prominence_full``)."""
    best_of = best_per_source(ranked)
    # a placement two renders agree on beats a higher objective that only one of them has
    agreed = _agreeing(best_of, gsd, settings)
    chosen = max(agreed or best_of.values(), key=lambda c: c.objective)
    leads = leads_at(ranked, chosen, gsd, settings)
    margin = leads[chosen.source]
    prominence = search_prominence(ranked, chosen, gsd, settings)
    lo, hi = min(scale_range), max(scale_range)
    at_edge = chosen.found_by == "search" and len(scale_range) > 1 \
        and (chosen.scale_factor <= lo + 1e-6 or chosen.scale_factor >= hi - 1e-6)
    disputed = disputed or {}
    evidence = {"sources_agree": bool(agreed) if len(best_of) > 1 else None,
                "margin": float(margin), "leads": leads, "margin_full": settings.margin_full,
                "search_prominence": prominence, "prominence_full": settings.prominence_full,
                "scale_at_range_edge": bool(at_edge), "scale_disputed_by": sorted(disputed)}
    terms = [min(1.0, max(0.0, lead / settings.margin_full)) for lead in leads.values()]
    terms.append(min(1.0, (prominence - 1.0) / (settings.prominence_full - 1.0)))
    confidence = float(min(terms)) * (settings.edge_factor if at_edge or disputed else 1.0)
    reasons = []
    if evidence["sources_agree"] is False:
        reasons.append("the ground mosaic and the splat render put the scene in different places")
    if at_edge:
        reasons.append(f"the best match wants a scale at the edge of the searched range (x{chosen.scale_factor:.2f})")
    for name, check in disputed.items():
        out, band = check["outside_best"], check["band_best"]
        reasons.append(f"the {name} render matches the tile better at x{out['scale_factor']:.2f} the footprint's "
                       f"scale (z {out['z']:.1f} against {band['z']:.1f} at x{lo:.2f}-x{hi:.2f}): the camera "
                       f"height given (metric.camera_height_m, scene.yaml) looks x{out['scale_factor']:.2f} off")
    if chosen.found_by == "scale_check":
        reasons.append(f"the cameras written come from the scale check's placement at x{chosen.scale_factor:.2f}, "
                       f"a best guess: rerun with the camera height corrected")
    if margin < settings.margin_full:
        reasons.append(f"the next distinct candidate scores within {margin:.3f} of the best after refinement")
    if prominence < settings.prominence_full:
        reasons.append(f"the search found this place only x{prominence:.3f} above its best elsewhere")
    for name, lead in leads.items():
        if name != chosen.source and 0 < lead < settings.margin_full:
            reasons.append(f"the {name} render prefers this place to its other candidates by only {lead:.3f}")
    verdict = "placed" if confidence >= settings.min_confidence else "ambiguous"
    return chosen, {"verdict": verdict, "confidence": confidence, "min_confidence": settings.min_confidence,
            "chosen": chosen.as_dict(), "evidence": evidence, "doubts": reasons,
            "source_bests": {n: c.as_dict() for n, c in best_of.items()},
            "candidates": [c.as_dict() for c in ranked]}
