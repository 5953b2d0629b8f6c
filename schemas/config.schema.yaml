$schema: "https://json-schema.org/draft/2020-12/schema"
description: wrivinder workflow configuration (config.yaml); the scene registry has its own (scenes.schema.yaml)
type: object
additionalProperties: false
required: [scenes_dir, synthetic_dir, scenes_file, paper_figures, default_scene, seed]
properties:
  scenes_dir: {type: string}
  synthetic_dir: {type: string}
  scenes_file: {type: string}
  paper_figures: {type: string}
  default_scene: {type: string}
  seed: {type: integer, minimum: 0}
  sfm:
    type: object
    additionalProperties: false
    properties:
      min_images: {type: integer, minimum: 2}
      camera_model: {enum: [SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV]}
      max_image_size: {type: integer, minimum: 64}
      max_num_features: {type: integer, minimum: 100}
      affine_shape: {type: boolean}
      exhaustive_max_images: {type: integer, minimum: 2}
      pair_graph_min_images: {type: integer, minimum: 2}
      prepass_features: {type: integer, minimum: 64}
      prepass_screen_features: {type: integer, minimum: 0}
      prepass_screen_min_matches: {type: integer, minimum: 1}
      graph_sequential_overlap: {type: integer, minimum: 0}
      max_graph_rounds: {type: integer, minimum: 1}
      graph_max_partners: {type: integer, minimum: 2}
      graph_keypoint_chains: {type: boolean}
      graph_chain_free_below: {type: integer, minimum: 0}
      retrieval_k: {type: integer, minimum: 1}
      vlad_words: {type: integer, minimum: 2}
      sequential_overlap: {type: integer, minimum: 0}
      mapper: {enum: [incremental, global]}
      init_min_tri_angle: {type: number, exclusiveMinimum: 0}
      init_max_forward_motion: {type: number, minimum: 0, maximum: 1}
      abs_pose_min_num_inliers: {type: integer, minimum: 6}
      two_view_tracks: {type: boolean}
      two_view_tracks_dropped_from_images: {type: integer, minimum: 0}
      two_view_tracks_below_partners: {type: integer, minimum: 0}
      ba_global_ignore_redundant_points: {type: boolean}
      model_search_stops: {type: boolean}
      ground_resection: {type: boolean}
      ground_resection_rounds: {type: integer, minimum: 1}
      left_out_redetect: {type: boolean}
      left_out_peak_threshold: {type: number, exclusiveMinimum: 0}
      left_out_max_num_features: {type: integer, minimum: 1}
      left_out_candidates: {type: integer, minimum: 0}
      top_down_views: {type: boolean}
      top_down_neighbours: {type: integer, minimum: 0}
      min_registered_fraction: {type: number, minimum: 0, maximum: 1}
      min_model_images: {type: integer, minimum: 3}
  splat:
    type: object
    additionalProperties: false
    properties:
      iterations: {type: integer, minimum: 1}
      downscale: {type: number, minimum: 1}
      max_train_pixels: {type: integer, minimum: 64}
      sh_degree: {type: integer, minimum: 0, maximum: 3}
      holdout_every: {type: integer, minimum: 0}
      lambda_dssim: {type: number, minimum: 0, maximum: 1}
      lr_means: {type: number, exclusiveMinimum: 0}
      lr_scale: {type: number, exclusiveMinimum: 0}
      lr_sh0: {type: number, exclusiveMinimum: 0}
      lr_opacity: {type: number, exclusiveMinimum: 0}
      lr_scales: {type: number, exclusiveMinimum: 0}
      lr_quats: {type: number, exclusiveMinimum: 0}
      lr_background: {type: number, exclusiveMinimum: 0}
      init_opacity: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      densify:
        type: object
        additionalProperties: false
        properties:
          start_frac: {type: number, minimum: 0, maximum: 1}
          stop_frac: {type: number, minimum: 0, maximum: 1}
          every: {type: integer, minimum: 1}
          reset_every_frac: {type: number, exclusiveMinimum: 0, maximum: 1}
          grad_threshold: {type: number, exclusiveMinimum: 0}
          dense_frac: {type: number, exclusiveMinimum: 0}
          prune_opacity: {type: number, minimum: 0, maximum: 1}
          prune_scale_frac: {type: number, exclusiveMinimum: 0}
          max_gaussians: {type: integer, minimum: 1}
  zenith:
    type: object
    additionalProperties: false
    properties:
      pixel_gsd_fraction: {type: number, exclusiveMinimum: 0, maximum: 2}
      default_pixel_m: {type: number, exclusiveMinimum: 0}
      ground_band_frac: {type: number, exclusiveMinimum: 0}
      max_pixels: {type: integer, minimum: 64}
      frame_radius_heights: {type: number, exclusiveMinimum: 0}
      frame_cell_heights: {type: number, exclusiveMinimum: 0}
      segmentation:
        type: object
        additionalProperties: false
        properties:
          backend: {enum: [geometric, learned]}
          weights: {type: [string, "null"]}
          downscale: {type: number, minimum: 1}
          ground_classes: {type: [array, "null"], minItems: 1, items: {type: string}}
  ortho:
    type: object
    additionalProperties: false
    properties:
      min_elevation_deg: {type: number, exclusiveMinimum: 0, maximum: 90}
      depth_tolerance: {type: number, minimum: 0, maximum: 1}
      depth_tolerance_heights: {type: number, minimum: 0}
      depth_downscale: {type: number, minimum: 1}
      photo_max_px: {type: integer, minimum: 64}
      block_px: {type: integer, minimum: 16}
      min_views: {type: integer, minimum: 1}
      splat_occlusion_min_psnr: {type: number}
  metric:
    type: object
    additionalProperties: false
    properties:
      backend: {enum: [camera_height, known, mono_depth]}
      camera_height_m: {type: number, exclusiveMinimum: 0}
      height_tolerance: {type: number, exclusiveMinimum: 0}
      known_metres_per_unit: {type: [number, "null"], exclusiveMinimum: 0}
      depth_weights: {type: [string, "null"]}
      depth_downscale: {type: number, minimum: 1}
      depth_inlier_threshold: {type: number, exclusiveMinimum: 0, maximum: 1}
      depth_ransac_iterations: {type: integer, minimum: 1}
      depth_min_pairs: {type: integer, minimum: 1}
  world2model:
    type: object
    additionalProperties: false
    properties:
      ransac_max_error_m: {type: number, exclusiveMinimum: 0}
  dtm:
    type: object
    additionalProperties: false
    properties:
      backend: {enum: [ncc, ncc_intensity, ncc_gradient, ncc_all, ncc_auto, dtm]}
      sources: {type: array, minItems: 1, uniqueItems: true, items: {enum: [ortho, splat]}}
      work_gsd_m: {type: number, exclusiveMinimum: 0}
      rotations: {type: integer, minimum: 1}
      rotation_prior: {enum: [none, manhattan]}
      prior_half_width_deg: {type: number, minimum: 0}
      prior_step_deg: {type: number, exclusiveMinimum: 0}
      prior_min_coherence: {type: number, minimum: 0, maximum: 1}
      scales: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0}}
      scale_check_range: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0}}
      scale_check_steps: {type: integer, minimum: 0}
      scale_check_gsd_m: {type: number, exclusiveMinimum: 0}
      scale_check_max_px: {type: integer, minimum: 16}
      heatmap_stride_px: {type: integer, minimum: 1}
      max_heatmap_mb: {type: integer, minimum: 1}
      max_score_mb: {type: integer, minimum: 1}
      peaks: {type: integer, minimum: 0}
      prior:
        type: ["null", object]
        additionalProperties: false
        required: [lat, lon, radius_m]
        properties:
          lat: {type: number, minimum: -90, maximum: 90}
          lon: {type: number, minimum: -180, maximum: 180}
          radius_m: {type: number, exclusiveMinimum: 0}
      network:
        type: object
        additionalProperties: false
        properties:
          width: {type: number, exclusiveMinimum: 0}
          stages: {type: integer, minimum: 1, maximum: 4}
          embed_dim: {type: integer, minimum: 1}
          weights: {type: ["null", string]}
      train:
        type: object
        additionalProperties: false
        properties:
          steps: {type: integer, minimum: 0}
          batch: {type: integer, minimum: 1}
          lr: {type: number, exclusiveMinimum: 0}
          margin_frac: {type: number, exclusiveMinimum: 0}
          rotation_jitter_deg: {type: ["null", number], minimum: 0}
          scale_jitter: {type: ["null", number], minimum: 0}
          degrade: {type: boolean}
  geolocate:
    type: object
    additionalProperties: false
    properties:
      grid_step_px: {type: number, minimum: 1}
      max_correspondences: {type: integer, minimum: 3}
      use_sfm_points: {type: boolean}
      nearest_splat_px: {type: number, exclusiveMinimum: 0}
      ransac_max_error_m: {type: number, exclusiveMinimum: 0}
      max_up_error_deg: {type: number, exclusiveMinimum: 0, maximum: 90}
      ground_altitude_m: {type: [number, "null"]}
      fine:
        type: object
        additionalProperties: false
        properties:
          backend: {enum: [dense, ecc, features, learned, none]}
          fallback: {enum: [dense, ecc, features, none]}
          learned_weights: {type: ["null", string]}
          learned_min_score: {type: number, minimum: 0, maximum: 1}
          margin_m: {type: number, minimum: 0}
          max_shift_m: {type: number, exclusiveMinimum: 0}
          max_rotation_deg: {type: number, exclusiveMinimum: 0}
          max_scale_change: {type: number, exclusiveMinimum: 0, maximum: 1}
          min_gain: {type: number}
          scale_prior_sigma: {type: ["null", number], exclusiveMinimum: 0}
          scale_prior_weight: {type: number, minimum: 0}
          alpha_threshold: {type: number, minimum: 0, maximum: 1}
          work_max_px: {type: integer, minimum: 32}
          blur_sat_px: {type: number, minimum: 0}
          window_sat_px: {type: number, exclusiveMinimum: 0}
          chroma_weight: {type: number, minimum: 0, maximum: 1}
          chroma_adaptive: {type: boolean}
          coarse_step_frac: {type: number, exclusiveMinimum: 0}
          coarse_rotations: {type: integer, minimum: 1}
          starts: {type: integer, minimum: 1}
          sift_ratio: {type: number, exclusiveMinimum: 0, maximum: 1}
          ransac_px: {type: number, exclusiveMinimum: 0}
          min_matches: {type: integer, minimum: 2}
      verdict:
        type: object
        additionalProperties: false
        properties:
          candidates_per_source: {type: integer, minimum: 1}
          agree_m: {type: number, exclusiveMinimum: 0}
          agree_deg: {type: number, exclusiveMinimum: 0}
          margin_full: {type: number, exclusiveMinimum: 0}
          prominence_full: {type: number, exclusiveMinimum: 1}
          edge_factor: {type: number, minimum: 0, maximum: 1}
          scale_dispute_ratio: {type: number, minimum: 1}
          min_confidence: {type: number, minimum: 0, maximum: 1}
      merge:
        type: object
        additionalProperties: false
        properties:
          agree_m: {type: number, exclusiveMinimum: 0}
          link_min_inliers: {type: integer, minimum: 1}
