"""Rule dtm: zenith.png + footprint.json + satellite.tif -> dtm_heatmap.npy/.png, dtm.json."""
from wrivinder.config import dtm_settings_from
from wrivinder.dtm.stage import run_dtm
from wrivinder.logs import logging_to

with logging_to(snakemake.log[0]):
    settings = dtm_settings_from({**snakemake.params.settings, "threads": snakemake.threads})
    run_dtm(snakemake.input.zenith_png, snakemake.input.footprint, snakemake.input.satellite,
            snakemake.output.heatmap, snakemake.output.picture, snakemake.output.report, settings)
