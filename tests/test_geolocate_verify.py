"""The verdict on a placement: renders that agree, a clear lead after refinement and a scale
inside the searched range make it placed; anything else leaves it ambiguous."""

from wrivinder.geolocate.fine import FineResult
from wrivinder.geolocate.settings import VerdictSettings
from wrivinder.geolocate.verify import (
    Candidate,
    candidates_from_dtm,
    candidates_from_scale_checks,
    cross_candidates,
    disputed_scales,
    judge,
)
from wrivinder.handoff.dtm_json import DtmJson
from wrivinder.placement import Placement

GSD = 0.5
SCALES = (0.8, 0.9, 1.0, 1.1, 1.2)


def cand(source, rank, x, y, objective, factor=1.0, rotation=30.0):
    p = Placement((x, y), rotation, 0.5, (100, 100))
    fine = FineResult(p, p, "dense", "dense", False, "", {"objective": objective}, None, None, {}, 0.0)
    return Candidate(source, rank, p, objective, factor, fine)


def ranked(*cands):
    return sorted(cands, key=lambda c: c.objective, reverse=True)


def test_agreeing_renders_with_a_clear_lead_are_placed():
    _, out = judge(ranked(cand("ortho", 0, 100, 100, 0.60), cand("ortho", 1, 300, 100, 0.40),
                       cand("splat", 0, 102, 101, 0.50), cand("splat", 1, 50, 300, 0.35)), GSD, SCALES,
                VerdictSettings())
    assert out["verdict"] == "placed" and out["confidence"] == 1.0
    assert out["chosen"]["source"] == "ortho" and out["evidence"]["sources_agree"] is True
    assert out["evidence"]["leads"] == {"ortho": 0.6 - 0.4, "splat": 0.5 - 0.35}


def test_a_render_that_prefers_the_place_by_a_hair_does_not_confirm_it():
    # synth_density_03's renders on another place's tile (V1's): the mosaic leads clearly at a
    # look-alike, the splat render prefers the same place to its own peaks by 0.036
    s = VerdictSettings()
    cands = ranked(cand("ortho", 0, 100, 100, 0.53), cand("ortho", 1, 300, 100, 0.42),
                   cand("splat", -1, 101, 100, 0.446), cand("splat", 0, 50, 300, 0.41))
    _, out = judge(cands, GSD, SCALES, s)
    assert out["evidence"]["sources_agree"] is True and out["verdict"] == "ambiguous"
    assert out["confidence"] == min(1.0, (0.446 - 0.41) / s.margin_full)
    assert any("splat render prefers this place" in d for d in out["doubts"])
    # the same lead on the render chosen is doubted as a thin margin
    _, thin = judge(ranked(cand("splat", 0, 100, 100, 0.446), cand("splat", 1, 50, 300, 0.41)), GSD, SCALES, s)
    assert thin["verdict"] == "ambiguous" and thin["evidence"]["margin"] < s.margin_full


def test_agreement_beats_a_higher_objective_only_one_render_has():
    _, out = judge(ranked(cand("ortho", 0, 400, 400, 0.70), cand("ortho", 1, 100, 100, 0.65),
                       cand("splat", 0, 101, 100, 0.50)), GSD, SCALES, VerdictSettings())
    # the splat render's best agrees with nothing the mosaic ranks first: sources disagree
    assert out["evidence"]["sources_agree"] is False and out["verdict"] == "ambiguous"


