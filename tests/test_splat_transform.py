"""A cloud moved by a similarity looks, from the moved view, as the original did."""

import numpy as np
import torch
from scipy.spatial.transform import Rotation

from wrivinder.splat.ply import GaussianCloud
from wrivinder.splat.sh import sh_to_rgb
from wrivinder.splat.transform import transform_cloud

R = Rotation.from_euler("zyx", [35, -20, 70], degrees=True).as_matrix()
S, T = 2.5, np.array([10.0, -4.0, 1.0])


def _cloud(n=50, seed=0):
    rng = np.random.default_rng(seed)
    quats = rng.normal(size=(n, 4))
    return GaussianCloud(rng.normal(size=(n, 3)).astype(np.float32), rng.normal(0, 0.3, (n, 16, 3)).astype(np.float32),
                         rng.normal(size=n).astype(np.float32), rng.normal(-2, 0.5, (n, 3)).astype(np.float32),
                         (quats / np.linalg.norm(quats, axis=1, keepdims=True)).astype(np.float32))


def _covariances(cloud):
    rot = Rotation.from_quat(cloud.quats[:, [1, 2, 3, 0]]).as_matrix()
    scales = np.exp(cloud.log_scales)
    return np.einsum("nij,nj,nkj->nik", rot, scales ** 2, rot)


def test_centres_sizes_and_shapes_follow_the_similarity():
    cloud = _cloud()
    moved = transform_cloud(cloud, S, R, T)
    np.testing.assert_allclose(moved.means, S * cloud.means @ R.T + T, atol=1e-4)
    np.testing.assert_allclose(_covariances(moved), S ** 2 * np.einsum("ij,njk,lk->nil", R, _covariances(cloud), R),
                               rtol=1e-4, atol=1e-7)
    np.testing.assert_array_equal(moved.logit_opacities, cloud.logit_opacities)


def test_view_dependent_colour_turns_with_the_cloud():
    cloud = _cloud()
    moved = transform_cloud(cloud, S, R, T)
    rng = np.random.default_rng(1)
    dirs = rng.normal(size=(len(cloud), 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    seen_moved = sh_to_rgb(torch.from_numpy(moved.sh.astype(np.float64)), torch.from_numpy(dirs), 3)
    seen_before = sh_to_rgb(torch.from_numpy(cloud.sh.astype(np.float64)), torch.from_numpy(dirs @ R), 3)  # R^T d
    np.testing.assert_allclose(seen_moved.numpy(), seen_before.numpy(), atol=1e-4)
    unturned = sh_to_rgb(torch.from_numpy(cloud.sh.astype(np.float64)), torch.from_numpy(dirs), 3)
    assert np.abs(unturned.numpy() - seen_before.numpy()).max() > 0.05  # the test can tell a missing rotation
