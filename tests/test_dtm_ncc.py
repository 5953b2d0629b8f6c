import numpy as np
import pytest
from dtm_helpers import paste, render_like, textured_tile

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
