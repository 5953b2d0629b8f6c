# wrivinder configuration: where scenes are, and the stage parameters a user may want to change.
# Every parameter and its default live in the stages' settings dataclasses (wrivinder/*/settings.py);
# the values here are those defaults (tests/test_settings.py keeps them in step). Override them in
# your own file (--configfile mine.yaml) or on the command line (--config seed=1). A misspelt key is
# an error, checked against schemas/config.schema.yaml and the dataclasses at start.

scenes_dir: data/scenes        # a scene not in the registry is looked for at <scenes_dir>/<name>
synthetic_dir: data/synthetic  # where the synthetic_scene rule writes registry scenes with `synthetic:`
scenes_file: scenes.yaml       # the scene registry (relative to the repository)
paper_figures: reference/paper_table2.yaml  # the paper's Table 2, beside ours in the results table
default_scene: synth_area_01  # what `make demo` runs: 200 photos walking round a block
seed: 0

sfm:
  min_images: 3                # fewer photos than this is an input error
  camera_model: SIMPLE_RADIAL
  max_image_size: 1024
  max_num_features: 8192
  affine_shape: true           # affine-adapted SIFT: slanted ground still matches across headings
  exhaustive_max_images: 160   # above this, VLAD retrieval (+ sequential) pairs
  pair_graph_min_images: 100   # from here to exhaustive_max_images: pairs grown from a cheap pass (sfm/matching.py)
  prepass_features: 1024       # ... on each photo's largest-scale features, plus capture-order neighbours
  prepass_screen_features: 511 # ... only the pairs with 3+ matches among the 511 largest (exact search, 3x cheaper)
  prepass_screen_min_matches: 3
  graph_sequential_overlap: 4
  max_graph_rounds: 20         # ... then two-hop neighbours of verified pairs, until none is new
  graph_max_partners: 12       # ... among each photo's 12 strongest partners (a dense walk has dozens)
  graph_keypoint_chains: true  # ... where a keypoint of the photo between them is matched in both pairs
  graph_chain_free_below: 3    # ... or where a photo has fewer than 3 verified partners yet
  retrieval_k: 20
  vlad_words: 64
  sequential_overlap: 16       # synth_area_02 forced to retrieval: 0.025 m in 4 of 4 runs; 8: 0.087 m (session 29)
  mapper: incremental          # or global (pycolmap's GLOMAP)
  init_min_tri_angle: 4.0      # COLMAP's 16 / 0.95 / 30 register 2 of 29 photos on a forward
  init_max_forward_motion: 1.0 # street walk (Lund): too few points from the start pair
  abs_pose_min_num_inliers: 15
  two_view_tracks: true        # triangulate ground seen by two photos only (COLMAP skips it) ...
  two_view_tracks_dropped_from_images: 100 # ... but not from 100 photos on where every matched photo
  two_view_tracks_below_partners: 4        # ... has at least 4 verified partners
  ba_global_ignore_redundant_points: false # true: growing BA without redundant points, all once at the end
  model_search_stops: true     # no new model once the photos left out hold no linked group of min_model_images
  ground_resection: true       # pose left-out photos as leaves on the ground their registered neighbours see
  ground_resection_rounds: 5   # ... a leaf can be the neighbour of a photo in the next round
  left_out_redetect: true      # the photos still left out: SIFT again, denser, matched and posed again
  left_out_peak_threshold: 0.002   # ... SIFT's contrast threshold for them (COLMAP's default 0.0067)
  left_out_max_num_features: 16384
  left_out_candidates: 8       # ... each matched with the registered photos it had most matches with
  top_down_views: true         # the photos left out after that: matched on top-down views of the ground ...
  top_down_neighbours: 8       # ... with the registered photos within 8 in capture order (and the candidates above)
  min_registered_fraction: 0.5 # fewer photos in geolocated models is an error, not a silent bad result
  min_model_images: 10         # smaller models than this are not geolocated (each costs a splat and a search)

