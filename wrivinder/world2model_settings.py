"""Settings of World2Model, the SfM model's fit to the true camera positions (config.yaml's ``world2model:``)."""

from dataclasses import dataclass

from .typed_settings import inherited


@dataclass(frozen=True)
class World2ModelSettings:
    ransac_max_error_m: float = 5.0  # inlier threshold of the SfM -> ground-truth similarity
    seed: int = inherited(0, "seed")
