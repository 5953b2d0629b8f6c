"""Test-time training of the Deep Template Matcher on crops of the scene's own satellite tile."""

import logging
import time

import numpy as np
import torch
import torch.nn.functional as F

from ..progress import Progress
from .network import TemplateMatcher
from .pairs import PairBatch, PairSampler

log = logging.getLogger(__name__)


def to_tensor(images: np.ndarray) -> torch.Tensor:
    """(B, h, w, 3) or (B, h, w) float32 -> (B, C, h, w)."""
    t = torch.from_numpy(np.ascontiguousarray(images))
    return t.unsqueeze(1) if t.ndim == 3 else t.permute(0, 3, 1, 2).contiguous()


def pair_loss(model: TemplateMatcher, batch: PairBatch) -> torch.Tensor:
    """BCE of the predicted and true IoU over every window, plus a ranking term that puts the
    highest-IoU window first (the search only keeps the peak)."""
    logits = model.iou_logits(to_tensor(batch.templates), to_tensor(batch.masks), to_tensor(batch.regions))
    target = torch.from_numpy(batch.ious)
    n = min(logits.shape[1], target.shape[1]), min(logits.shape[2], target.shape[2])
    logits, target = logits[:, :n[0], :n[1]], target[:, :n[0], :n[1]]
    bce = F.binary_cross_entropy_with_logits(logits, target)
    flat_logits, flat_target = logits.reshape(len(logits), -1), target.reshape(len(target), -1)
    rank = F.cross_entropy(flat_logits, flat_target.argmax(1))
    return bce + 0.2 * rank


def train_matcher(model: TemplateMatcher, sampler: PairSampler, steps: int, batch: int, lr: float, seed: int) -> dict:
    """Adam with a cosine schedule; returns the loss curve summary."""
    rng = np.random.default_rng(seed)
    torch.manual_seed(seed)
    optimiser = torch.optim.Adam(model.parameters(), lr=lr)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, max(steps, 1))
    model.train()
    losses, t0 = [], time.perf_counter()
    with Progress("matcher training", steps, "steps") as bar:
        for _ in range(steps):
            loss = pair_loss(model, sampler.batch(rng, batch))
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            schedule.step()
            losses.append(float(loss.detach()))
            bar.update(1, f"loss {np.mean(losses[-10:]):.4f}")
    model.eval()
    tail = max(1, steps // 10)
    summary = {"steps": steps, "batch": batch, "loss_first": float(np.mean(losses[:tail])) if losses else None,
               "loss_last": float(np.mean(losses[-tail:])) if losses else None,
               "seconds": time.perf_counter() - t0}
    log.info("dtm training: %d steps of %d pairs, loss %.4f -> %.4f, %.0f s", steps, batch,
             summary["loss_first"] or float("nan"), summary["loss_last"] or float("nan"), summary["seconds"])
    return summary
