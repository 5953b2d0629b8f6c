"""Settings of the SfM stage (defaults; config.yaml's ``sfm:`` overrides them)."""

from dataclasses import dataclass

from ..typed_settings import inherited, runtime


@dataclass(frozen=True)
class SfmSettings:
    min_images: int = 3
    camera_model: str = "SIMPLE_RADIAL"
    max_image_size: int = 1024
    max_num_features: int = 8192
    # Affine-adapted SIFT: on V2 (eye-level photos pitched at the ground) photos with no verified
    # neighbour 13 -> 3; extraction and matching take 25-90 % longer (benchmarks/README.md).
    affine_shape: bool = True
    exhaustive_max_images: int = 160
    # From this many photos up to exhaustive_max_images, pairs are grown from a reduced-feature
    # pass instead of all matched (sfm/matching.py): on V2 matching 499 -> 208 s, 127 -> 126 photos.
    pair_graph_min_images: int = 100
    prepass_features: int = 1024
    # ... screened first on this many features (0: not screened); a pair goes on with this many
    # mutual matches there: on V2 the cheap pass 46 -> 14 + 16 s, every pair it verifies kept; on
    # our 100- and 160-photo scenes 3-6 s more, as most of their pairs pass (benchmarks/README.md,
    # session 24). 3 rather than 2: V2's SfM 9 s faster, the same 1,768 grown pairs; on
    # synth_density_03 the same graph (session 26).
    prepass_screen_features: int = 511
    prepass_screen_min_matches: int = 3
    graph_sequential_overlap: int = 4
    max_graph_rounds: int = 20
    # A photo proposes two-hop pairs among only this many of its verified partners, those with
    # the most inliers: on our 160-photo walk 6,625 -> 2,132 pairs, SfM 560 -> 334 s, World2Model
    # 0.040 -> 0.065 m (the long baselines go); V2 keeps its model (benchmarks/README.md, session 18).
    graph_max_partners: int = 12
    # ... and a two-hop pair is matched only where a keypoint of the photo between them is
    # matched in both its pairs, unless one photo has fewer than graph_chain_free_below partners:
    # on V2 2,280 -> 1,768 pairs, 6 of 769 verified pairs lost, none of 30 inliers or more
    # (benchmarks/README.md, session 23).
    graph_keypoint_chains: bool = True
    graph_chain_free_below: int = 3
    retrieval_k: int = 20
    vlad_words: int = 64
    sequential_overlap: int = 16
    mapper: str = "incremental"  # or "global" (pycolmap's GLOMAP)
    # COLMAP's defaults (16 deg, 0.95, 30) register 2 of 29 photos on a forward street walk
    # (Lund): its wide-baseline start pair triangulates too few points for the next poses.
    init_min_tri_angle: float = 4.0
    init_max_forward_motion: float = 1.0
    abs_pose_min_num_inliers: int = 15
    # Triangulate points seen by only two photos (COLMAP ignores them by default). Where most
    # ground is seen twice (V2), they are what the next photo registers against.
    two_view_tracks: bool = True
    # ... but not from this many photos on where every matched photo has this many verified
    # partners (sfm/reconstruct.py, keeps_two_view_tracks): there no pose needs them, and they
    # slow the mapping. On our four walks (160-300 photos) mapping CPU seconds 1.3-1.9x fewer,
    # World2Model 0.037-0.049 m instead of 0.040-0.071 m. Smaller scenes gain little and lose a
    # little (synth_density_04: 0.024 -> 0.025 m for 74 -> 67 s), so they keep them
    # (benchmarks/README.md, session 21).
    two_view_tracks_dropped_from_images: int = 100
    two_view_tracks_below_partners: int = 4
    # True: while the model grows, global bundle adjustment leaves out points that others already
    # constrain, and one full adjustment of every point follows at the end. Mapping on
    # synth_area_02 (160 photos) 134 -> 99 s, World2Model 0.041 -> 0.043 m; on V2 no faster. Off:
    # it moves synth_tiny's model enough to turn its right placement from placed to ambiguous
    # (benchmarks/README.md, session 16).
    ba_global_ignore_redundant_points: bool = False
    # The mapper starts no further model once the photos outside those it kept hold no group of
    # min_model_images linked by verified pairs (sfm/model_search.py): on V2 14 attempts of 3
    # photos each, all discarded, are not made; the same models (benchmarks/README.md, session 27).
    model_search_stops: bool = True
    # Photos the mapper left out, posed as leaves on the ground their registered neighbours see
    # (sfm/ground_resection.py): on V2 126 -> 139 of 150 photos, World2Model unchanged.
    ground_resection: bool = True
    ground_resection_rounds: int = 5
    # The photos still left out after that are extracted again with denser SIFT and matched with
    # the registered photos they matched best (sfm/left_out_features.py), then posed on the ground
    # again: on V2 139 -> 141 of 150 photos for 24 s (benchmarks/README.md, session 19).
    left_out_redetect: bool = True
    left_out_peak_threshold: float = 0.002
    left_out_max_num_features: int = 16384
    left_out_candidates: int = 8
    # The photos left out after that are matched on top-down views of the ground with their
    # registered neighbours (within this many photos in capture order, and the candidates above)
    # and posed on those neighbours' ground (sfm/top_down.py).
    top_down_views: bool = True
    top_down_neighbours: int = 8
    min_registered_fraction: float = 0.5
    # Models after the largest with at least this many photos are geolocated on their own. Each
    # costs a full splat, render and placement search (about 12 min on 2 cores, whatever its size).
    min_model_images: int = 10
    seed: int = inherited(0, "seed")
    threads: int = runtime(2)
