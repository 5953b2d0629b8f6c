import numpy as np
import torch

from wrivinder.splat.rasterize import Camera, project
from wrivinder.zenith.frame import ZenithFrame, make_frame, seen_ground_mask


def _frame():
    rng = np.random.default_rng(0)
    up = np.array([0.2, -0.9, 0.3])
    up /= np.linalg.norm(up)
    basis = np.linalg.qr(np.c_[up, rng.normal(size=(3, 2))])[0]
    ground = (rng.uniform(-5, 5, (500, 2)) * [3, 1]) @ basis[:, 1:].T + 0.4 * up
    centres = ground[:20] + 0.8 * up
    return make_frame(up, 0.4, ground, centres, units_per_pixel=0.05, cell_units=0.5), up


def test_pixel_model_round_trip_and_json():
    frame, up = _frame()
    pix = np.array([[0.5, 0.5, 0.0], [frame.width / 2, frame.height / 2, 0.3], [17.25, 301.5, -0.1]])
    back = frame.model_to_pixel(frame.pixel_to_model(pix))
    np.testing.assert_allclose(back, pix, atol=1e-9)
    again = ZenithFrame.from_dict(frame.as_dict())
    np.testing.assert_allclose(again.pixel_to_model(pix), frame.pixel_to_model(pix))
    assert frame.rotation[2] @ up > 0.999 and abs(np.linalg.det(frame.rotation) - 1) < 1e-9
    assert frame.width > 2 * frame.height / 3  # x is the long axis of the ground


def test_rasterizer_ortho_camera_agrees_with_the_frame():
    frame, _ = _frame()
    viewmat, K = frame.viewmat_and_K(eye_height=5.0)
    cam = Camera(torch.tensor(viewmat, dtype=torch.float64), torch.tensor(K), frame.width, frame.height, "ortho")
    pts = frame.pixel_to_model(np.array([[10.5, 20.5, 0.0], [200.0, 80.0, 0.2]]))
    mean2d, _, depth, _, _ = project(torch.tensor(pts), torch.tensor([[1.0, 0, 0, 0]] * 2, dtype=torch.float64),
                                     torch.zeros(2, 3, dtype=torch.float64), cam)
    np.testing.assert_allclose(mean2d.numpy(), [[10.5, 20.5], [200.0, 80.0]], atol=1e-9)
    assert depth[1] < depth[0]  # the higher point is nearer to a camera looking down


def _plaza(rng, dense_bed: bool):
    """Ground points over a 20 x 10 plaza in the plane z = 0, and optionally 20x as many on a
    2 x 2 bed at its centre (texture draws features)."""
    ground = np.column_stack([rng.uniform(-10, 10, 2000), rng.uniform(-5, 5, 2000), np.zeros(2000)])
    if dense_bed:
        bed = np.column_stack([rng.uniform(-1, 1, 40000), rng.uniform(-1, 1, 40000), np.zeros(40000)])
        ground = np.vstack([ground, bed])
    return ground


def test_frame_extent_follows_the_ground_seen_not_the_density_of_its_points():
    rng = np.random.default_rng(1)
    up, centres = np.array([0.0, 0.0, 1.0]), np.array([[0.0, -4.0, 1.6], [2.0, -4.0, 1.6]])
    plain = make_frame(up, 0.0, _plaza(rng, False), centres, units_per_pixel=0.1, cell_units=1.0)
    textured = make_frame(up, 0.0, _plaza(rng, True), centres, units_per_pixel=0.1, cell_units=1.0)
    assert plain.width * 0.1 > 20  # the whole plaza's length is framed
    assert abs(textured.width - plain.width) <= 0.05 * plain.width
    np.testing.assert_allclose(textured.centre, plain.centre, atol=0.5)


def test_seen_ground_mask_keeps_only_where_ground_points_are():
    rng = np.random.default_rng(2)
    up = np.array([0.0, 0.0, 1.0])
    ground = _plaza(rng, False)
    frame = make_frame(up, 0.0, ground, ground[:3] + [0, 0, 1.6], units_per_pixel=0.1, cell_units=1.0)
    left = ground[ground[:, 0] < 0]
    seen = seen_ground_mask(frame, left, cell_units=1.0)
    cols = frame.model_to_pixel(np.array([[-5.0, 0.0, 0.0], [-0.5, 0.0, 0.0], [5.0, 0.0, 0.0]]))[:, :2].astype(int)
    assert seen[cols[0, 1], cols[0, 0]] and seen[cols[1, 1], cols[1, 0]]  # on the points, and next to them
    assert not seen[cols[2, 1], cols[2, 0]]
    assert 0.2 < seen.mean() < 0.5
