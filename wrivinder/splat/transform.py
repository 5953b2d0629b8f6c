"""Gaussians moved by a similarity (x -> s R x + t): centres, sizes, orientations and the
view-dependent colour, so the moved cloud renders from a moved camera as the original does."""

import numpy as np
import torch
from scipy.spatial.transform import Rotation

from .ply import GaussianCloud
from .sh import num_coeffs, sh_basis

SAMPLE_DIRECTIONS = 256  # unit vectors the SH rotation is fitted on (exact for these degrees)


def sh_rotation(rotation: np.ndarray, degree: int) -> np.ndarray:
    """(K, K) matrix M with new = M @ old over the SH coefficients of one colour channel:
    the colour the rotated Gaussian shows towards d is the one the original showed towards
    R^T d. Fitted per band on sample directions (each band rotates within itself)."""
    rng = np.random.default_rng(0)
    dirs = rng.normal(size=(SAMPLE_DIRECTIONS, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    basis = sh_basis(torch.from_numpy(dirs), degree).numpy()
    turned = sh_basis(torch.from_numpy(dirs @ np.asarray(rotation, float)), degree).numpy()  # rows: R^T d
    M = np.zeros((num_coeffs(degree), num_coeffs(degree)))
    for band in range(degree + 1):
        k = slice(band ** 2, (band + 1) ** 2)
        # turned = basis @ A  =>  colour(d) = turned(d) . c = basis(d) . (A c)
        A, *_ = np.linalg.lstsq(basis[:, k], turned[:, k], rcond=None)
        M[k, k] = A
    return M


def transform_cloud(cloud: GaussianCloud, scale: float, rotation: np.ndarray, translation) -> GaussianCloud:
    """The cloud after x -> scale * rotation @ x + translation."""
    R = np.asarray(rotation, float)
    means = scale * cloud.means.astype(np.float64) @ R.T + np.asarray(translation, float)
    turned = Rotation.from_matrix(R) * Rotation.from_quat(cloud.quats[:, [1, 2, 3, 0]].astype(np.float64))
    quats = turned.as_quat()[:, [3, 0, 1, 2]]  # back to wxyz
    degree = int(round(np.sqrt(cloud.sh.shape[1]))) - 1
    sh = np.einsum("jk,nkc->njc", sh_rotation(R, degree), cloud.sh.astype(np.float64))
    return GaussianCloud(means.astype(np.float32), sh.astype(np.float32), cloud.logit_opacities,
                         (cloud.log_scales + np.log(scale)).astype(np.float32), quats.astype(np.float32))
