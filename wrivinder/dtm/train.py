"""Test-time training of the Deep Template Matcher on crops of the scene's own satellite
tile alone (self-supervised). A pair is a template crop with the render's shape (turned,
rescaled) and a larger candidate region around it, with the true IoU of the template's
footprint and every window the search would score: the overlap of rotated boxes is the
quantity the matcher learns to predict. The crop is degraded to look like a splat render:
blur, blobby intensity jitter, colour shifts, noise, and holes where no photo saw the
ground. Then the loss and the training loop."""

import logging
import time
from dataclasses import dataclass

import cv2
import numpy as np
import torch
import torch.nn.functional as F

from ..placement import Placement
from ..progress import Progress
from .images import fill_holes
from .network import TemplateMatcher

log = logging.getLogger(__name__)


def rotated_iou(centre_a, size_a, angle_a, centre_b, size_b, angle_b) -> float:
    """Intersection over union of two rotated boxes (exact polygon intersection)."""
    area_a, area_b = size_a[0] * size_a[1], size_b[0] * size_b[1]
    if area_a <= 0 or area_b <= 0:
        return 0.0
    rect_a = (tuple(map(float, centre_a)), tuple(map(float, size_a)), float(angle_a))
    rect_b = (tuple(map(float, centre_b)), tuple(map(float, size_b)), float(angle_b))
    kind, points = cv2.rotatedRectangleIntersection(rect_a, rect_b)
    if kind == cv2.INTERSECT_NONE or points is None:
        return 0.0
    inter = cv2.contourArea(cv2.convexHull(points.astype(np.float32)))
    return float(inter / (area_a + area_b - inter))


def window_ious(footprint, window_size, window_angle, window_centres) -> np.ndarray:
    """IoU of one ``footprint`` (centre, size, angle) with boxes of ``window_size`` turned by
    ``window_angle`` at each of ``window_centres`` (N, 2)."""
    return np.array([rotated_iou(*footprint, c, window_size, window_angle) for c in np.asarray(window_centres, float)])


def smooth_field(rng, shape, cells: int, amplitude: float, channels: int = 1) -> np.ndarray:
    """Low-frequency random field ~ N(0, amplitude) on ``cells`` x ``cells`` control points."""
    coarse = rng.normal(0, amplitude, (cells, cells, channels)).astype(np.float32)
    field = cv2.resize(coarse, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)
    return field.reshape(shape[0], shape[1], channels)


def random_holes(rng, mask: np.ndarray, max_holes: int = 3) -> np.ndarray:
    """Cut up to ``max_holes`` ellipses out of the mask (roofs, occluders, unseen ground)."""
    out = mask.copy()
    h, w = mask.shape
    for _ in range(rng.integers(0, max_holes + 1)):
        centre = (int(rng.uniform(0, w)), int(rng.uniform(0, h)))
        axes = (int(rng.uniform(0.05, 0.25) * w), int(rng.uniform(0.05, 0.25) * h))
        cv2.ellipse(out, centre, axes, float(rng.uniform(0, 180)), 0, 360, 0.0, -1)
    return out


def degrade(rng, rgb: np.ndarray, mask: np.ndarray):
    """(h, w, 3) float32 [0, 1] crop and its mask -> (rendered-looking crop, reduced mask)."""
    out = cv2.GaussianBlur(rgb, (0, 0), float(rng.uniform(0.3, 2.0)))
    out = out * np.exp(smooth_field(rng, out.shape[:2], int(rng.integers(3, 9)), 0.15, 1))
    gain = rng.uniform(0.8, 1.2, 3).astype(np.float32)
    bias = rng.uniform(-0.08, 0.08, 3).astype(np.float32)
    out = np.clip(out * gain + bias, 0, 1) ** float(rng.uniform(0.7, 1.4))
    grey = out.mean(axis=2, keepdims=True)
    out = grey + float(rng.uniform(0.6, 1.3)) * (out - grey)
    out = out + rng.normal(0, 0.02, out.shape).astype(np.float32)
    return np.clip(out, 0, 1).astype(np.float32), random_holes(rng, mask)


@dataclass
class PairBatch:
    templates: np.ndarray  # (B, h, w, 3) float32
    masks: np.ndarray  # (B, h, w) float32
    regions: np.ndarray  # (B, H, W, 3) float32
    ious: np.ndarray  # (B, n_y, n_x) true IoU of the footprint with each window


@dataclass
class PairSampler:
    """``canvases``: masks of the render at each search rotation (all the same padded size);
    ``footprint_size``: the render's w, h in working pixels; the windows step by ``stride``."""

    tile: np.ndarray  # (H, W, 3) float32 working resolution
    canvases: list  # [(rotation_deg, mask (h, w))]
    footprint_size: tuple
    stride: int
    margin: int  # working pixels of region around the template on each side (multiple of stride)
    rotation_jitter_deg: float
    scale_jitter: float
    degrade: bool = True

    def region_size(self) -> tuple:
        h, w = self.canvases[0][1].shape
        return h + 2 * self.margin, w + 2 * self.margin

    def window_centres(self, region_origin) -> np.ndarray:
        """(n_y, n_x, 2) tile coordinates of every window centre in a region."""
        h, w = self.canvases[0][1].shape
        H, W = self.region_size()
        xs = region_origin[0] + w / 2 + np.arange(0, W - w + 1, self.stride)
        ys = region_origin[1] + h / 2 + np.arange(0, H - h + 1, self.stride)
        return np.stack(np.meshgrid(xs, ys), axis=-1)

    def sample(self, rng):
        """One pair: template, mask, region, IoU per window."""
        rotation, canvas_mask = self.canvases[rng.integers(len(self.canvases))]
        h, w = canvas_mask.shape
        H, W = self.region_size()
        tile_h, tile_w = self.tile.shape[:2]
        jitter = float(rng.uniform(-self.rotation_jitter_deg, self.rotation_jitter_deg))
        scale = float(np.exp(rng.uniform(-np.log1p(self.scale_jitter), np.log1p(self.scale_jitter))))
        shift = rng.uniform(-self.margin, self.margin, 2)
        origin = np.array([rng.integers(0, tile_w - W + 1), rng.integers(0, tile_h - H + 1)], float)
        centre = origin + np.array([W, H]) / 2 + shift
        # template pixel u shows tile point centre + scale R(jitter) (u - canvas centre)
        M = Placement(tuple(centre), jitter, scale, (w, h)).matrix_index()
        crop = cv2.warpAffine(self.tile, M, (w, h), flags=cv2.WARP_INVERSE_MAP | cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_REFLECT)
        mask = canvas_mask
        if self.degrade:
            crop, mask = degrade(rng, crop, canvas_mask)
        template = fill_holes(crop, mask)
        x0, y0 = int(origin[0]), int(origin[1])
        region = self.tile[y0:y0 + H, x0:x0 + W]
        footprint = (centre, tuple(scale * np.asarray(self.footprint_size, float)), rotation + jitter)
        centres = self.window_centres(origin)
        ious = window_ious(footprint, self.footprint_size, rotation, centres.reshape(-1, 2)).reshape(centres.shape[:2])
        return template, mask, region, ious.astype(np.float32)

    def batch(self, rng, size: int) -> PairBatch:
        parts = [self.sample(rng) for _ in range(size)]
        return PairBatch(*(np.stack(p) for p in zip(*parts)))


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
