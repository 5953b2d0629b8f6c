"""Settings of the metric stage (defaults; config.yaml's ``metric:`` overrides them)."""

from dataclasses import dataclass

from ..typed_settings import inherited


@dataclass(frozen=True)
class MetricSettings:
    backend: str = "camera_height"  # camera_height | known | mono_depth (local metric-depth weights)
    camera_height_m: float = 1.65  # ground photos are taken 1.4-1.9 m up; the scene's own height comes first
    height_tolerance: float = 0.25
    known_metres_per_unit: float | None = None
    depth_weights: str | None = None  # backend mono_depth: local transformers depth checkpoint folder
    depth_downscale: float = 2.0  # photos read at 1/downscale before the model's own resizing
    depth_inlier_threshold: float = 0.15  # |d - s z| / (s z) below this: a depth pair agrees with scale s
    depth_ransac_iterations: int = 200  # per photo, one pair per hypothesis
    depth_min_pairs: int = 20  # photos seeing fewer SfM points are left out
    seed: int = inherited(0, "seed")
