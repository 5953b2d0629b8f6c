"""Rule splat: sparse/ + photos -> results/{scene}/splat.ply and splat.json."""
from wrivinder.config import splat_settings_from
from wrivinder.logs import logging_to
from wrivinder.splat.train import train_splats

with logging_to(snakemake.log[0]):
    settings = splat_settings_from({**snakemake.params.settings, "threads": snakemake.threads})
    train_splats(snakemake.input.sparse, snakemake.params.images_dir, snakemake.output.ply, snakemake.output.report,
                 settings)
