$schema: "https://json-schema.org/draft/2020-12/schema"
description: wrivinder scene registry (scenes.yaml), scene name -> entry
type: object
propertyNames: {pattern: "^[A-Za-z0-9_.-]+$"}
additionalProperties:
  type: object
  additionalProperties: false
  properties:
    root: {type: string}
    display_name: {type: string}
    dataset_type: {type: string}
    source: {type: string}
    satellite_source: {type: string}
    image_count: {type: integer, minimum: 0}
    synthetic:
      allOf: [{$ref: "#/$defs/synthetic"}, {required: [kind, seed]}]
$defs:
  synthetic:
    type: object
    additionalProperties: false
    properties:
      kind: {enum: [image_density, reconstructed_area]}
      seed: {type: integer, minimum: 0}
      n_images: {type: integer, minimum: 2}
      image_size: {type: array, items: {type: integer, minimum: 32}, minItems: 2, maxItems: 2}
      focal_35mm: {type: number, exclusiveMinimum: 0}
      lat: {type: number, minimum: -84, maximum: 84}
      lon: {type: number, minimum: -180, maximum: 180}
      alt: {type: number}
      crs: {type: string}
      gsd_m: {type: number, minimum: 0.05, maximum: 5}
      tile_m: {type: number, minimum: 20}
      tile_offset_frac: {type: number, minimum: 0, maximum: 0.4}
      grid_rotation_deg: {type: number}
      ground_texel_m: {type: number, minimum: 0.01, maximum: 0.5}
      arc_radii: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      arc_spread_deg: {type: number, minimum: 0, maximum: 90}
      walk_inward_deg: {type: number, minimum: 0, maximum: 90}
      supersample: {type: integer, minimum: 1, maximum: 4}
      satellite_supersample: {type: integer, minimum: 1, maximum: 4}
