"""Settings of the geolocate stage (defaults; config.yaml's ``geolocate:`` overrides them)."""

from dataclasses import dataclass, field

from ..typed_settings import inherited


@dataclass(frozen=True)
class FineSettings:
    """Fine alignment of the zenith render on the satellite around the DTM placement."""

    backend: str = "dense"  # dense | ecc | features | learned | none
    fallback: str = "dense"  # what runs when backend: learned has no usable weights
    learned_weights: str | None = None  # local transformers keypoint-matching checkpoint (e.g. MatchAnything-ELoFTR)
    learned_min_score: float = 0.2  # learned backend: matches scoring lower are dropped
    margin_m: float = 8.0  # satellite patch = the placed render's outline grown by this
    max_shift_m: float = 4.0  # a refinement that moves the centre further is refused
    max_rotation_deg: float = 8.0  # ... or turns it more
    max_scale_change: float = 0.12  # ... or rescales it more (fraction)
    min_gain: float = 0.002  # the objective must rise by this to replace the DTM placement
    # The metric stage's scale as a Gaussian prior on log-scale (objective = score - penalty):
    # on an entrance-sized render the score drifts 5-10 % in scale, while the camera-height
    # scale was within 2.2 % on every synthetic scene. None: the score alone.
    scale_prior_sigma: float | None = 0.05  # trust in the footprint's scale (fraction)
    scale_prior_weight: float = 0.01  # score given up for a one-sigma scale change is half this
    alpha_threshold: float = 0.5  # a zenith pixel is covered above this alpha
    work_max_px: int = 320  # the render is shrunk to this size for alignment
    blur_sat_px: float = 0.75  # Gaussian blur of both images, in satellite pixels
    window_sat_px: float = 7.5  # local-NCC window, in satellite pixels
    chroma_weight: float = 0.7  # score = this x chroma NCC + the rest x local NCC
    chroma_adaptive: bool = True  # chroma_weight x the render's colour share (wrivinder.colour)
    coarse_step_frac: float = 0.33  # coarse search step, fraction of the window
    coarse_rotations: int = 5  # turns tried in the coarse search, evenly inside +-max_rotation_deg
    starts: int = 4  # best coarse candidates refined by Nelder-Mead
    sift_ratio: float = 0.8  # features backend: Lowe's ratio
    ransac_px: float = 3.0  # features backend: RANSAC threshold in satellite pixels
    min_matches: int = 8  # features backend: fewer RANSAC inliers is a failure


@dataclass(frozen=True)
class VerdictSettings:
    """How the placement search's candidates are verified and the result judged (verify.py)."""

    candidates_per_source: int = 3  # best peaks of each render refined by fine alignment
    agree_m: float = 5.0  # two placements closer than this (and agree_deg) are the same place
    agree_deg: float = 10.0
    margin_full: float = 0.1  # every render's lead at the place over its next distinct candidate that counts as clear
    prominence_full: float = 1.2  # a search score this many times the best elsewhere singles a place out
    edge_factor: float = 0.5  # confidence x this when the best wants a scale at the searched range's edge
    scale_dispute_ratio: float = 1.1  # ... or when the dtm's wide-scale check's best z is this much higher outside it
    min_confidence: float = 0.6  # below this the verdict is ambiguous (renders that disagree stay below)


@dataclass(frozen=True)
class MergeSettings:
    """How the geolocations of a scene's SfM models check each other (merge.py)."""

    # two models agree when the photos that link them are placed at most this far apart
    # (median): a photo in both, or a pair verified across them with link_min_inliers
    # (weaker pairs across models were look-alikes 44-64 m apart on a split V2)
    agree_m: float = 30.0
    link_min_inliers: int = 100
    min_confidence: float = inherited(VerdictSettings.min_confidence, "geolocate.verdict.min_confidence")


@dataclass(frozen=True)
class GeolocateSettings:
    fine: FineSettings = field(default_factory=FineSettings)
    verdict: VerdictSettings = field(default_factory=VerdictSettings)
    merge: MergeSettings = field(default_factory=MergeSettings)  # its own rule (geolocate.smk: merge)
    grid_step_px: float = 4.0  # zenith-pixel spacing of the ground correspondences
    max_correspondences: int = 4000  # per kind (ground grid, SfM points), thinned at random (seeded)
    use_sfm_points: bool = True  # add SfM ground-band points, via their nearest rendered splat
    nearest_splat_px: float = 2.0  # ... when that splat is closer than this (zenith px, in 3-D)
    ransac_max_error_m: float = 0.5  # inlier threshold of the model -> local similarity
    max_up_error_deg: float = 2.0  # the similarity must keep model up (zenith frame) as local up
    ground_altitude_m: float | None = None  # ellipsoidal altitude of the ground; None: alt left blank
    seed: int = inherited(0, "seed")
