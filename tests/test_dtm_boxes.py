import numpy as np
import pytest

from wrivinder.dtm.boxes import rotated_iou, window_ious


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
