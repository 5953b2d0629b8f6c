# wrivinder's scene registry: every scene a run can name, what it is and where its data lives.
# Validated against schemas/scenes.schema.yaml at start; config.yaml's scenes_file points here.
# The paper's Table 2 figures for its MC-Sat scenes are in reference/paper_table2.yaml.

# ---- MC-Sat scenes of the paper's Table 2 (data not shipped; put it under scenes_dir) ----
APL_Front_Door:
  {display_name: APL Front Door, dataset_type: Image Density, source: ULTRAA, satellite_source: NAIP, image_count: 100}
APL_Back_Door:
  {display_name: APL Back Door, dataset_type: Image Density, source: ULTRAA, satellite_source: NAIP, image_count: 100}
MUTC_A09:
  {display_name: MUTC A09, dataset_type: Reconstructed Area, source: ULTRAA, satellite_source: ESRI, image_count: 334}
MUTC_A10:
  {display_name: MUTC A10, dataset_type: Reconstructed Area, source: ULTRAA, satellite_source: ESRI, image_count: 271}
siteSTR0001:
  {display_name: siteSTR0001 (South America), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
   image_count: 2705}
siteSTR0003:
  {display_name: siteSTR0003 (South America), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
   image_count: 2645}
siteSTR0007:
  {display_name: siteSTR0007 (South America), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
   image_count: 2619}
siteSTR0008:
  {display_name: siteSTR0008 (South America), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
   image_count: 2652}
siteSTR0098:
  {display_name: siteSTR0098 (Univ. Philippines), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
   image_count: 2805}
AMES_Hall:
  {display_name: AMES Hall, dataset_type: Reconstructed Area, source: AMES, satellite_source: ESRI, image_count: 1605}
siteSTR0058:
  {display_name: siteSTR0058 (US), dataset_type: Reconstructed Area, source: VisymScenes, satellite_source: ESRI,
   image_count: 654}
siteSTR0059:
  {display_name: siteSTR0059 (US), dataset_type: Image Density, source: VisymScenes, satellite_source: ESRI,
   image_count: 85}
siteACC0003-finearts_Top_Right:
  {display_name: siteACC0003-finearts_Top_Right, dataset_type: Image Density, source: ACC-NVS, satellite_source: ESRI,
   image_count: 277}
siteACC0004-mill19_Right_Side:
  {display_name: siteACC0004-mill19_Right_Side, dataset_type: Image Density, source: ACC-NVS, satellite_source: ESRI,
   image_count: 732}
siteACC0153-rec-center_Front_Door:
  {display_name: siteACC0153-rec-center_Front_Door, dataset_type: Image Density, source: ACC-NVS, satellite_source: ESRI,
   image_count: 915}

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
