"""Adaptive density control of 3DGS, as a strategy object with hooks around backward:
clone small Gaussians and split large ones where the screen-space positional gradient is
high, prune transparent or oversized ones, and reset opacities now and then. Its schedule
is set from the iteration budget rather than the reference 30k-step constants."""

import math

import torch

from .rasterize import quat_to_rotmat
from .settings import DensifySettings


def replace_params(params: dict, optimizer, param_fn, state_fn, names=None) -> None:
    """Swap each named tensor (default: all) for ``param_fn(name, old)`` and carry Adam's
    moments by ``state_fn``."""
    for name in names or list(params):
        old = params[name]
        group = next(g for g in optimizer.param_groups if g["name"] == name)
        state = optimizer.state.pop(old, None)
        new = torch.nn.Parameter(param_fn(name, old.detach()))
        group["params"] = [new]
        if state:
            for key in ("exp_avg", "exp_avg_sq"):
                state[key] = state_fn(state[key])
            optimizer.state[new] = state
        params[name] = new


class DensifyStrategy:
    def __init__(self, settings: DensifySettings, iterations: int, scene_extent: float, n: int):
        self.s = settings
        self.start = int(settings.start_frac * iterations)
        self.stop = int(settings.stop_frac * iterations)
        self.reset_every = max(int(settings.reset_every_frac * iterations), settings.every * 3)
        self.extent = scene_extent
        self._reset_stats(n)
        self.history = []

    def _reset_stats(self, n):
        self.grad_sum = torch.zeros(n)
        self.count = torch.zeros(n)

    def step_pre_backward(self, meta: dict) -> None:
        meta["means2d"].retain_grad()

    @torch.no_grad()
    def step_post_backward(self, params, optimizer, meta, step: int, width: int, height: int) -> None:
        if step >= self.stop:
            return
        grad = meta["means2d"].grad
        if grad is not None:
            visible = meta["valid"]
            ndc = grad[visible] * torch.tensor([width / 2, height / 2])
            self.grad_sum[visible] += ndc.norm(dim=-1)
            self.count[visible] += 1
        if step > self.start and step % self.s.every == 0:
            self._refine(params, optimizer, step)
        if step > 0 and step % self.reset_every == 0:
            self._reset_opacity(params, optimizer)

    def _refine(self, params, optimizer, step):
        n_before = len(params["means"])
        avg = self.grad_sum / self.count.clamp(min=1)
        high = avg > self.s.grad_threshold
        scale = torch.exp(params["log_scales"]).max(dim=-1).values
        small = scale <= self.s.dense_frac * self.extent
        room = max(self.s.max_gaussians - n_before, 0)
        clone = torch.nonzero(high & small).squeeze(1)[:room]
        split = torch.nonzero(high & ~small).squeeze(1)[:max(room - len(clone), 0) // 2]
        new = {name: torch.cat([p.detach()[clone], p.detach()[split], p.detach()[split]]) for name, p in params.items()}
        if len(split):  # two children drawn from the parent, each 1/1.6 its size
            R = quat_to_rotmat(params["quats"].detach()[split])
            s = torch.exp(params["log_scales"].detach()[split])
            offsets = torch.einsum("nij,nj->ni", R.repeat(2, 1, 1), torch.randn(2 * len(split), 3) * s.repeat(2, 1))
            new["means"][len(clone):] += offsets
            new["log_scales"][len(clone):] -= math.log(1.6)
        extra = len(clone) + 2 * len(split)
        replace_params(params, optimizer, lambda name, p: torch.cat([p, new[name]]),
                       lambda st: torch.cat([st, torch.zeros((extra,) + st.shape[1:])]))
        # the split parents go, and so do the transparent and the oversized
        keep = torch.ones(len(params["means"]), dtype=torch.bool)
        keep[split] = False
        keep &= torch.sigmoid(params["logit_opacities"].detach()) > self.s.prune_opacity
        if step > self.reset_every:
            keep &= torch.exp(params["log_scales"].detach()).max(dim=-1).values < self.s.prune_scale_frac * self.extent
        replace_params(params, optimizer, lambda name, p: p[keep], lambda st: st[keep])
        self.history.append({"step": step, "before": n_before, "cloned": len(clone), "split": len(split),
                             "after": len(params["means"])})
        self._reset_stats(len(params["means"]))

    def _reset_opacity(self, params, optimizer):
        """Cap opacities at 0.01 and forget their moments, so floaters must earn opacity again."""
        cap = torch.logit(torch.tensor(0.01))
        replace_params(params, optimizer, lambda name, p: torch.minimum(p, cap), torch.zeros_like,
                       names=["logit_opacities"])