splat:
  iterations: 2500             # about 9 min for 80 photos on 2 cores
  downscale: 4.0               # train at photo size / 4 (256x192 for 1024x768 photos)
  max_train_pixels: 50000      # ... at most (2000x1125 drone photos: 298x168, not 500x281)
  sh_degree: 3
  holdout_every: 8             # every 8th photo is held out for the PSNR/SSIM report
  lambda_dssim: 0.2
  lr_scale: 3.0                # reference 3DGS rates x3: the budget is 10x shorter
  densify:
    grad_threshold: 0.0002
    every: 50
    max_gaussians: 60000         # bounds time per step: 3000 steps at 256x192 in about 10 min on 2 cores

zenith:
  pixel_gsd_fraction: 0.5      # zenith pixel = half the satellite's ground sampling distance
  default_pixel_m: 0.1         # scenes without a satellite tile
  ground_band_frac: 0.35       # render splats within 0.35 x camera height of the ground plane
  frame_radius_heights: 20.0   # frame over ground points within 20 camera heights (eye level: 33 m) of a camera
  frame_cell_heights: 0.6      # its extent: plan cells of 0.6 camera heights (1 m) holding 3+ ground points
  segmentation:                # which SfM points are ground (README: Learned backends)
    backend: geometric         # geometric (plane below the cameras) | learned (needs weights; else geometric, logged)
    weights: null              # local transformers segmentation checkpoint folder; never downloaded
    downscale: 2.0             # photos read at 1/2 size before the model's own resizing
    ground_classes: null       # label names that are ground; null: the paper's (road, sidewalk, grass, ...)

ortho:                         # zenith_ortho.png: the photos' own ground pixels on the ground plane
  min_elevation_deg: 6.0       # views flatter than this over the ground are not used (eye level: ~16 m reach)
  depth_tolerance: 0.1         # hidden where splats or SfM points are 10 % nearer than the ground point ...
  depth_tolerance_heights: 0.25 # ... or 0.25 camera heights nearer (eye level: 0.4 m), whichever is less
  depth_downscale: 8.0         # the occlusion depth is rendered at photo size / 8
  photo_max_px: 1024
  block_px: 256
  min_views: 1
  splat_occlusion_min_psnr: 20.0 # splats trained worse than this (held-out dB) do not occlude: SfM points only

metric:
  backend: camera_height       # camera_height | known | mono_depth (needs depth_weights)
  camera_height_m: 1.65        # ground photos are taken 1.4-1.9 m up; scene.yaml's camera_height_m or
                               # the photos' DJI XMP RelativeAltitude come first
  height_tolerance: 0.25
  known_metres_per_unit: null  # with backend: known
  depth_weights: null          # backend mono_depth: local metric-depth transformers checkpoint folder
  depth_downscale: 2.0         # photos read at 1/2 size before the model's own resizing
  depth_inlier_threshold: 0.15 # a depth pair agrees with scale s when |d - s z| < 0.15 s z
  depth_ransac_iterations: 200 # per photo
  depth_min_pairs: 20          # photos seeing fewer SfM points are left out

world2model:
  ransac_max_error_m: 5.0      # inlier threshold of the SfM->ground-truth similarity

