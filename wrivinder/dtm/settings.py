"""Settings of the dtm stage (defaults; config.yaml's ``dtm:`` overrides them)."""

from dataclasses import dataclass, field

from ..typed_settings import inherited, runtime


@dataclass(frozen=True)
class NetworkSettings:
    width: float = 0.5  # channel multiplier of ResNet-18 (1.0 = 64..512 channels)
    stages: int = 2  # residual stages kept: 2 -> feature stride 8, 3 -> stride 16
    embed_dim: int = 64  # 1x1 projection of the last stage, compared by masked cosine
    weights: str | None = None  # local checkpoint (state_dict); random initialisation without


@dataclass(frozen=True)
class TrainSettings:
    steps: int = 100
    batch: int = 12
    lr: float = 2e-3
    margin_frac: float = 0.25  # candidate region = template + this x template size on each side
    rotation_jitter_deg: float | None = None  # default: half the search's rotation step
    scale_jitter: float | None = None  # default: half the search's scale step
    degrade: bool = True  # blur, blobby jitter, colour shifts, holes: look like a splat render


@dataclass(frozen=True)
class DtmSettings:
    backend: str = "ncc_auto"  # ncc | ncc_intensity | ncc_gradient | ncc_all | ncc_auto | dtm
    # renders searched: the photos' ground mosaic, the splats seen from above
    sources: tuple[str, ...] = ("ortho", "splat")
    work_gsd_m: float = 0.3  # matching resolution; the tile is resampled to it
    rotations: int = 36  # search angles over the full turn (the zenith x axis knows no north)
    rotation_prior: str = "none"  # none | manhattan: only angles that align the dominant directions
    prior_half_width_deg: float = 6.0  # manhattan: angles within this of each quarter-turn alignment
    prior_step_deg: float = 3.0
    prior_min_coherence: float = 0.1  # below this in either image, the full turn is searched
    # x the metric stage's footprint scale (approximate: ~14 % off on synth_area_02)
    scales: tuple[float, ...] = (0.8, 0.9, 1.0, 1.1, 1.2)
    # a coarse search over these factors checks the footprint's scale
    scale_check_range: tuple[float, float] = (0.5, 2.0)
    scale_check_steps: int = 15  # factors in that range, evenly in log scale (0: no check)
    scale_check_gsd_m: float = 0.6  # its matching resolution ...
    scale_check_max_px: int = 200  # ... coarser where the render's ground would span more pixels than this
    heatmap_stride_px: int = 4  # satellite-pixel grid of dtm_heatmap.npy (coarser past max_heatmap_mb)
    max_heatmap_mb: int = 64  # dtm_heatmap.npy's size bound
    max_score_mb: int = 1024  # NCC score maps larger than this are reduced as they are computed
    peaks: int = 5  # reported besides the best, each at least a template radius apart
    prior: dict | None = None  # {lat, lon, radius_m}: search only there (default: the whole tile)
    network: NetworkSettings = field(default_factory=NetworkSettings)
    train: TrainSettings = field(default_factory=TrainSettings)
    seed: int = inherited(0, "seed")
    threads: int = runtime(2)
