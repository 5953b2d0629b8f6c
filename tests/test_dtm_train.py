import cv2
import numpy as np
import pytest
from dtm_helpers import render_like, textured_tile

from wrivinder.dtm.images import warp_template
from wrivinder.dtm.train import PairSampler, rotated_iou, window_ious


def test_iou_of_offset_and_turned_boxes():
    assert rotated_iou((0, 0), (10, 6), 0, (0, 0), (10, 6), 0) == pytest.approx(1.0)
    assert rotated_iou((0, 0), (10, 10), 0, (5, 0), (10, 10), 0) == pytest.approx(1 / 3)
    assert rotated_iou((0, 0), (10, 10), 0, (0, 0), (10, 10), 90) == pytest.approx(1.0)
    assert rotated_iou((0, 0), (10, 10), 0, (30, 0), (10, 10), 0) == 0.0
    octagon = 2 * (np.sqrt(2) - 1) * 100  # a square and itself turned 45 degrees
    assert rotated_iou((0, 0), (10, 10), 0, (0, 0), (10, 10), 45) == pytest.approx(octagon / (200 - octagon), rel=1e-4)
    t = np.radians(-30)  # both turned by 30 degrees = both upright with the offset turned back
    offset = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]) @ [1, 2]
    dx, dy = np.abs(offset)
    inter = (10 - dx) * (4 - dy)
    assert rotated_iou((0, 0), (10, 4), 30, (1, 2), (10, 4), 30) == pytest.approx(inter / (80 - inter), rel=1e-5)


def test_angles_turn_clockwise_on_screen_like_placements():
    """A 10 x 2 box turned +30 degrees (clockwise, y down) overlaps its copy moved along
    (cos 30, sin 30) far more than along (cos 30, -sin 30)."""
    t = np.radians(30)
    along = rotated_iou((0, 0), (10, 2), 30, (3 * np.cos(t), 3 * np.sin(t)), (10, 2), 30)
    across = rotated_iou((0, 0), (10, 2), 30, (3 * np.cos(t), -3 * np.sin(t)), (10, 2), 30)
    assert along == pytest.approx(7 / 13, rel=1e-4) and across < 0.2


def test_window_ious_and_scaled_footprint():
    ious = window_ious(((0, 0), (10, 10), 0), (10, 10), 0, [[0, 0], [5, 0], [0, 20]])
    np.testing.assert_allclose(ious, [1, 1 / 3, 0], atol=1e-6)
    assert window_ious(((0, 0), (20, 20), 0), (10, 10), 0, [[0, 0]])[0] == pytest.approx(0.25)


def _sampler(rotations=(0.0, 40.0, 130.0)):
    rgba = render_like(5, 48, 32)
    canvases = []
    for r in rotations:
        mask = warp_template(rgba, r, 1.0).mask
        canvases.append((r, np.pad(mask, [((64 - n) // 2, 64 - n - (64 - n) // 2) for n in mask.shape])))
    return PairSampler(textured_tile(6, 256), canvases, (48.0, 32.0), 8, 16, 0.0, 0.0, degrade=False)


@pytest.mark.parametrize("rotation", [0.0, 40.0, 130.0])
def test_pair_sampler_returns_the_iou_it_claims(rotation):
    """Without degradation or jitter the template is an exact crop: find it in the tile,
    and the IoU of same-turned boxes at that offset must be what the sampler says."""
    sampler = _sampler((rotation,))
    rng = np.random.default_rng(0)
    for _ in range(4):
        template, mask, region, ious = sampler.sample(rng)
        found = cv2.matchTemplate(sampler.tile, template, cv2.TM_SQDIFF, mask=np.repeat(mask[..., None], 3, 2))
        y, x = np.unravel_index(found.argmin(), found.shape)
        assert found.min() < 1e-2 * mask.sum()
        r = cv2.matchTemplate(sampler.tile, region, cv2.TM_SQDIFF)
        ry, rx = np.unravel_index(r.argmin(), r.shape)
        centres = sampler.window_centres((rx, ry))
        t = np.radians(-rotation)
        back = (centres - [x + 32.0, y + 32.0]) @ np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]).T
        inter = np.clip(48 - np.abs(back[..., 0]), 0, None) * np.clip(32 - np.abs(back[..., 1]), 0, None)
        # the crop's centre is found to the nearest pixel: IoU to about 1/32 of its range
        np.testing.assert_allclose(ious, inter / (2 * 48 * 32 - inter), atol=0.04)


def test_batches_have_one_size_and_degradation_changes_the_crop():
    sampler = _sampler()
    batch = sampler.batch(np.random.default_rng(1), 4)
    assert batch.templates.shape == (4, 64, 64, 3) and batch.masks.shape == (4, 64, 64)
    assert batch.regions.shape == (4, 96, 96, 3) and batch.ious.shape == (4, 5, 5)
    assert batch.ious.max() > 0.6 and batch.ious.min() >= 0
    degraded = PairSampler(**{**vars(sampler), "degrade": True}).sample(np.random.default_rng(1))
    clean = sampler.sample(np.random.default_rng(1))
    assert np.abs(degraded[0] - clean[0]).mean() > 0.01
    assert degraded[1].sum() <= clean[1].sum()
