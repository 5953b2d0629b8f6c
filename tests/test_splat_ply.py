import numpy as np
import pytest

from wrivinder.errors import InputError
from wrivinder.splat.ply import GaussianCloud, read_ply, write_ply


def test_round_trip_keeps_every_value_and_the_standard_header(tmp_path):
    rng = np.random.default_rng(0)
    n = 50
    cloud = GaussianCloud(rng.normal(size=(n, 3)).astype(np.float32), rng.normal(size=(n, 16, 3)).astype(np.float32),
                          rng.normal(size=n).astype(np.float32), rng.normal(size=(n, 3)).astype(np.float32),
                          rng.normal(size=(n, 4)).astype(np.float32))
    write_ply(tmp_path / "s.ply", cloud)
    header = (tmp_path / "s.ply").read_bytes().split(b"end_header")[0].decode()
    assert "property float f_rest_44" in header and "property float rot_3" in header
    back = read_ply(tmp_path / "s.ply")
    for name in ("means", "sh", "logit_opacities", "log_scales", "quats"):
        np.testing.assert_array_equal(getattr(back, name), getattr(cloud, name), err_msg=name)


def test_f_rest_is_channel_major(tmp_path):
    sh = np.zeros((1, 4, 3), np.float32)
    sh[0, 1:, 0] = [1, 2, 3]  # red channel's degree-1 coefficients
    write_ply(tmp_path / "s.ply", GaussianCloud(np.zeros((1, 3), np.float32), sh, np.zeros(1, np.float32),
                                                np.zeros((1, 3), np.float32), np.array([[1, 0, 0, 0]], np.float32)))
    raw = (tmp_path / "s.ply").read_bytes()
    values = np.frombuffer(raw[raw.index(b"end_header\n") + 11:], "<f4")
    np.testing.assert_array_equal(values[9:12], [1, 2, 3])  # f_rest_0..2 follow x y z n f_dc


def test_not_a_splat(tmp_path):
    (tmp_path / "x.ply").write_text("hello")
    with pytest.raises(InputError, match="not a PLY"):
        read_ply(tmp_path / "x.ply")
