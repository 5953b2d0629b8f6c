"""Rule zenith: sparse/ + splat.ply + scene.json (camera height) (+ satellite for the pixel size)
(+ photos, learned segmentation only) -> zenith.png, zenith_points.png, zenith.json."""
from wrivinder.logs import logging_to
from wrivinder.typed_settings import build
from wrivinder.zenith.settings import ZenithSettings
from wrivinder.zenith.stage import run_zenith

with logging_to(snakemake.log[0]):
    run_zenith(snakemake.input.sparse, snakemake.input.splat, snakemake.input.satellite or None,
               snakemake.output.png, snakemake.output.points_png, snakemake.output.report,
               build(ZenithSettings, snakemake.params.settings, "zenith"),
               images_dir=snakemake.params.images_dir if snakemake.input.images else None,
               scene_json=snakemake.input.scene)