def test_a_place_the_search_barely_singled_out_is_ambiguous_however_clear_the_refinement():
    # synth_density_03's renders on R1's tile: both refine clearly best at one look-alike, but
    # the search scored it only x1.008 and x1.002 above its best elsewhere
    def peak(source, rank, x, y, search, objective):
        c = cand(source, rank, x, y, objective)
        c.search_score = search
        return c
    s = VerdictSettings()
    cands = ranked(peak("ortho", 0, 100, 100, 0.502, 0.60), peak("ortho", 1, 300, 100, 0.498, 0.47),
                   peak("splat", 0, 101, 100, 0.484, 0.55), peak("splat", 1, 50, 300, 0.483, 0.33))
    _, out = judge(cands, GSD, SCALES, s)
    assert out["evidence"]["sources_agree"] is True and min(out["evidence"]["leads"].values()) > s.margin_full
    assert abs(out["evidence"]["search_prominence"] - 0.502 / 0.498) < 1e-9 and out["verdict"] == "ambiguous"
    assert any("the search found this place only" in d for d in out["doubts"])
    # the same refinement where the search stood out (x1.3 in the mosaic) is placed
    cands[0].search_score = 0.65
    assert judge(cands, GSD, SCALES, s)[1]["verdict"] == "placed"


def test_disagreement_edge_scale_and_thin_margin_are_each_doubted():
    s = VerdictSettings()
    _, apart = judge(ranked(cand("ortho", 0, 100, 100, 0.60), cand("ortho", 1, 300, 100, 0.40),
                         cand("splat", 0, 250, 250, 0.50)), GSD, SCALES, s)
    assert apart["verdict"] == "ambiguous" and apart["evidence"]["sources_agree"] is False
    _, edge = judge(ranked(cand("ortho", 0, 100, 100, 0.60, factor=0.8), cand("ortho", 1, 300, 100, 0.59),
                        cand("splat", 0, 101, 100, 0.50)), GSD, SCALES, s)
    assert edge["evidence"]["scale_at_range_edge"] and edge["verdict"] == "ambiguous"
    assert edge["confidence"] < 0.5 * 1.0 + 1e-9
    _, alone = judge(ranked(cand("splat", 0, 100, 100, 0.50), cand("splat", 1, 300, 100, 0.49)), GSD, SCALES, s)
    assert alone["evidence"]["sources_agree"] is None and alone["verdict"] == "ambiguous"
    _, clear = judge(ranked(cand("splat", 0, 100, 100, 0.50), cand("splat", 1, 300, 100, 0.40)), GSD, SCALES, s)
    assert clear["verdict"] == "placed"


def test_renders_that_disagree_are_cross_checked_at_each_others_best():
    s = VerdictSettings()
    first = ranked(cand("ortho", 0, 400, 400, 0.21), cand("ortho", 1, 300, 100, 0.18), cand("splat", 0, 100, 100, 0.61))
    seeds = cross_candidates(first, GSD, s)
    assert sorted((c.source, c.seeded_by, c.placement.centre_px) for c in seeds) == [
        ("ortho", "splat", (100, 100)), ("splat", "ortho", (400, 400))]
    assert cross_candidates(ranked(cand("ortho", 0, 100, 100, 0.3), cand("splat", 0, 101, 100, 0.6)), GSD, s) == []

    def refined(seed, objective):
        c = cand(seed.source, -1, *seed.placement.centre_px, objective)
        c.seeded_by = seed.seeded_by
        return c
    # the mosaic, refined at the splat render's best, prefers it clearly to its own peaks:
    # agreed (V1's mosaic: 0.682 there against 0.17-0.18 at its own peaks)
    prefers = [refined(c, 0.40 if c.source == "ortho" else 0.30) for c in seeds]
    _, out = judge(ranked(*first, *prefers), GSD, SCALES, s)
    assert out["evidence"]["sources_agree"] is True and out["verdict"] == "placed"
    assert out["chosen"]["source"] == "splat" and out["source_bests"]["ortho"]["objective"] == 0.40
    # ... or it does not: the renders still disagree
    rejects = [refined(c, 0.15 if c.source == "ortho" else 0.30) for c in seeds]
    _, out = judge(ranked(*first, *rejects), GSD, SCALES, s)
    assert out["evidence"]["sources_agree"] is False and out["verdict"] == "ambiguous"


