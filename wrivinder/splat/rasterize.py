"""Differentiable Gaussian rasterization on the CPU.

    colors, alphas, depths, meta = rasterize(means, quats, log_scales, logit_opacities, rgb, camera)

Projection (EWA: 2-D covariance J W Sigma W^T J^T plus a 0.3 px^2 low-pass dilation) runs
in torch, so autograd carries its gradients; compositing runs in the compiled tile kernels
of ``kernels.py``, whose backward is written by hand and checked against a brute-force
torch reference in the tests. Pinhole and orthographic cameras share everything but the
Jacobian. Pixel centres sit at integer + 0.5 (COLMAP's convention)."""

from dataclasses import dataclass

import numba
import numpy as np
import torch

from . import kernels

DILATION_PX2 = 0.3
NEAR = 0.01


@dataclass
class Camera:
    """world -> camera ``viewmat`` (4x4; x right, y down, z forward) and intrinsics.

    pinhole: u = fx x/z + cx.  ortho: u = fx x + cx (fx, fy in pixels per world unit)."""

    viewmat: torch.Tensor
    K: torch.Tensor
    width: int
    height: int
    model: str = "pinhole"


def quat_to_rotmat(quats: torch.Tensor) -> torch.Tensor:
    w, x, y, z = torch.nn.functional.normalize(quats, dim=-1).unbind(-1)
    return torch.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1).reshape(quats.shape[:-1] + (3, 3))


def project(means, quats, log_scales, camera: Camera):
    """-> mean2d (N,2), conic (N,3: a, b, c of the inverse covariance), depth (N,), radius (N,), valid (N,)."""
    R, t = camera.viewmat[:3, :3], camera.viewmat[:3, 3]
    pc = means @ R.T + t
    x, y, z = pc.unbind(-1)
    fx, fy, cx, cy = camera.K[0, 0], camera.K[1, 1], camera.K[0, 2], camera.K[1, 2]
    M = quat_to_rotmat(quats) * torch.exp(log_scales)[:, None, :]
    cov_cam = R @ (M @ M.transpose(1, 2)) @ R.T
    zeros = torch.zeros_like(z)
    if camera.model == "pinhole":
        valid = z > NEAR
        zs = torch.where(valid, z, torch.ones_like(z))
        lim_x = 1.3 * 0.5 * camera.width / fx
        lim_y = 1.3 * 0.5 * camera.height / fy
        tx = torch.clamp(x / zs, -lim_x, lim_x) * zs
        ty = torch.clamp(y / zs, -lim_y, lim_y) * zs
        J = torch.stack([fx / zs, zeros, -fx * tx / zs ** 2, zeros, fy / zs, -fy * ty / zs ** 2], -1).reshape(-1, 2, 3)
        mean2d = torch.stack([fx * x / zs + cx, fy * y / zs + cy], -1)
    elif camera.model == "ortho":
        valid = torch.ones_like(z, dtype=torch.bool)
        ones = torch.ones_like(z)
        J = torch.stack([fx * ones, zeros, zeros, zeros, fy * ones, zeros], -1).reshape(-1, 2, 3)
        mean2d = torch.stack([fx * x + cx, fy * y + cy], -1)
    else:
        raise ValueError(f"camera model must be 'pinhole' or 'ortho', not {camera.model!r}")
    cov2 = J @ cov_cam @ J.transpose(1, 2)
    a = cov2[:, 0, 0] + DILATION_PX2
    b = cov2[:, 0, 1]
    c = cov2[:, 1, 1] + DILATION_PX2
    det = a * c - b * b
    valid = valid & (det > 0)
    det = torch.where(valid, det, torch.ones_like(det))
    conic = torch.stack([c / det, -b / det, a / det], -1)
    with torch.no_grad():
        mid = 0.5 * (a + c)
        radius = torch.ceil(3.0 * torch.sqrt(mid + torch.sqrt(torch.clamp(mid * mid - det, min=0.1))))
        on_screen = ((mean2d[:, 0] + radius > 0) & (mean2d[:, 0] - radius < camera.width)
                     & (mean2d[:, 1] + radius > 0) & (mean2d[:, 1] - radius < camera.height))
        valid = valid & on_screen
    return mean2d, conic, z, radius, valid


def _np(t: torch.Tensor) -> np.ndarray:
    return np.ascontiguousarray(t.detach().cpu().numpy(), dtype=np.float32)


class _Composite(torch.autograd.Function):
    """(mean2d, conic, opacity, features[N,4]) -> image (H, W, 4), alpha (H, W)."""

    @staticmethod
    def forward(ctx, mean2d, conic, opacity, features, radius, valid, width, height):
        m, co, op, ft = _np(mean2d), _np(conic), _np(opacity), _np(features)
        ids, offsets = kernels.bin_gaussians(m, _np(radius), ft[:, 3].copy(), valid.cpu().numpy(), width, height)
        n_chunks = max(1, numba.get_num_threads())
        image, final_t, n_seen = kernels.forward(ids, offsets, m, co, op, ft, width, height, n_chunks)
        ctx.saved = (ids, offsets, m, co, op, ft, final_t, n_seen, width, height, n_chunks)
        ctx.n_fragments = int(ids.size)
        alpha = torch.from_numpy(1.0 - final_t)
        return torch.from_numpy(image), alpha

    @staticmethod
    def backward(ctx, grad_image, grad_alpha):
        ids, offsets, m, co, op, ft, final_t, n_seen, width, height, n_chunks = ctx.saved
        g = kernels.backward(ids, offsets, m, co, op, ft, final_t, n_seen, _np(grad_image), _np(grad_alpha),
                             width, height, n_chunks)
        g = torch.from_numpy(g)
        return g[:, 0:2], g[:, 2:5], g[:, 5], g[:, 6:10], None, None, None, None


def rasterize(means, quats, log_scales, logit_opacities, colors, camera: Camera, background=None):
    """Render colour (H, W, 3), alpha (H, W) and expected depth (H, W; 0 where alpha is 0)."""
    mean2d, conic, depth, radius, valid = project(means, quats, log_scales, camera)
    opacity = torch.sigmoid(logit_opacities)
    features = torch.cat([colors, depth[:, None]], -1)
    image, alpha = _Composite.apply(mean2d, conic, opacity, features, radius, valid, camera.width, camera.height)
    rgb = image[..., :3]
    if background is not None:
        rgb = rgb + (1 - alpha)[..., None] * torch.as_tensor(background, dtype=rgb.dtype)
    depth_img = image[..., 3] / torch.clamp(alpha, min=1e-6)
    meta = {"means2d": mean2d, "radii": radius, "valid": valid, "depths": depth}
    return rgb, alpha, depth_img, meta
