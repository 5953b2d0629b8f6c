import numpy as np
import pytest

from wrivinder.synthetic.textures import DetailField, MipTexture, periodic_noise


def test_periodic_noise_tiles_seamlessly():
    tile = periodic_noise(128, np.random.default_rng(0))
    inner = np.abs(np.diff(tile, axis=1)).mean()
    seam = np.abs(tile[:, 0] - tile[:, -1]).mean()
    assert seam < 2 * inner  # the wrap-around step is no larger than an ordinary step


def test_mip_sample_is_exact_at_texel_centres_and_averages_when_far():
    rng = np.random.default_rng(1)
    img = rng.random((64, 64)).astype(np.float32)
    tex = MipTexture(img, texel_m=0.1)
    u, v = np.array([0.5, 10.5, 40.5]), np.array([0.5, 20.5, 63.5])
    np.testing.assert_allclose(tex.sample(u, v, np.full(3, 0.01)), img[[0, 20, 63], [0, 10, 40]], atol=1e-5)
    far = tex.sample(np.array([32.0]), np.array([32.0]), np.array([100.0]))
    assert far[0] == pytest.approx(img.mean(), abs=0.02)  # a huge footprint sees the average


def test_detail_field_fades_with_footprint():
    field = DetailField(np.random.default_rng(2))
    a, b = np.random.default_rng(3).uniform(0, 50, (2, 2000))
    near = field.sample(a, b, np.full(2000, 0.003))
    far = field.sample(a, b, np.full(2000, 20.0))
    assert near.std() > 0.15 and far.std() < 0.2 * near.std()
