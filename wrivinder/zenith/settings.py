"""Settings of the zenith and metric stages (defaults; config.yaml overrides them)."""

from dataclasses import dataclass


@dataclass(frozen=True)
class SegmentationSettings:
    """Which SfM points are ground: ``geometric`` (plane below the cameras, no model) or
    ``learned`` (a local transformers semantic-segmentation checkpoint in ``weights``)."""
    backend: str = "geometric"  # geometric | learned (falls back to geometric, logged, without weights)
    weights: str | None = None  # local checkpoint folder; nothing is downloaded
    downscale: float = 2.0  # photos read at 1/downscale before the model's own resizing
    ground_classes: tuple[str, ...] | None = None  # label names that are ground; None: the paper's list


@dataclass(frozen=True)
class ZenithSettings:
    camera_height_m: float = 1.65  # prior (unless the scene gives its own), only to pick the pixel size here
    pixel_gsd_fraction: float = 0.5  # zenith pixel = this x satellite ground sampling distance
    default_pixel_m: float = 0.1  # when the scene has no satellite tile
    ground_band_frac: float = 0.35  # render Gaussians within this x camera height of the ground
    max_pixels: int = 4096
    frame_radius_heights: float = 20.0  # frame over ground points within this x camera height of a camera
    frame_cell_heights: float = 0.6  # ... over the plan cells of this side x camera height that hold ground points
    seed: int = 0
    segmentation: SegmentationSettings = SegmentationSettings()


@dataclass(frozen=True)
class MetricSettings:
    backend: str = "camera_height"  # camera_height | known | mono_depth (local metric-depth weights)
    camera_height_m: float = 1.65
    height_tolerance: float = 0.25
    known_metres_per_unit: float | None = None
    depth_weights: str | None = None  # backend mono_depth: local transformers depth checkpoint folder
    depth_downscale: float = 2.0  # photos read at 1/downscale before the model's own resizing
    depth_inlier_threshold: float = 0.15  # |d - s z| / (s z) below this: a depth pair agrees with scale s
    depth_ransac_iterations: int = 200  # per photo, one pair per hypothesis
    depth_min_pairs: int = 20  # photos seeing fewer SfM points are left out
    seed: int = 0
