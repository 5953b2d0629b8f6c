"""Fine alignment on a synthetic pair: a satellite-like tile, and a 'render' cut from it by a
known placement and degraded the way a splat render differs from a satellite (blur, colour
response, a shadow band, noise, coverage holes)."""

import logging

import cv2
import numpy as np
import pytest

from wrivinder.geolocate.fine import (
    refine_placement,
    satellite_patch,
)
from wrivinder.geolocate.fine.score import (
    ZenithSide,
    compose,
    correction_between,
    score_placement,
    warp_satellite,
)
from wrivinder.geolocate.settings import FineSettings
from wrivinder.placement import Placement, placement_error

GSD = 0.5  # metres per satellite pixel of the hand-made tile
TRUTH = Placement((150.0, 140.0), 25.0, 0.5, (160, 160))


def _tile(seed=0, size=300) -> np.ndarray:
    """Paving, grass, roofs and markings: patches of distinct colours with texture and edges."""
    rng = np.random.default_rng(seed)
    img = np.empty((size, size, 3), np.float32)
    img[:] = (0.55, 0.53, 0.5)
    palette = [(0.35, 0.55, 0.25), (0.6, 0.45, 0.4), (0.75, 0.7, 0.6), (0.3, 0.3, 0.33), (0.45, 0.5, 0.6)]
    for _ in range(40):
        x, y = rng.integers(0, size, 2)
        w, h = rng.integers(10, 60, 2)
        cv2.rectangle(img, (int(x), int(y)), (int(x + w), int(y + h)), palette[rng.integers(len(palette))], -1)
    for _ in range(25):
        p = rng.integers(0, size, 4)
        cv2.line(img, (int(p[0]), int(p[1])), (int(p[2]), int(p[3])), (0.9, 0.9, 0.85), 1)
    noise = cv2.GaussianBlur(rng.normal(0, 1, (size, size)).astype(np.float32), (0, 0), 3)
    img *= (1 + 0.15 * noise / noise.std())[..., None]
    return (np.clip(img, 0, 1) * 255).astype(np.uint8)


def _render(tile: np.ndarray, truth: Placement, seed=0, shadow=True) -> np.ndarray:
    """RGBA 'render': the tile seen through ``truth``, blurred, recoloured, shadowed, noisy, with holes."""
    rng = np.random.default_rng(seed)
    w, h = truth.zenith_size
    rgb = cv2.warpAffine(tile.astype(np.float32) / 255, truth.matrix_index(), (w, h),
                         flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP)
    rgb = cv2.GaussianBlur(rgb, (0, 0), 2.0)
    rgb = np.clip(rgb * [0.85, 1.05, 0.9] + [0.05, 0.0, 0.03], 0, 1) ** 0.8  # another colour response
    if shadow:
        rgb[40:70, :] *= 0.6  # a shadow the satellite does not have
    rgb = np.clip(rgb + rng.normal(0, 0.02, rgb.shape), 0, 1)
    yy, xx = np.mgrid[:h, :w]
    alpha = ((xx - w / 2) ** 2 / (0.45 * w) ** 2 + (yy - h / 2) ** 2 / (0.4 * h) ** 2) < 1  # covered blob
    alpha &= ~((xx > 0.6 * w) & (yy > 0.55 * h))  # a corner nobody photographed
    alpha &= ~((xx - 50) ** 2 + (yy - 60) ** 2 < 12 ** 2)  # a hole
    return np.dstack([rgb * 255, alpha * 255]).astype(np.uint8)


@pytest.fixture(scope="module")
def pair():
    tile = _tile()
    return tile, _render(tile, TRUTH)


def _start(dx=3.0, dy=-1.5, turn=3.0, scale=1.02) -> Placement:
    """The DTM's answer: about 3 satellite px and 3 degrees off."""
    return Placement((TRUTH.centre_px[0] + dx, TRUTH.centre_px[1] + dy), TRUTH.rotation_deg + turn,
                     TRUTH.scale * scale, TRUTH.zenith_size)