dtm:
  backend: ncc_auto            # ncc (chroma NCC) | ncc_intensity | ncc_gradient | ncc_all | ncc_auto (channels weighted by the render's colour) | dtm (learned)
  sources: [ortho, splat]      # renders searched: zenith_ortho.png (the photos' ground), zenith.png (the splats)
  work_gsd_m: 0.3              # both images resampled to this many metres per pixel
  rotations: 36                # angles over the full turn (10 degree steps)
  scales: [0.8, 0.9, 1.0, 1.1, 1.2]  # x the metric stage's footprint (its scale is approximate: ~14 % off on synth_area_02)
  scale_check_range: [0.5, 2.0]  # a coarse search over this wide range checks the footprint's scale (a wrong camera height)
  scale_check_steps: 15        # factors in it, evenly in log scale (0: no check)
  scale_check_gsd_m: 0.6       # the check's matching resolution ...
  scale_check_max_px: 200      # ... coarser where the render's ground would span more pixels (R1: 217 m at 1.1 m)
  heatmap_stride_px: 4         # satellite pixels per cell of dtm_heatmap.npy (coarser where it would pass max_heatmap_mb)
  max_heatmap_mb: 64
  max_score_mb: 1024           # larger NCC score volumes are reduced as computed: a 1 km tile at 0.3 m fits in 4 GB
  peaks: 5                     # next-best distinct placements reported beside the best
  prior: null                  # {lat: .., lon: .., radius_m: ..} searches only there
  network:                     # the Deep Template Matcher (backend: dtm)
    width: 0.5                 # ResNet-18 channel multiplier
    stages: 2                  # residual stages: feature stride 8
    embed_dim: 64
    weights: null              # local checkpoint; trained from random weights on the tile without
  train:
    steps: 100
    batch: 12
    lr: 0.002
    margin_frac: 0.25
    degrade: true

geolocate:
  grid_step_px: 4.0            # zenith-pixel spacing of the ground correspondences
  max_correspondences: 4000    # per kind (ground grid, SfM points), thinned at random (seed)
  use_sfm_points: true         # SfM ground-band points too, via their nearest rendered splat
  nearest_splat_px: 2.0        # ... within this many zenith pixels (3-D distance)
  ransac_max_error_m: 0.5      # inlier threshold of the model -> world similarity
  max_up_error_deg: 2.0        # the fit must keep the zenith vertical as local up
  ground_altitude_m: null      # the ground's ellipsoidal altitude (m): alt = height above ground + this; null: blank
  fine:
    backend: dense             # dense (score search) | ecc | features (SIFT) | learned | none
    fallback: dense            # runs when backend: learned is given no weights
    learned_weights: null      # local transformers keypoint matcher (e.g. MatchAnything-ELoFTR, LightGlue) folder
    learned_min_score: 0.2     # learned backend: weaker matches are dropped
    margin_m: 8.0              # satellite patch = placed render outline grown by this
    max_shift_m: 4.0           # a refinement moving the centre further is refused (DTM kept)
    max_rotation_deg: 8.0      # ... or turning it more
    max_scale_change: 0.12     # ... or rescaling it more
    min_gain: 0.002            # ... or not raising the objective by this much
    scale_prior_sigma: 0.05    # objective = score - prior on the scale: the footprint's scale, trusted to 5 %
    scale_prior_weight: 0.01   # (null sigma: the score alone; it drifts 5-10 % in scale on small renders)
    chroma_weight: 0.7         # score = 0.7 chroma NCC + 0.3 local NCC ...
    chroma_adaptive: true      # ... the 0.7 scaled by the render's colour (std of a*, b* / 8): grey scenes lean on local NCC
  verdict:                     # placed or ambiguous (README: How much to trust a result)
    candidates_per_source: 3   # best peaks of each render refined by fine alignment
    agree_m: 5.0               # the two renders' best placements closer than this (and agree_deg) agree
    agree_deg: 10.0
    margin_full: 0.1           # lead at the place over its next distinct candidate, in every render, that counts as clear
    prominence_full: 1.2       # ... and the search's score there this many times its best elsewhere
    edge_factor: 0.5           # confidence halved when the best wants a scale at the range's edge ...
    scale_dispute_ratio: 1.1   # ... or when the dtm's wide-scale check's best z-score is 10 % higher outside the range
    min_confidence: 0.6        # below this: ambiguous (two renders that disagree give 0)
  merge:                       # a scene's SfM models geolocated on their own check each other
    agree_m: 30.0              # models agree when the photos linking them are placed this close (median)
    link_min_inliers: 100      # a pair verified across models links them with this many inliers

