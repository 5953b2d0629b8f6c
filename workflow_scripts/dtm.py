"""Rule dtm: zenith.png + zenith_ortho.png + footprint.json + satellite.tif -> dtm_heatmap.npy/.png, dtm.json."""
from wrivinder.dtm.settings import DtmSettings
from wrivinder.dtm.stage import run_dtm
from wrivinder.logs import logging_to
from wrivinder.typed_settings import build

with logging_to(snakemake.log[0]):
    settings = build(DtmSettings, {**snakemake.params.settings, "threads": snakemake.threads}, "dtm")
    renders = {"splat": snakemake.input.zenith_png, "ortho": snakemake.input.ortho_png}
    run_dtm(renders, snakemake.input.footprint, snakemake.input.satellite, snakemake.output.heatmap,
            snakemake.output.picture, snakemake.output.report, settings)
