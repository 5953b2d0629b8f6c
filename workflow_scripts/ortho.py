"""Rule ortho: sparse/ + splat.ply/.json + zenith.json + photos -> zenith_ortho.png, zenith_ortho.json."""
from wrivinder.logs import logging_to
from wrivinder.typed_settings import build
from wrivinder.zenith.ortho import run_ortho
from wrivinder.zenith.settings import OrthoSettings

with logging_to(snakemake.log[0]):
    run_ortho(snakemake.input.sparse, snakemake.params.images_dir, snakemake.input.splat, snakemake.input.splat_report,
              snakemake.input.zenith, snakemake.output.png, snakemake.output.report,
              build(OrthoSettings, snakemake.params.settings, "ortho"))
