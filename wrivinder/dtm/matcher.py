"""The Deep Template Matcher backend: train on the tile (unless a checkpoint is given and
no steps are asked for), embed the tile once per sub-stride shift, and correlate every
turned and scaled template against it."""

import logging
import pickle
from pathlib import Path

import cv2
import numpy as np
import torch

from ..errors import InputError
from .images import warp_template
from .network import TemplateMatcher, masked_cosine
from .scores import ScoreMaps
from .settings import DtmSettings
from .train import PairSampler, to_tensor, train_matcher

log = logging.getLogger(__name__)
SEARCH_SHIFTS = 2  # tile embeddings per axis: feature stride 8 -> placement grid of 4 px


def _pad_to(img: np.ndarray, h: int, w: int) -> np.ndarray:
    """Centre a canvas (even sizes) in an h x w one, zeros around."""
    dy, dx = (h - img.shape[0]) // 2, (w - img.shape[1]) // 2
    pad = ((dy, h - img.shape[0] - dy), (dx, w - img.shape[1] - dx)) + ((0, 0),) * (img.ndim - 2)
    return np.pad(img, pad)


def build_model(settings: DtmSettings) -> TemplateMatcher:
    net = settings.network
    model = TemplateMatcher(net.width, net.stages, net.embed_dim)
    if net.weights:
        path = Path(net.weights)
        if not path.is_file():
            raise InputError(path, "DTM checkpoint named in config (dtm.network.weights) does not exist")
        try:
            model.load_state_dict(torch.load(path, map_location="cpu", weights_only=True))
        except (RuntimeError, ValueError, OSError, pickle.UnpicklingError) as err:
            raise InputError(path, f"not a checkpoint of this DTM network ({err})") from None
        log.info("dtm: weights from %s", path)
    return model


def common_templates(rgba, base_scale, rotations, factors, multiple):
    """Templates per (scale, rotation), all padded to one size that is a multiple of ``multiple``."""
    raw = [[warp_template(rgba, r, base_scale * f) for r in rotations] for f in factors]
    h = max(t.mask.shape[0] for row in raw for t in row)
    w = max(t.mask.shape[1] for row in raw for t in row)
    h, w = -(-h // multiple) * multiple, -(-w // multiple) * multiple
    rgb = np.stack([[_pad_to(t.rgb, h, w) for t in row] for row in raw])
    mask = np.stack([[_pad_to(t.mask, h, w) for t in row] for row in raw])
    return rgb, mask  # (S, R, h, w, 3), (S, R, h, w)


def make_sampler(tile, rgba, base_scale, rotations, factors, masks, stride, settings: DtmSettings) -> PairSampler:
    train = settings.train
    unit = int(np.argmin(np.abs(np.log(factors))))  # the canvases at (nearly) the metric scale
    step_deg = 360.0 / len(rotations)
    scale_step = float(np.exp(np.diff(np.log(factors)).mean())) - 1 if len(factors) > 1 else 0.1
    margin = max(stride, int(round(train.margin_frac * max(masks.shape[2:]) / stride)) * stride)
    return PairSampler(tile, list(zip(rotations, masks[unit])),
                       (rgba.shape[1] * base_scale, rgba.shape[0] * base_scale), stride, margin,
                       train.rotation_jitter_deg if train.rotation_jitter_deg is not None else step_deg / 2,
                       train.scale_jitter if train.scale_jitter is not None else scale_step / 2, train.degrade)


@torch.no_grad()
def dense_scores(model: TemplateMatcher, tile, templates, masks, progress=None) -> tuple[np.ndarray, float]:
    """Predicted IoU (S, R, H, W) for centres on a grid of stride / SEARCH_SHIFTS working pixels."""
    stride = model.stride
    S, R, h, w = masks.shape
    H, W = tile.shape[:2]
    step = stride // SEARCH_SHIFTS
    n_y, n_x = H // step + 1, W // step + 1
    scores = np.full((S, R, n_y, n_x), -np.inf, np.float32)
    fill = [float(v) for v in tile.reshape(-1, 3).mean(0)]
    kernels = [model.trunk(to_tensor(templates[s])) for s in range(S)]
    cell_masks = [model.feature_mask(to_tensor(masks[s])) for s in range(S)]
    for ky in range(SEARCH_SHIFTS):
        for kx in range(SEARCH_SHIFTS):
            top, left = h // 2 - ky * step, w // 2 - kx * step
            bottom = -(-(top + H + h // 2) // stride) * stride - top - H
            right = -(-(left + W + w // 2) // stride) * stride - left - W
            padded = cv2.copyMakeBorder(tile, top, bottom, left, right, cv2.BORDER_CONSTANT, value=fill)
            features = model.trunk(to_tensor(padded[None]))
            for s in range(S):
                iou = torch.sigmoid(model.gain * masked_cosine(features, kernels[s], cell_masks[s]) + model.bias)
                block = iou.numpy()[:, :len(range(ky, n_y, SEARCH_SHIFTS)), :len(range(kx, n_x, SEARCH_SHIFTS))]
                scores[s, :, ky::SEARCH_SHIFTS, kx::SEARCH_SHIFTS][:, :block.shape[1], :block.shape[2]] = block
            if progress is not None:
                progress.update(S * R / SEARCH_SHIFTS ** 2)
    return scores, float(step)


def dtm_score_maps(tile, rgba, base_scale, rotations, factors, settings: DtmSettings, progress=None):
    torch.set_num_threads(settings.threads)
    torch.manual_seed(settings.seed)
    model = build_model(settings)
    templates, masks = common_templates(rgba, base_scale, rotations, factors, 2 * model.stride)
    training = {"steps": 0}
    if settings.train.steps > 0:
        sampler = make_sampler(tile, rgba, base_scale, rotations, factors, masks, model.stride, settings)
        training = train_matcher(model, sampler, settings.train.steps, settings.train.batch, settings.train.lr,
                                 settings.seed)
    model.eval()
    scores, step = dense_scores(model, tile, templates, masks, progress)
    info = {"training": training, "network": {"width": settings.network.width, "stages": settings.network.stages,
                                              "embed_dim": settings.network.embed_dim,
                                              "weights": settings.network.weights, "stride": model.stride}}
    return ScoreMaps(scores, step, np.asarray(rotations, float), np.asarray(factors, float)), info
