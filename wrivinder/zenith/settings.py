"""Settings of the zenith and ortho stages (defaults; config.yaml's ``zenith:`` and ``ortho:`` override them)."""

from dataclasses import dataclass, field

from ..metric.settings import MetricSettings
from ..typed_settings import inherited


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
    # the metric stage's prior (unless the scene gives its own), only to pick the pixel size here
    camera_height_m: float = inherited(MetricSettings.camera_height_m, "metric.camera_height_m")
    pixel_gsd_fraction: float = 0.5  # zenith pixel = this x satellite ground sampling distance
    default_pixel_m: float = 0.1  # when the scene has no satellite tile
    ground_band_frac: float = 0.35  # render Gaussians within this x camera height of the ground
    max_pixels: int = 4096
    frame_radius_heights: float = 20.0  # frame over ground points within this x camera height of a camera
    frame_cell_heights: float = 0.6  # ... over the plan cells of this side x camera height that hold ground points
    seed: int = inherited(0, "seed")
    segmentation: SegmentationSettings = field(default_factory=SegmentationSettings)


@dataclass(frozen=True)
class OrthoSettings:
    min_elevation_deg: float = 6.0  # views of a ground point flatter than this are not used
    depth_tolerance: float = 0.1  # hidden where something is this fraction of the point's depth nearer ...
    depth_tolerance_heights: float = 0.25  # ... or this x the camera height nearer, whichever is less
    depth_downscale: float = 8.0  # occlusion depth rendered at photo size / this
    photo_max_px: int = 1024  # photos sampled at most this size (longer side)
    block_px: int = 256  # zenith pixels are mosaicked in blocks of this side
    min_views: int = 1  # a pixel seen by fewer photos stays transparent
    splat_occlusion_min_psnr: float = 20.0  # splats with a lower held-out PSNR (dB) do not occlude