def test_compose_and_correction_are_inverse():
    other = _start(2.0, 5.0, -4.0, 0.97)
    c = correction_between(TRUTH, other)
    back = compose(TRUTH, c)
    np.testing.assert_allclose(back.matrix(), other.matrix(), atol=1e-9)
    pixels = np.array([[0.0, 0.0], [160.0, 80.0]])
    # the correction acts in zenith pixels about the render's centre
    corrected = (pixels - 80.0) @ (np.exp(c[3]) * np.array([[np.cos(np.radians(c[2])), -np.sin(np.radians(c[2]))],
                                                            [np.sin(np.radians(c[2])), np.cos(np.radians(c[2]))]])).T
    np.testing.assert_allclose(TRUTH.zenith_to_satellite(corrected + 80.0 + c[:2]), other.zenith_to_satellite(pixels),
                               atol=1e-9)


def test_score_prefers_the_truth(pair):
    tile, render = pair
    side = ZenithSide.build(render, TRUTH, FineSettings())
    truth = score_placement(side, tile, TRUTH)["score"]
    assert truth > score_placement(side, tile, _start())["score"] + 0.1
    assert truth > score_placement(side, tile, _start(0.0, 0.0, 0.0, 1.0 + 0.04))["score"]


@pytest.mark.parametrize("start", [_start(), _start(-2.0, 2.5, -3.0, 0.98)], ids=["ne", "sw"])
def test_dense_recovers_the_placement_from_3px_3deg_off(pair, start):
    tile, render = pair
    before = placement_error(start, TRUTH, 1.0)
    result = refine_placement(render, tile, start, FineSettings(), GSD)
    after = placement_error(result.placement, TRUTH, 1.0)  # 1 "metre" per pixel: errors in satellite px
    assert before["centre_error_m"] > 2.5 and before["rotation_error_deg"] > 2.9
    assert result.accepted and result.backend == "dense"
    assert after["centre_error_m"] < 0.5
    assert after["rotation_error_deg"] < 0.5
    assert abs(after["scale_ratio"] - 1) < 0.01
    assert result.score_after["score"] > result.score_before["score"]


def test_scale_prior_costs_nothing_at_the_footprint_scale_and_grows_quadratically(pair):
    _, render = pair
    side = ZenithSide.build(render, TRUTH, FineSettings(scale_prior_sigma=0.05, scale_prior_weight=0.01), 0.5)
    assert side.scale_penalty(0.5) == 0.0
    np.testing.assert_allclose(side.scale_penalty(0.5 * np.exp(0.05)), 0.005)
    np.testing.assert_allclose(side.scale_penalty(0.5 * np.exp(-0.10)), 0.02)
    assert ZenithSide.build(render, TRUTH, FineSettings(scale_prior_sigma=None), 0.5).scale_penalty(0.7) == 0.0
    assert ZenithSide.build(render, TRUTH, FineSettings()).scale_penalty(0.7) == 0.0  # no footprint given


def test_scale_prior_holds_the_footprint_scale_where_the_score_cannot_tell(pair):
    """A render of one flat colour says nothing about scale: without the prior the refinement
    may wander within its bounds; with it, the scale stays at the footprint's."""
    tile, render = pair
    flat = render.copy()
    flat[..., :3] = tile[int(TRUTH.centre_px[1]), int(TRUTH.centre_px[0])]
    start = _start(0.0, 0.0, 0.0, 1.06)
    result = refine_placement(flat, tile, start, FineSettings(), GSD, footprint_scale=TRUTH.scale)
    assert abs(result.placement.scale / TRUTH.scale - 1) < 0.02
    assert result.score_after is None or "objective" in result.score_after


