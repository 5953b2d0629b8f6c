# wrivinder configuration: the scene registry and every stage parameter (CPU defaults).
# Validated against schemas/config.schema.yaml at start: a misspelt key is an error.

scenes_dir: data/scenes        # a scene not in the registry is looked for at <scenes_dir>/<name>
synthetic_dir: data/synthetic  # where the synthetic_scene rule writes registry scenes with `synthetic:`
default_scene: synth_area_01  # what `make demo` runs: 200 photos walking round a block
seed: 0

synthetic_defaults:
  n_images: 80
  image_size: [1024, 768]
  focal_35mm: 28.0
  ground_texel_m: 0.05
  tile_m: 160.0
  tile_offset_frac: 0.2
  supersample: 1
  satellite_supersample: 2

sfm:
  min_images: 3                # fewer photos than this is an input error
  camera_model: SIMPLE_RADIAL
  max_image_size: 1024
  max_num_features: 8192
  affine_shape: true           # affine-adapted SIFT: slanted ground still matches across headings
  exhaustive_max_images: 160   # above this, VLAD retrieval (+ sequential) pairs
  pair_graph_min_images: 100   # from here to exhaustive_max_images: pairs grown from a cheap pass (sfm/matching.py)
  prepass_features: 1024       # ... on each photo's largest-scale features, plus capture-order neighbours
  graph_sequential_overlap: 4
  max_graph_rounds: 20         # ... then two-hop neighbours of verified pairs, until none is new
  retrieval_k: 20
  vlad_words: 64
  sequential_overlap: 16       # 8 bent synth_area_02 (forced to retrieval) in 4 of 4 mapping runs; 16: 0 of 4
  mapper: incremental          # or global (pycolmap's GLOMAP)
  init_min_tri_angle: 4.0      # COLMAP's 16 / 0.95 / 30 register 2 of 29 photos on a forward
  init_max_forward_motion: 1.0 # street walk (Lund): too few points from the start pair
  abs_pose_min_num_inliers: 15
  two_view_tracks: true        # triangulate ground seen by two photos only (COLMAP skips it)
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