def test_candidates_come_from_every_render_of_dtm_json():
    peak = {**Placement((10, 10), 0, 0.5, (100, 100)).as_dict(), "score": 0.4, "scale_factor": 0.9}
    dtm = {"best": peak, "sources": {"ortho": {"best": peak, "peaks": [peak, peak, peak]},
                                     "splat": {"best": peak, "peaks": []}}}
    got = candidates_from_dtm(DtmJson.from_dict(dtm, "dtm.json"), 3)
    assert [(c.source, c.rank) for c in got] == [("ortho", 0), ("ortho", 1), ("ortho", 2), ("splat", 0)]
    assert got[0].scale_factor == 0.9
    one_render = DtmJson.from_dict({"best": peak, "peaks": [peak]}, "dtm.json")
    assert [c.source for c in candidates_from_dtm(one_render, 3)] == ["splat", "splat"]


def scale_check(outside, band, factor=1.5):
    spot = {"centre_px": [40.0, 60.0], "rotation_deg": 20.0, "scale": 0.5 * factor, "zenith_size": [100, 100]}
    return {"checked": True, "outside_best": {**spot, "scale_factor": factor, "score": outside, "z": 10 * outside},
            "band_best": {**spot, "scale_factor": 1.0, "score": band, "z": 10 * band},
            "outside_to_band": outside / band, "apart_m": 140.0}


def judged_with(cands, checks, settings=VerdictSettings()):
    """The verdict, with the scale checks read as the geolocate stage reads them."""
    return judge(cands, GSD, SCALES, settings, disputed_scales(checks, settings.scale_dispute_ratio))


def test_a_wide_scale_check_that_prefers_another_scale_makes_a_clear_placement_ambiguous():
    # a wrong camera height: both renders agree, clearly, on a place within the band, but the
    # tile matches far better at x1.5 (V2 given 1.1 m for 1.65 m)
    cands = ranked(cand("ortho", 0, 100, 100, 0.60), cand("ortho", 1, 300, 100, 0.40), cand("splat", 0, 101, 100, 0.5))
    _, disputed = judged_with(cands, {"ortho": scale_check(0.76, 0.52), "splat": scale_check(0.69, 0.55)})
    assert disputed["verdict"] == "ambiguous" and disputed["evidence"]["scale_disputed_by"] == ["ortho", "splat"]
    assert any("camera height" in d and "x1.50" in d for d in disputed["doubts"])
    # a check that finds nothing better outside, or only a little better, leaves it placed
    _, kept = judged_with(cands, {"ortho": scale_check(0.52, 0.77), "splat": scale_check(0.55, 0.52),
                                  "none": {"checked": False}})
    assert kept["verdict"] == "placed" and kept["evidence"]["scale_disputed_by"] == []
    # one render disputing while the other confirms the band is not enough
    _, confirmed = judged_with(cands, {"ortho": scale_check(0.76, 0.52), "splat": scale_check(0.45, 0.60)})
    assert confirmed["verdict"] == "placed" and confirmed["evidence"]["scale_disputed_by"] == []


def test_a_disputed_scale_offers_its_own_placement_as_the_best_guess_and_stays_ambiguous():
    checks = {"ortho": scale_check(0.76, 0.52), "splat": scale_check(0.69, 0.55)}
    extra = candidates_from_scale_checks(checks)
    assert [(c.source, c.found_by, c.scale_factor) for c in extra] == [("ortho", "scale_check", 1.5),
                                                                        ("splat", "scale_check", 1.5)]
    assert extra[0].search.centre_px == (40.0, 60.0) and extra[0].search.scale == 0.75
    for c, objective in zip(extra, (0.83, 0.80)):
        c.fine = cand(c.source, 0, 40, 60, objective).fine
    cands = ranked(cand("ortho", 0, 100, 100, 0.60), cand("splat", 0, 101, 100, 0.5), *extra)
    chosen, out = judged_with(cands, checks)
    assert chosen.found_by == "scale_check" and out["chosen"]["found_by"] == "scale_check"
    assert out["verdict"] == "ambiguous" and not out["evidence"]["scale_at_range_edge"]
    assert any("rerun with the camera height corrected" in d for d in out["doubts"])
