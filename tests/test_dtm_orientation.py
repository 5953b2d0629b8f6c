import cv2
import numpy as np
import pytest

from wrivinder.dtm.orientation import dominant_direction, manhattan_rotations
from wrivinder.placement import wrap_degrees


def _grid_image(angle_deg: float, size: int = 200) -> np.ndarray:
    """Blocks with edges along angle and angle + 90 (a street grid seen from above)."""
    img = np.zeros((size, size, 3), np.float32)
    img[:, :] = 0.3
    for k in range(0, size, 40):
        img[k:k + 20, :] = 0.8
        img[:, k:k + 8] = 0.1
    M = cv2.getRotationMatrix2D((size / 2, size / 2), -angle_deg, 1.0)  # cv2 angles turn anticlockwise on screen
    return cv2.warpAffine(img, M, (size, size), borderMode=cv2.BORDER_REFLECT)


@pytest.mark.parametrize("angle", [0.0, 17.0, 62.0])
def test_dominant_direction_of_a_grid(angle):
    direction, coherence = dominant_direction(_grid_image(angle))
    assert abs(wrap_degrees(4 * (direction - angle)) / 4) < 1.5 and coherence > 0.3


def test_manhattan_rotations_hold_the_true_turn_and_give_up_without_structure():
    render, tile = _grid_image(10.0, 120), _grid_image(35.0)
    rotations, info = manhattan_rotations(render, np.ones(render.shape[:2], np.float32), tile, 6.0, 3.0, 0.1)
    assert info["used"] and len(rotations) == 20
    for truth in (25.0, 115.0, 205.0, 295.0):  # the render's grid turned onto the tile's, any quarter turn
        assert np.abs(wrap_degrees(rotations - truth)).min() < 1.6
    noise = np.random.default_rng(0).uniform(0, 1, (120, 120, 3)).astype(np.float32)
    rotations, info = manhattan_rotations(noise, np.ones((120, 120), np.float32), tile, 6.0, 3.0, 0.1)
    assert rotations is None and not info["used"]
