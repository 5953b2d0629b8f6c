"""Settings of the zenith and metric stages (defaults; config.yaml overrides them)."""

from dataclasses import dataclass


@dataclass(frozen=True)
class ZenithSettings:
    camera_height_m: float = 1.65  # prior, only to pick the pixel size here
    pixel_gsd_fraction: float = 0.5  # zenith pixel = this x satellite ground sampling distance
    default_pixel_m: float = 0.1  # when the scene has no satellite tile
    ground_band_frac: float = 0.35  # render Gaussians within this x camera height of the ground
    max_pixels: int = 4096
    seed: int = 0


@dataclass(frozen=True)
class MetricSettings:
    backend: str = "camera_height"  # camera_height | known (monocular depth: not built yet)
    camera_height_m: float = 1.65
    height_tolerance: float = 0.25
    known_metres_per_unit: float | None = None
