"""Rule scene_check: validate the scene folder -> results/{scene}/scene.json."""
from wrivinder.io import write_json
from wrivinder.logs import logging_to
from wrivinder.scene import validate_scene

with logging_to(snakemake.log[0]) as log:
    summary = validate_scene(snakemake.params.root, snakemake.params.min_images, need_satellite=False)
    log.info("scene %s: %d photos, satellite %s", snakemake.params.root, summary["images"],
             summary.get("crs", "absent"))
    write_json(snakemake.output[0], summary)
