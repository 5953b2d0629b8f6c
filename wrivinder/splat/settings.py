"""Settings of the splat stage (defaults; config.yaml's ``splat:`` overrides them)."""

from dataclasses import dataclass, field

from ..typed_settings import inherited, runtime


@dataclass(frozen=True)
class DensifySettings:
    start_frac: float = 0.03
    stop_frac: float = 0.6
    every: int = 50
    reset_every_frac: float = 0.2
    grad_threshold: float = 0.0002  # |d loss / d mean2d| in NDC units, averaged over visible views
    dense_frac: float = 0.01  # clone below this fraction of the scene extent, split above
    prune_opacity: float = 0.005
    prune_scale_frac: float = 0.1
    max_gaussians: int = 60_000


@dataclass(frozen=True)
class SplatSettings:
    iterations: int = 2500
    downscale: float = 4.0  # training resolution = photo size / downscale
    # ... and at most this many pixels per view: the time per step grows with them (R1's
    # 2000x1125 drone photos at /4 are 2.9x the 256x192 of 1024x768 photos)
    max_train_pixels: int = 50_000
    sh_degree: int = 3  # reached a third of the way through the run, one degree at a time
    holdout_every: int = 8
    lambda_dssim: float = 0.2
    lr_means: float = 1.6e-4  # times the scene extent, decayed x0.01 over the run
    lr_scale: float = 3.0  # all rates times this: the budget is 10x shorter than the reference
    lr_sh0: float = 2.5e-3
    lr_opacity: float = 5e-2
    lr_scales: float = 5e-3
    lr_quats: float = 1e-3
    lr_background: float = 1e-2  # the learned background colour's rate (not scaled by lr_scale)
    init_opacity: float = 0.1
    densify: DensifySettings = field(default_factory=DensifySettings)
    seed: int = inherited(0, "seed")
    threads: int = runtime(2)
