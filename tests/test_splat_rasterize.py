"""The compiled rasterizer against a brute-force per-pixel torch reference."""

import math

import numpy as np
import pytest
import torch

from wrivinder.splat import kernels
from wrivinder.splat.rasterize import Camera, project, rasterize

W, H = 40, 28


def reference_composite(mean2d, conic, opacity, features, radius, valid, width, height):
    """Every pixel against every Gaussian, with the kernel's rules (tiles, skips, early stop)."""
    order = torch.argsort(features[:, 3].detach())
    order = order[valid[order]]
    m, co, op, ft, r = mean2d[order], conic[order], opacity[order], features[order], radius[order]
    ys, xs = torch.meshgrid(torch.arange(height) + 0.5, torch.arange(width) + 0.5, indexing="ij")
    dx = xs[..., None] - m[:, 0]
    dy = ys[..., None] - m[:, 1]
    power = -0.5 * (co[:, 0] * dx ** 2 + co[:, 2] * dy ** 2) - co[:, 1] * dx * dy
    alpha = torch.clamp(op * torch.exp(power), max=kernels.ALPHA_MAX)
    tx, ty = (xs // kernels.TILE)[..., None], (ys // kernels.TILE)[..., None]
    in_tile = ((tx >= torch.floor((m[:, 0] - r) / kernels.TILE)) & (tx <= torch.floor((m[:, 0] + r) / kernels.TILE))
               & (ty >= torch.floor((m[:, 1] - r) / kernels.TILE)) & (ty <= torch.floor((m[:, 1] + r) / kernels.TILE)))
    alpha = torch.where((power <= 0) & (alpha >= kernels.ALPHA_MIN) & in_tile, alpha, torch.zeros_like(alpha))
    t_after = torch.cumprod(1 - alpha, -1)
    keep = torch.cumsum((t_after < kernels.T_MIN).int(), -1) == 0
    alpha = alpha * keep
    t_after = torch.cumprod(1 - alpha, -1)
    t_before = torch.cat([torch.ones_like(t_after[..., :1]), t_after[..., :-1]], -1)
    image = torch.einsum("hwn,nc->hwc", alpha * t_before, ft)
    return image, 1 - t_after[..., -1]


def _scene(n=30, seed=0, ortho=False):
    g = torch.Generator().manual_seed(seed)
    means = torch.rand(n, 3, generator=g) * torch.tensor([3.0, 2.0, 2.0]) + torch.tensor([-1.5, -1.0, 3.0])
    quats = torch.randn(n, 4, generator=g)
    log_scales = torch.log(torch.rand(n, 3, generator=g) * 0.25 + 0.05)
    logit_op = torch.logit(torch.rand(n, generator=g) * 0.8 + 0.1)
    colors = torch.rand(n, 3, generator=g)
    if ortho:
        K = torch.tensor([[10.0, 0, W / 2], [0, 10.0, H / 2], [0, 0, 1]])
    else:
        K = torch.tensor([[30.0, 0, W / 2], [0, 30.0, H / 2], [0, 0, 1]])
    cam = Camera(torch.eye(4), K, W, H, "ortho" if ortho else "pinhole")
    return [means, quats, log_scales, logit_op, colors], cam


def _reference_rasterize(means, quats, log_scales, logit_op, colors, cam):
    mean2d, conic, depth, radius, valid = project(means, quats, log_scales, cam)
    feats = torch.cat([colors, depth[:, None]], -1)
    image, alpha = reference_composite(mean2d, conic, torch.sigmoid(logit_op), feats, radius, valid, cam.width,
                                       cam.height)
    return image[..., :3], alpha, image[..., 3] / torch.clamp(alpha, min=1e-6)


@pytest.mark.parametrize("ortho", [False, True])
def test_forward_matches_reference(ortho):
    params, cam = _scene(ortho=ortho)
    rgb, alpha, depth, _ = rasterize(*params, cam)
    ref_rgb, ref_alpha, ref_depth = _reference_rasterize(*params, cam)
    assert alpha.max() > 0.5  # the scene is actually on screen
    torch.testing.assert_close(rgb, ref_rgb, atol=1e-4, rtol=0)
    torch.testing.assert_close(alpha, ref_alpha, atol=1e-4, rtol=0)
    covered = ref_alpha > 0.05
    torch.testing.assert_close(depth[covered], ref_depth[covered], atol=1e-3, rtol=1e-4)


@pytest.mark.parametrize("ortho", [False, True])
def test_gradients_of_every_parameter_match_reference_autograd(ortho):
    params, cam = _scene(ortho=ortho, seed=1)
    g = torch.Generator().manual_seed(5)
    w_rgb, w_a, w_d = torch.randn(H, W, 3, generator=g), torch.randn(H, W, generator=g), torch.randn(H, W, generator=g)

    def grads(fn):
        leaves = [p.clone().requires_grad_(True) for p in params]
        rgb, alpha, depth = fn(*leaves, cam)[:3]
        loss = (rgb * w_rgb).sum() + (alpha * w_a).sum() + 0.1 * (depth * alpha * w_d).sum()
        loss.backward()
        return [p.grad for p in leaves]

    for ours, ref, name in zip(grads(rasterize), grads(_reference_rasterize),
                               ["means", "quats", "log_scales", "logit_opacities", "colors"]):
        scale = ref.abs().max().item()
        assert scale > 0, name
        torch.testing.assert_close(ours, ref, atol=2e-4 * scale, rtol=1e-3, msg=name)


def test_early_termination_stops_behind_opaque_layers():
    """Opaque near Gaussians hide the far ones completely: their gradients are exactly zero."""
    n = 12
    means = torch.tensor([[0.0, 0.0, 2.0 + 0.01 * i] for i in range(n)])
    params = [means, torch.tensor([[1.0, 0, 0, 0]]).repeat(n, 1), torch.full((n, 3), math.log(50.0)),
              torch.full((n,), 8.0), torch.rand(n, 3)]
    cam = Camera(torch.eye(4), torch.tensor([[10.0, 0, W / 2], [0, 10.0, H / 2], [0, 0, 1]]), W, H)
    leaves = [p.clone().requires_grad_(True) for p in params]
    rgb, alpha, _, _ = rasterize(*leaves, cam)
    rgb.sum().backward()
    assert alpha[H // 2, W // 2] > 0.999
    # each layer is clamped to alpha 0.99, so the third leaves T = 1e-6 < 1e-4 and the walk stops
    assert leaves[4].grad[3:].abs().max() == 0
    assert leaves[4].grad[0].abs().sum() > 0


def test_projection_closed_forms():
    iso = [torch.tensor([[0.0, 0.0, 4.0]]), torch.tensor([[1.0, 0, 0, 0]]), torch.full((1, 3), math.log(0.1))]
    pin = Camera(torch.eye(4), torch.tensor([[50.0, 0, 20], [0, 50.0, 14], [0, 0, 1]]), W, H)
    mean2d, conic, depth, radius, valid = project(*iso, pin)
    var = (50 * 0.1 / 4) ** 2 + 0.3
    torch.testing.assert_close(mean2d, torch.tensor([[20.0, 14.0]]))
    torch.testing.assert_close(conic, torch.tensor([[1 / var, 0.0, 1 / var]]))
    assert depth.item() == 4.0 and valid.item() and radius.item() == math.ceil(3 * math.sqrt(var))
    ortho = Camera(torch.eye(4), torch.tensor([[8.0, 0, 20], [0, 8.0, 14], [0, 0, 1]]), W, H, "ortho")
    _, conic, _, _, _ = project(*iso, ortho)
    torch.testing.assert_close(conic[0, 0], torch.tensor(1 / ((8 * 0.1) ** 2 + 0.3)))
    behind = project(torch.tensor([[0.0, 0.0, -1.0]]), iso[1], iso[2], pin)[4]
    assert not behind.item()


def test_optimisation_fits_a_target_image():
    torch.manual_seed(0)
    ys, xs = torch.meshgrid(torch.linspace(0, 1, H), torch.linspace(0, 1, W), indexing="ij")
    target = torch.stack([xs, ys, 0.5 * torch.ones_like(xs)], -1)
    target[(xs - 0.6) ** 2 + (ys - 0.4) ** 2 < 0.04] = torch.tensor([0.9, 0.1, 0.1])
    cam = Camera(torch.eye(4), torch.tensor([[float(W), 0, W / 2], [0, float(W), H / 2], [0, 0, 1]]), W, H, "ortho")
    n = 300
    means = torch.cat([torch.rand(n, 2) * torch.tensor([1.0, H / W]) - torch.tensor([0.5, 0.5 * H / W]),
                       torch.rand(n, 1) + 1], -1).requires_grad_(True)
    quats = torch.tensor([[1.0, 0, 0, 0]]).repeat(n, 1).requires_grad_(True)
    log_scales = torch.full((n, 3), math.log(0.03)).requires_grad_(True)
    logit_op = torch.zeros(n).requires_grad_(True)
    colors = torch.full((n, 3), 0.5).requires_grad_(True)
    opt = torch.optim.Adam([{"params": [means], "lr": 0.005}, {"params": [log_scales, quats], "lr": 0.02},
                            {"params": [logit_op, colors], "lr": 0.05}])
    for _ in range(150):
        rgb, _, _, _ = rasterize(means, quats, log_scales, logit_op, colors, cam, background=torch.zeros(3))
        loss = torch.nn.functional.mse_loss(rgb, target)
        opt.zero_grad()
        loss.backward()
        opt.step()
    psnr = -10 * math.log10(loss.item())
    assert psnr > 24.0


def test_kernels_bin_each_gaussian_into_the_tiles_it_touches():
    means2d = np.array([[8.0, 8.0], [30.0, 8.0], [20.0, 20.0]], np.float32)
    ids, offsets = kernels.bin_gaussians(means2d, np.array([3.0, 3.0, 10.0], np.float32),
                                         np.array([3.0, 2.0, 1.0], np.float32), np.ones(3, bool), 40, 28)
    per_tile = [list(ids[offsets[t]:offsets[t + 1]]) for t in range(len(offsets) - 1)]
    assert per_tile[0] == [2, 0] and per_tile[1] == [2, 1] and per_tile[4] == [2]  # near first
