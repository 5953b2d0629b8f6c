import cv2
import numpy as np
import pytest

from wrivinder.placement import Placement, fit_similarity_2d, placement_error, wrap_degrees


def test_matrix_round_trip_and_from_matrix():
    p = Placement((120.5, 80.25), 37.0, 0.6, (100, 60))
    z = np.array([[0, 0], [50, 30], [100, 60], [13.5, 7.25]])
    np.testing.assert_allclose(p.satellite_to_zenith(p.zenith_to_satellite(z)), z, atol=1e-9)
    np.testing.assert_allclose(p.zenith_to_satellite([[50, 30]])[0], p.centre_px)
    q = Placement.from_matrix(p.matrix(), (100, 60))
    assert q.rotation_deg == pytest.approx(37.0) and q.scale == pytest.approx(0.6)
    np.testing.assert_allclose(q.centre_px, p.centre_px)
    assert Placement.from_dict(p.as_dict()) == p


def test_positive_rotation_turns_clockwise_on_screen():
    p = Placement((0.0, 0.0), 90.0, 1.0, (2, 2))
    # the render's +x (right) goes to the tile's +y (down): clockwise as seen on screen
    np.testing.assert_allclose(p.zenith_to_satellite([[2, 1]])[0], [0, 1], atol=1e-12)


def test_index_matrix_agrees_with_warp_affine():
    img = np.zeros((40, 60), np.float32)
    img[10, 20] = 1.0  # pixel centre at continuous (20.5, 10.5)
    p = Placement((100.0, 90.0), 30.0, 2.0, (60, 40))
    warped = cv2.warpAffine(img, p.matrix_index(), (200, 200), flags=cv2.INTER_LINEAR)
    y, x = np.unravel_index(warped.argmax(), warped.shape)
    np.testing.assert_allclose([x + 0.5, y + 0.5], p.zenith_to_satellite([[20.5, 10.5]])[0], atol=1.0)
    cy, cx = np.array(np.nonzero(warped > 0.05)).mean(1)
    np.testing.assert_allclose([cx + 0.5, cy + 0.5], p.zenith_to_satellite([[20.5, 10.5]])[0], atol=0.2)


def test_fit_similarity_recovers_a_noisy_similarity():
    rng = np.random.default_rng(1)
    truth = Placement((300.0, 200.0), -123.0, 0.45, (160, 120))
    src = rng.uniform(0, 160, (200, 2))
    dst = truth.zenith_to_satellite(src) + rng.normal(0, 0.1, (200, 2))
    fit = Placement.from_matrix(fit_similarity_2d(src, dst), (160, 120))
    err = placement_error(fit, truth, metres_per_sat_px=0.3)
    assert err["centre_error_m"] < 0.01 and err["rotation_error_deg"] < 0.05 and abs(err["scale_ratio"] - 1) < 1e-3


def test_wrap_degrees_and_mirror_refused():
    np.testing.assert_allclose(wrap_degrees([190, -190, 360, 179]), [-170, 170, 0, 179])
    with pytest.raises(ValueError, match="mirror"):
        Placement.from_matrix([[1, 0, 0], [0, -1, 0]], (10, 10))
