"""Monocular metric depth for the metric scale (``metric.backend: mono_depth``).

A local transformers depth checkpoint (``AutoModelForDepthEstimation``: Depth Anything V2
*Metric*, ZoeDepth, GLPN, DPT heads trained for metric depth; DepthPro too where torchvision
is installed) predicts metres per pixel of each registered photo; its values at the SfM
points' observations are paired with their SfM depths z = e3 . (R X + t), and
:func:`~wrivinder.scale.scale_from_depth_pairs` turns the pairs into the scale."""

import inspect
import logging
from pathlib import Path

import numpy as np
import torch

from ..checkpoints import load_checkpoint, read_rgb, require_transformers
from ..errors import InputError
from ..scale import ScaleEstimate, scale_from_depth_pairs
from .settings import MetricSettings

log = logging.getLogger(__name__)

KEY = "metric.depth_weights"


class DepthEstimator:
    """A local depth checkpoint: RGB photo -> (H, W) depth in metres."""

    def __init__(self, weights, key: str = KEY):
        require_transformers(weights, key)
        from transformers import AutoModelForDepthEstimation

        self.model, self.processor = load_checkpoint(weights, key, [AutoModelForDepthEstimation])
        if getattr(self.model.config, "depth_estimation_type", None) == "relative":
            raise InputError(weights, f"{key}: a relative-depth checkpoint (depth_estimation_type: relative) gives "
                                      "no metric scale; use a metric one (e.g. Depth Anything V2 Metric)")

    @torch.inference_mode()
    def __call__(self, rgb: np.ndarray) -> np.ndarray:
        h, w = rgb.shape[:2]
        inputs = self.processor(images=rgb, return_tensors="pt")
        outputs = self.model(**inputs)
        post = getattr(self.processor, "post_process_depth_estimation", None)
        if post is not None:
            kwargs = {"target_sizes": [(h, w)]}
            if "source_sizes" in inspect.signature(post).parameters:  # ZoeDepth removes its padding
                kwargs["source_sizes"] = [(h, w)]
            depth = post(outputs, **kwargs)[0]["predicted_depth"]
        else:
            depth = torch.nn.functional.interpolate(outputs.predicted_depth[:, None], size=(h, w), mode="bilinear",
                                                    align_corners=False)[0, 0]
        return np.asarray(depth.float().cpu().numpy(), np.float64).reshape(h, w)


def sfm_depths(obs, xyz: np.ndarray) -> np.ndarray:
    """z = e3 . (R X + t) of the points a photo sees."""
    X = xyz[obs.point_index].astype(np.float64)
    return X @ obs.cam_from_world[2, :3] + obs.cam_from_world[2, 3]


def depth_pairs(observations, xyz, images_dir, predict, downscale: float = 1.0):
    """(photo name, SfM depths, predicted depths at the observations) of each photo."""
    out = []
    for obs in observations:
        if len(obs.point_index) == 0:
            continue
        depth = predict(read_rgb(Path(images_dir) / obs.name, downscale))
        out.append((obs.name, sfm_depths(obs, xyz), obs.values_in(depth)))
    return out


def scale_from_mono_depth(sparse_dir, images_dir, settings: MetricSettings) -> ScaleEstimate:
    """Metres per model unit from a local metric-depth checkpoint and the SfM model's tracks."""
    if not settings.depth_weights:
        raise ValueError("metric.backend mono_depth needs metric.depth_weights (a local checkpoint folder)")
    if sparse_dir is None or images_dir is None:
        raise ValueError("metric.backend mono_depth needs the SfM model and the photos")
    from ..sfm.model import image_observations, load_reconstruction, sparse_points

    rec = load_reconstruction(sparse_dir)
    xyz, _ = sparse_points(rec)
    estimator = DepthEstimator(settings.depth_weights)
    pairs = depth_pairs(image_observations(rec), xyz, images_dir, estimator, settings.depth_downscale)
    estimate = scale_from_depth_pairs(pairs, np.random.default_rng(settings.seed), settings.depth_inlier_threshold,
                                      settings.depth_ransac_iterations, settings.depth_min_pairs)
    estimate.details.update(model=type(estimator.model).__name__, weights=str(settings.depth_weights))
    return estimate