def test_ecc_recovers_the_placement_without_shadows(pair):
    tile, _ = pair
    render = _render(tile, TRUTH, shadow=False)
    result = refine_placement(render, tile, _start(), FineSettings(backend="ecc"), GSD)
    after = placement_error(result.placement, TRUTH, 1.0)
    assert result.accepted, result.reason
    assert after["centre_error_m"] < 0.5 and after["rotation_error_deg"] < 0.5


def test_ecc_is_pulled_by_a_shadow_but_still_improves(pair):
    """ECC maximises one global correlation: the render's shadow band biases it (about 1.6 deg
    here), which is why the default is the dense search on the local + chroma score."""
    tile, render = pair
    result = refine_placement(render, tile, _start(), FineSettings(backend="ecc"), GSD)
    after = placement_error(result.placement, TRUTH, 1.0)
    assert result.accepted, result.reason
    assert after["centre_error_m"] < 1.0 and after["rotation_error_deg"] < 2.0


def test_a_move_beyond_the_bound_is_refused(pair):
    tile, render = pair
    start = _start()
    bounded = FineSettings(backend="ecc", max_shift_m=0.3, max_rotation_deg=1.0)  # 0.6 px; ECC is unbounded
    result = refine_placement(render, tile, start, bounded, GSD)
    assert not result.accepted and result.placement == start
    assert "max_shift_m" in result.reason and "max_rotation_deg" in result.reason
    assert result.change["shift_m"] > 0.3
    assert result.as_dict()["accepted"] is False
    dense = refine_placement(render, tile, start, FineSettings(max_shift_m=0.3), GSD)  # searches inside the bound
    assert dense.change["shift_m"] <= 0.3 + 1e-9


def test_a_worse_score_keeps_the_dtm_placement(pair):
    tile, render = pair
    result = refine_placement(render, tile, TRUTH, FineSettings(min_gain=0.5), GSD)
    assert not result.accepted and result.placement == TRUTH and "min_gain" in result.reason


def test_none_and_learned_without_weights(pair, caplog):
    tile, render = pair
    off = refine_placement(render, tile, _start(), FineSettings(backend="none"), GSD)
    assert off.placement == _start() and not off.accepted and off.backend == "none"
    assert off.score_before["score"] is not None
    with caplog.at_level(logging.WARNING, logger="wrivinder"):
        learned = refine_placement(render, tile, _start(), FineSettings(backend="learned", fallback="none"), GSD)
    assert learned.requested == "learned" and learned.backend == "none"
    assert "no fine.learned_weights" in learned.details["learned_skipped"]
    assert "learned backend skipped" in caplog.text
    with pytest.raises(ValueError, match="fine.backend"):
        refine_placement(render, tile, _start(), FineSettings(backend="roma"), GSD)


def _patch_matcher(outliers=0, seed=0):
    """A stand-in for a learned matcher: 15x15 grey patches of the first image on a grid,
    found in the second by NCC template matching (plus ``outliers`` confident wrong matches,
    8-15 px off, inside the shift bound)."""
    rng = np.random.default_rng(seed)

    def match(rgb0, rgb1):
        g0, g1 = (cv2.cvtColor(im, cv2.COLOR_RGB2GRAY).astype(np.float32) for im in (rgb0, rgb1))
        pts0, pts1, scores = [], [], []
        for y in range(8, g0.shape[0] - 8, 12):
            for x in range(8, g0.shape[1] - 8, 12):
                patch = g0[y - 7:y + 8, x - 7:x + 8]
                if patch.std() < 2:
                    continue
                ncc = cv2.matchTemplate(g1, patch, cv2.TM_CCOEFF_NORMED)
                _, best, _, (bx, by) = cv2.minMaxLoc(ncc)
                pts0.append((x + 0.5, y + 0.5))
                pts1.append((bx + 7.5, by + 7.5))
                scores.append(best)
        pts0, pts1, scores = np.array(pts0), np.array(pts1), np.array(scores)
        wrong = rng.choice(len(pts0), outliers, replace=False)
        angle, length = rng.uniform(0, 2 * np.pi, outliers), rng.uniform(8, 15, outliers)  # past RANSAC's 6 px
        pts1[wrong] += np.c_[np.cos(angle), np.sin(angle)] * length[:, None]
        scores[wrong] = 0.99
        return pts0, pts1, scores

    return match


