"""Rule splat: sparse/ + photos -> results/{scene}/splat.ply and splat.json."""
from wrivinder.logs import logging_to
from wrivinder.splat.settings import SplatSettings
from wrivinder.splat.train import train_splats
from wrivinder.typed_settings import build

with logging_to(snakemake.log[0]):
    settings = build(SplatSettings, {**snakemake.params.settings, "threads": snakemake.threads}, "splat")
    train_splats(snakemake.input.sparse, snakemake.params.images_dir, snakemake.output.ply, snakemake.output.report,
                 settings)
