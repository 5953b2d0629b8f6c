import numpy as np
import torch

from wrivinder.splat.rasterize import Camera, project
from wrivinder.zenith.frame import ZenithFrame, make_frame


def _frame():
    rng = np.random.default_rng(0)
    up = np.array([0.2, -0.9, 0.3])
    up /= np.linalg.norm(up)
    basis = np.linalg.qr(np.c_[up, rng.normal(size=(3, 2))])[0]
    ground = (rng.uniform(-5, 5, (500, 2)) * [3, 1]) @ basis[:, 1:].T + 0.4 * up
    centres = ground[:20] + 0.8 * up
    return make_frame(up, 0.4, ground, centres, units_per_pixel=0.05), up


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