@pytest.mark.parametrize("start", [_start(), _start(-2.0, 2.5, -3.0, 0.98)], ids=["ne", "sw"])
def test_learned_backend_turns_matches_into_the_placement(pair, start):
    """The learned backend's geometry: whatever the matcher finds between the render and the
    warped satellite, with a third of them made confident outliers, gives the true placement back."""
    tile, render = pair
    settings = FineSettings(backend="learned", learned_weights="(given to the test's matcher)", learned_min_score=0.5)
    result = refine_placement(render, tile, start, settings, GSD, matcher=_patch_matcher(outliers=35))
    after = placement_error(result.placement, TRUTH, 1.0)
    assert result.backend == "learned" and result.accepted, result.reason
    assert result.details["learned_matches"] > result.details["kept_matches"] > result.details["ransac_inliers"] >= 8
    assert after["centre_error_m"] < 0.6
    assert after["rotation_error_deg"] < 0.6


def test_learned_backend_refuses_when_matches_are_weak(pair):
    tile, render = pair
    settings = FineSettings(backend="learned", learned_weights="(given to the test's matcher)", learned_min_score=1.01)
    result = refine_placement(render, tile, _start(), settings, GSD, matcher=_patch_matcher())
    assert not result.accepted and result.placement == _start()
    assert "found no alignment" in result.reason and "matches score >= 1.01" in result.reason


@pytest.mark.parametrize("start", [_start(), _start(-2.0, 2.5, -3.0, 0.98)], ids=["ne", "sw"])
def test_features_backend_improves_or_refuses_cleanly(pair, start):
    """SIFT finds few reliable matches on a soft render: it may refuse (and says why)."""
    tile, render = pair
    result = refine_placement(render, tile, start, FineSettings(backend="features"), GSD)
    before, after = placement_error(start, TRUTH, 1.0), placement_error(result.placement, TRUTH, 1.0)
    if result.accepted:
        assert after["centre_error_m"] < before["centre_error_m"]
        assert after["rotation_error_deg"] < before["rotation_error_deg"]
    else:
        assert result.placement == start and result.reason
        assert "keypoints_zenith" in result.details


def test_satellite_patch_is_clipped_and_reexpressed(pair):
    tile, _ = pair
    patch, local, origin = satellite_patch(tile, TRUTH, margin_px=10)
    np.testing.assert_allclose(local.zenith_to_satellite([[3.0, 7.0]]) + origin,
                               TRUTH.zenith_to_satellite([[3.0, 7.0]]))
    assert patch.shape[0] < tile.shape[0] and patch.shape[1] < tile.shape[1]
    far = Placement((1000.0, 1000.0), 0.0, 0.5, (160, 160))
    assert satellite_patch(tile, far, 5)[0] is None


def test_the_tiles_masked_ground_is_left_out_of_the_score(pair):
    """A 4th channel marks the tile's ground: the pixels it masks are not scored."""
    tile, render = pair
    side = ZenithSide.build(render, TRUTH, FineSettings())
    masked = np.dstack([tile, np.full(tile.shape[:2], 255, np.uint8)])
    masked[:, :150, 3] = 0
    _, valid_all = warp_satellite(tile, TRUTH, side)
    _, valid_half = warp_satellite(masked, TRUTH, side)
    assert valid_all.all() and 0.3 < valid_half.mean() < 0.7
    assert score_placement(side, masked, TRUTH)["pixels"] < 0.7 * score_placement(side, tile, TRUTH)["pixels"]
