import numpy as np
import pytest
from dtm_helpers import paste, render_like, textured_tile

from wrivinder.dtm.images import fill_off_ground
from wrivinder.dtm.ncc import ncc_score_maps
from wrivinder.dtm.peaks import confidence, find_peaks
from wrivinder.placement import Placement, placement_error

ROTATIONS = np.arange(36) * 10.0


@pytest.mark.parametrize("backend", ["ncc", "ncc_intensity", "ncc_gradient"])
def test_heatmap_peak_at_the_pasted_crop(backend):
    rgba = render_like(3)
    truth = Placement((181.0, 143.0), 70.0, 1.0, (60, 40))
    tile = paste(textured_tile(1), rgba, truth)
    maps = ncc_score_maps(tile, rgba, 1.0, ROTATIONS, [1.0], backend)
    assert maps.scores.shape == (1, 36, 321, 321)
    peaks = find_peaks(maps, 1.0, 1.0, (60, 40), 3, 20.0)
    err = placement_error(peaks[0].placement, truth, 1.0)
    assert err["centre_error_m"] < 1.0 and err["rotation_error_deg"] < 3.0
    assert peaks[0].score > 0.9 and confidence(peaks)["margin"] > 0.1
    assert all(np.hypot(*np.subtract(p.placement.centre_px, peaks[0].placement.centre_px)) > 20 for p in peaks[1:])


def test_scale_search_finds_a_rescaled_render():
    rgba = render_like(4)
    truth = Placement((150.0, 170.0), 200.0, 1.1, (60, 40))
    tile = paste(textured_tile(2), rgba, truth)
    maps = ncc_score_maps(tile, rgba, 1.0, ROTATIONS, [0.9, 1.0, 1.1], "ncc")
    best = find_peaks(maps, 1.0, 1.0, (60, 40), 0, 20.0)[0]
    assert best.scale_factor == pytest.approx(1.1, abs=0.03)
    assert placement_error(best.placement, truth, 1.0)["centre_error_m"] < 1.0


def test_a_render_that_covers_nothing_is_refused():
    rgba = render_like(3)
    rgba[..., 3] = 0
    with pytest.raises(ValueError, match="too little ground"):
        ncc_score_maps(textured_tile(1), rgba, 1.0, ROTATIONS[:2], [1.0], "ncc")


def test_auto_channels_follow_the_colour_the_render_holds():
    from wrivinder.dtm.ncc import channel_weights

    rng = np.random.default_rng(0)
    grey = np.repeat(rng.uniform(0, 255, (40, 40, 1)), 3, axis=2)
    colour = rng.uniform(0, 255, (40, 40, 3))
    alpha = np.full((40, 40, 1), 255.0)
    w_grey = channel_weights("ncc_auto", np.concatenate([grey, alpha], 2).astype(np.uint8))
    w_colour = channel_weights("ncc_auto", np.concatenate([colour, alpha], 2).astype(np.uint8))
    assert w_grey["chroma"] < 0.01 and abs(w_grey["intensity"] - 0.5) < 0.01
    assert w_grey["intensity"] == w_grey["gradient"]
    assert w_colour == {"chroma": 1.0}
    assert channel_weights("ncc", None) == {"chroma": 1.0}
    assert abs(sum(channel_weights("ncc_all", None).values()) - 1) < 1e-12


def test_reduced_search_finds_the_same_peaks_as_the_full_volume():
    from wrivinder.dtm.heatmap import Pooler, pooled_heatmap
    from wrivinder.dtm.ncc import ncc_reduced_search

    rgba = render_like(4)
    truth = Placement((150.0, 170.0), 200.0, 1.1, (60, 40))
    tile = paste(textured_tile(2), rgba, truth)
    rotations = ROTATIONS[::2]
    full = ncc_score_maps(tile, rgba, 1.0, rotations, [0.9, 1.0, 1.1], "ncc_auto")
    pooler = Pooler(full.shape[2:], 1.0, 1.0, tile.shape[:2], 4)
    reduced = ncc_reduced_search(tile, rgba, 1.0, rotations, [0.9, 1.0, 1.1], pooler, None, "ncc_auto")
    a, b = find_peaks(full, 1.0, 1.0, (60, 40), 3, 20.0), find_peaks(reduced, 1.0, 1.0, (60, 40), 3, 20.0)
    for p, q in zip(a, b):
        assert np.allclose(p.placement.centre_px, q.placement.centre_px, atol=1e-3)
        assert abs(p.placement.rotation_deg - q.placement.rotation_deg) < 1e-3 and abs(p.score - q.score) < 1e-5
        assert abs(p.scale_factor - q.scale_factor) < 1e-4
    np.testing.assert_allclose(pooled_heatmap(full, 1.0, tile.shape[:2], 4), reduced.heat)
    np.testing.assert_allclose(reduced.map_maxima(), full.map_maxima())  # each map's best, kept while searching
    assert reduced.best.nbytes * 3 * len(rotations) == full.scores.nbytes  # one map, not S x R


def test_reduced_search_keeps_to_the_prior_window():
    from wrivinder.dtm.heatmap import Pooler
    from wrivinder.dtm.ncc import ncc_reduced_search

    rgba = render_like(3)
    truth = Placement((181.0, 143.0), 70.0, 1.0, (60, 40))
    tile = paste(textured_tile(1), rgba, truth)
    inside = np.zeros((321, 321), bool)
    inside[200:260, 40:100] = True  # away from the truth
    reduced = ncc_reduced_search(tile, rgba, 1.0, ROTATIONS, [1.0], Pooler((321, 321), 1.0, 1.0, (320, 320), 4),
                                 inside, "ncc")
    best = find_peaks(reduced, 1.0, 1.0, (60, 40), 0, 20.0)[0]
    x, y = best.placement.centre_px
    assert 40 <= x <= 100 and 200 <= y <= 260 and not np.isfinite(reduced.best[~inside]).any()


def test_ground_the_tile_masks_is_never_matched():
    """A copy of the render lies under the tile's mask (alpha 0): unmasked it ties with the
    true place; masked, only the true place wins, and placements mostly on the hole score -1."""
    rgba = render_like(3)
    truth = Placement((90.0, 100.0), 30.0, 1.0, (60, 40))
    decoy = Placement((230.0, 220.0), 30.0, 1.0, (60, 40))
    tile = paste(paste(textured_tile(1), rgba, truth), rgba, decoy)
    valid = np.ones(tile.shape[:2], bool)
    valid[170:, 170:] = False
    maps = ncc_score_maps(fill_off_ground(tile, valid), rgba, 1.0, [30.0], [1.0], "ncc", tile_valid=valid)
    best = find_peaks(maps, 1.0, 1.0, (60, 40), 0, 20.0)[0]
    assert placement_error(best.placement, truth, 1.0)["centre_error_m"] < 1.0
    assert maps.scores[0, 0, 220, 230] == -1.0 and best.score > 0.9
    unmasked = ncc_score_maps(tile, rgba, 1.0, [30.0], [1.0], "ncc")
    assert unmasked.scores[0, 0, 220, 230] > 0.9  # the decoy: what a hole's pixels would do unmasked
