"""Rule dtm: zenith.png + zenith_ortho.png + footprint.json + satellite.tif -> dtm_heatmap.npy/.png, dtm.json."""
from wrivinder.config import dtm_settings_from
from wrivinder.dtm.stage import run_dtm
from wrivinder.logs import logging_to

with logging_to(snakemake.log[0]):
    settings = dtm_settings_from({**snakemake.params.settings, "threads": snakemake.threads})
    renders = {"splat": snakemake.input.zenith_png, "ortho": snakemake.input.ortho_png}
    run_dtm(renders, snakemake.input.footprint, snakemake.input.satellite, snakemake.output.heatmap,
            snakemake.output.picture, snakemake.output.report, settings)