scenes:
  # ---- MC-Sat scenes of the paper's Table 2 (data not shipped; put it under scenes_dir) ----
  APL_Front_Door:
    {display_name: APL Front Door, dataset_type: Image Density, source: ULTRAA, satellite_source: NAIP, image_count: 100,
     paper: {run_time_min: 228, world2model_m: 0.96, p67_m: 1.86, mean_m: 1.96, centroid_m: 0.86}}
  APL_Back_Door:
    {display_name: APL Back Door, dataset_type: Image Density, source: ULTRAA, satellite_source: NAIP, image_count: 100,
     paper: {run_time_min: 296, world2model_m: 1.13, p67_m: 2.56, mean_m: 2.82, centroid_m: 0.76}}
  MUTC_A09:
    {display_name: MUTC A09, dataset_type: Reconstructed Area, source: ULTRAA, satellite_source: ESRI, image_count: 334,
     paper: {run_time_min: 484, world2model_m: 3.36, p67_m: 18.33, mean_m: 18.86, centroid_m: 17.34}}
  MUTC_A10:
    {display_name: MUTC A10, dataset_type: Reconstructed Area, source: ULTRAA, satellite_source: ESRI, image_count: 271,
     paper: {run_time_min: 522, world2model_m: 15.76, p67_m: 17.59, mean_m: 17.82, centroid_m: 16.96}}
  siteSTR0001:
    {display_name: siteSTR0001 (South America), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
     image_count: 2705, paper: {run_time_min: 1560, world2model_m: .nan, p67_m: 56.88, mean_m: 57.22, centroid_m: 43.82}}
  siteSTR0003:
    {display_name: siteSTR0003 (South America), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
     image_count: 2645, paper: {run_time_min: 2170, world2model_m: .nan, p67_m: 15.22, mean_m: 17.67, centroid_m: 11.56}}
  siteSTR0007:
    {display_name: siteSTR0007 (South America), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
     image_count: 2619, paper: {run_time_min: 1485, world2model_m: 16.59, p67_m: 32.96, mean_m: 33.12, centroid_m: 24.18}}
  siteSTR0008:
    {display_name: siteSTR0008 (South America), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
     image_count: 2652, paper: {run_time_min: 1805, world2model_m: .nan, p67_m: 73.58, mean_m: 86.44, centroid_m: 72.39}}
  siteSTR0098:
    {display_name: siteSTR0098 (Univ. Philippines), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
     image_count: 2805, paper: {run_time_min: 1950, world2model_m: .nan, p67_m: 16.55, mean_m: 18.32, centroid_m: 6.24}}
  AMES_Hall:
    {display_name: AMES Hall, dataset_type: Reconstructed Area, source: AMES, satellite_source: ESRI, image_count: 1605,
     paper: {run_time_min: 1055, world2model_m: 3.52, p67_m: 56.84, mean_m: 59.17, centroid_m: 55.42}}
  siteSTR0058:
    {display_name: siteSTR0058 (US), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
     image_count: 654, paper: {run_time_min: 885, world2model_m: 3.22, p67_m: 11.23, mean_m: 11.88, centroid_m: 10.55}}
  siteSTR0059:
    {display_name: siteSTR0059 (US), dataset_type: Image Density, source: VisymScenes, satellite_source: ESRI,
     image_count: 85, paper: {run_time_min: 272, world2model_m: 0.86, p67_m: 32.55, mean_m: 32.13, centroid_m: 31.86}}
  siteACC0003-finearts_Top_Right:
    {display_name: siteACC0003-finearts_Top_Right, dataset_type: Image Density, source: ACC-NVS, satellite_source: ESRI,
     image_count: 277, paper: {run_time_min: 425, world2model_m: 4.66, p67_m: 2.86, mean_m: 3.02, centroid_m: 2.16}}
  siteACC0004-mill19_Right_Side:
    {display_name: siteACC0004-mill19_Right_Side, dataset_type: Image Density, source: ACC-NVS, satellite_source: ESRI,
     image_count: 732, paper: {run_time_min: 650, world2model_m: 1.16, p67_m: 62.53, mean_m: 64.86, centroid_m: 44.9}}
  siteACC0153-rec-center_Front_Door:
    {display_name: siteACC0153-rec-center_Front_Door, dataset_type: Image Density, source: ACC-NVS, satellite_source: ESRI,
     image_count: 915, paper: {run_time_min: 745, world2model_m: 1.24, p67_m: 56.22, mean_m: 59.15, centroid_m: 51.33}}

  # ---- synthetic MC-Sat-style scenes, rendered by the synthetic_scene rule ----
  synth_density_01:
    dataset_type: Image Density
    source: synthetic
    satellite_source: synthetic ESRI-like (EPSG:3857)
    synthetic: {kind: image_density, seed: 1, crs: "EPSG:3857", gsd_m: 0.3, grid_rotation_deg: 20.0, n_images: 80,
                lat: 39.1615, lon: -76.8975, alt: 60.0}
  synth_density_02:
    dataset_type: Image Density
    source: synthetic
    satellite_source: synthetic NAIP-like (UTM)
    synthetic: {kind: image_density, seed: 2, crs: UTM, gsd_m: 0.6, grid_rotation_deg: -35.0, n_images: 70,
                lat: 39.0442, lon: -85.6311, alt: 230.0}
  synth_density_03:
    dataset_type: Image Density
    source: synthetic
    satellite_source: synthetic ESRI-like (EPSG:3857)
    synthetic: {kind: image_density, seed: 3, crs: "EPSG:3857", gsd_m: 0.45, grid_rotation_deg: 62.0, n_images: 100,
                lat: -12.0464, lon: -77.0428, alt: 150.0}
  synth_density_04:
    dataset_type: Image Density
    source: synthetic
    satellite_source: synthetic NAIP-like (UTM)
    synthetic: {kind: image_density, seed: 4, crs: UTM, gsd_m: 0.5, grid_rotation_deg: 5.0, n_images: 60,
                lat: 30.2849, lon: -97.7341, alt: 160.0}
  synth_density_05:
    dataset_type: Image Density
    source: synthetic
    satellite_source: synthetic ESRI-like (EPSG:3857)
    synthetic: {kind: image_density, seed: 5, crs: "EPSG:3857", gsd_m: 0.3, grid_rotation_deg: -12.0, n_images: 64,
                lat: 51.5246, lon: -0.1340, alt: 30.0}
  synth_density_06:
    dataset_type: Image Density
    source: synthetic
    satellite_source: synthetic NAIP-like (UTM)
    synthetic: {kind: image_density, seed: 6, crs: UTM, gsd_m: 0.6, grid_rotation_deg: 48.0, n_images: 70,
                lat: 39.7392, lon: -104.9903, alt: 1600.0}
  synth_density_07:
    dataset_type: Image Density
    source: synthetic
    satellite_source: synthetic NAIP-like (UTM)
    synthetic: {kind: image_density, seed: 8, crs: UTM, gsd_m: 0.4, grid_rotation_deg: -70.0, n_images: 60,
                lat: -33.8688, lon: 151.2093, alt: 20.0}
  synth_area_01:
    dataset_type: Reconstructed Area
    source: synthetic
    satellite_source: synthetic ESRI-like (EPSG:3857)
    synthetic: {kind: reconstructed_area, seed: 11, crs: "EPSG:3857", gsd_m: 0.3, grid_rotation_deg: 15.0, n_images: 200,
                tile_m: 240.0, ground_texel_m: 0.06, lat: 39.0505, lon: -85.6280, alt: 235.0}
  synth_area_02:
    dataset_type: Reconstructed Area
    source: synthetic
    satellite_source: synthetic NAIP-like (UTM)
    synthetic: {kind: reconstructed_area, seed: 12, crs: UTM, gsd_m: 0.6, grid_rotation_deg: -50.0, n_images: 160,
                tile_m: 240.0, ground_texel_m: 0.06, lat: 40.4433, lon: -79.9436, alt: 280.0}
  synth_area_03:
    dataset_type: Reconstructed Area
    source: synthetic
    satellite_source: synthetic ESRI-like (EPSG:3857)
    synthetic: {kind: reconstructed_area, seed: 13, crs: "EPSG:3857", gsd_m: 0.5, grid_rotation_deg: 40.0, n_images: 240,
                tile_m: 260.0, ground_texel_m: 0.06, lat: 14.6538, lon: 121.0685, alt: 70.0}
  synth_area_04:
    dataset_type: Reconstructed Area
    source: synthetic
    satellite_source: synthetic NAIP-like (UTM)
    synthetic: {kind: reconstructed_area, seed: 14, crs: UTM, gsd_m: 0.4, grid_rotation_deg: 75.0, n_images: 300,
                tile_m: 260.0, ground_texel_m: 0.06, lat: 42.0267, lon: -93.6465, alt: 290.0}
  synth_tiny:  # for the tests: few small photos, a small tile
    dataset_type: Image Density
    source: synthetic
    satellite_source: synthetic (UTM)
    synthetic: {kind: image_density, seed: 7, crs: UTM, gsd_m: 0.5, grid_rotation_deg: 30.0, n_images: 12,
                image_size: [400, 300], arc_radii: [8.0], arc_spread_deg: 40.0, tile_m: 60.0, tile_offset_frac: 0.15,
                lat: 47.3769, lon: 8.5417, alt: 410.0, satellite_supersample: 1}

  # ---- real photos with EXIF GPS, no satellite tile (SfM and World2Model only) ----
  V1:  # independent generator (validation): exact truth; not shipped, present beside a checkout with ../shared
    {root: ../shared/data/validation/V1, display_name: V1 (validation), dataset_type: Image Density,
     source: independent synthetic generator, satellite_source: "synthetic ESRI-like (EPSG:3857, 0.3 m)",
     image_count: 70}
  V2:
    {root: ../shared/data/validation/V2, display_name: V2 (validation), dataset_type: Reconstructed Area,
     source: independent synthetic generator, satellite_source: "synthetic NAIP-like (UTM 33N, 0.5 m)",
     image_count: 150}
  R1:  # real drone photos (about 50 m up) and a real orthophoto; camera_height_m in its scene.yaml
    {root: ../shared/data/real/R1, display_name: "R1 (real, drone)", dataset_type: Image Density,
     source: "public-domain DJI Mavic Air 2 photos, Chía, Colombia",
     satellite_source: "orthophoto of the same flight (EPSG:32618, 0.3 m, RGBA)", image_count: 31}
  lund:
    {root: ../shared/data/lund, display_name: Lund street (OpenSfM sample), dataset_type: Street walk,
     source: OpenSfM sample data, satellite_source: none, image_count: 29}
