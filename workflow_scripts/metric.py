"""Rule metric: zenith.json + scene.json (camera height) (+ satellite) (+ sparse/ and photos, backend
mono_depth only) -> footprint.json."""
from wrivinder.logs import logging_to
from wrivinder.metric.footprint import run_metric
from wrivinder.metric.settings import MetricSettings
from wrivinder.typed_settings import build

with logging_to(snakemake.log[0]):
    run_metric(snakemake.input.zenith, snakemake.input.zenith_png, snakemake.input.satellite or None,
               snakemake.output[0], build(MetricSettings, snakemake.params.settings, "metric"),
               sparse_dir=snakemake.input.sparse or None,
               images_dir=snakemake.params.images_dir if snakemake.input.images else None,
               scene_json=snakemake.input.scene)
