"""Rule sfm: photos -> results/{scene}/sparse/ (largest model), submodels/<k>/ and sfm.json."""
from wrivinder.logs import logging_to
from wrivinder.sfm.reconstruct import run_sfm
from wrivinder.sfm.settings import SfmSettings
from wrivinder.typed_settings import build

with logging_to(snakemake.log[0]):
    settings = build(SfmSettings, {**snakemake.params.settings, "threads": snakemake.threads}, "sfm")
    run_sfm(snakemake.params.images_dir, snakemake.output.sparse, snakemake.output.report, settings,
            snakemake.output.submodels)
