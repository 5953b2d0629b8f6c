"""The wide-scale check: a coarse search over scales far outside the searched band finds a
render whose footprint scale is wrong, and says so only then."""

import numpy as np
import pytest
from dtm_helpers import paste, render_like, textured_tile

from wrivinder.dtm.scale_check import judge_profile, scale_profile, wide_scales
from wrivinder.placement import Placement

ROTATIONS = np.arange(12) * 30.0
FACTORS = (0.6, 0.8, 1.0, 1.2, 1.5, 1.8, 12.0)
BAND = (0.8, 0.9, 1.0, 1.1, 1.2)
SAT_GSD = 0.5


def tile_with_render_at(factor, rotation=60.0):
    """A satellite-like tile (0.5 m pixels) holding the render at ``factor`` x the scale its
    footprint claims (1 satellite pixel per zenith pixel)."""
    rgba = render_like(5)
    truth = Placement((170.0, 150.0), rotation, factor, (60, 40))
    tile = paste(textured_tile(7), rgba, truth)
    return (np.clip(tile, 0, 1) * 255).astype(np.uint8), rgba, truth


@pytest.mark.parametrize("factor, disputed", [(1.5, True), (1.0, False)])
def test_the_profile_finds_the_true_scale_and_disputes_only_a_wrong_footprint(factor, disputed):
    sat, rgba, truth = tile_with_render_at(factor)
    profile = scale_profile(sat, None, rgba, 1.0, SAT_GSD, FACTORS, ROTATIONS, 1.0, "ncc_auto")
    assert 12.0 not in [p["scale_factor"] for p in profile]  # a render larger than the tile is not searched
    best = max(profile, key=lambda p: p["z"])
    assert best["scale_factor"] == pytest.approx(factor)
    assert np.hypot(*np.subtract(best["centre_px"], truth.centre_px)) * SAT_GSD < 2.0
    check = judge_profile(profile, BAND, SAT_GSD)
    assert check["checked"] and (check["outside_to_band"] >= 1.1) == disputed
    if disputed:
        assert check["outside_best"]["scale_factor"] == pytest.approx(1.5) and check["apart_m"] > 0


def test_wide_scales_are_even_in_log_scale_and_a_profile_within_the_band_checks_nothing():
    f = wide_scales(0.5, 2.0, 5)
    assert f[0] == pytest.approx(0.5) and f[-1] == pytest.approx(2.0) and f[2] == pytest.approx(1.0)
    assert np.allclose(np.diff(np.log(f)), np.log(2) / 2)
    inside = [{"scale_factor": 1.0, "score": 0.5, "z": 5.0, "centre_px": [0, 0], "rotation_deg": 0.0}]
    assert judge_profile(inside, BAND, SAT_GSD)["checked"] is False


def test_a_scale_too_thin_to_match_is_left_out_not_an_error():
    """A thin strip of ground passes the pixel count, yet erodes to nothing for the gradient
    channel: that factor is left out of the profile, and the rest is still searched."""
    rgba = render_like(5)
    rgba[..., 3] = 0
    rgba[18:21, 5:55, 3] = 255  # 3 x 50 px of ground
    sat = (np.clip(textured_tile(7), 0, 1) * 255).astype(np.uint8)
    profile = scale_profile(sat, None, rgba, 1.0, SAT_GSD, (1.0, 3.0), ROTATIONS, 1.0, "ncc_gradient")
    assert [p["scale_factor"] for p in profile] == [3.0]
