"""Rule geolocate: dtm.json + zenith renders + zenith.json + footprint + sparse/ + splat.ply + satellite
-> cameras_model.csv, geolocate.json, zenith_geo.tif (one SfM model's)."""

from wrivinder.geolocate.settings import GeolocateSettings
from wrivinder.geolocate.stage import run_geolocate
from wrivinder.logs import logging_to
from wrivinder.typed_settings import build

with logging_to(snakemake.log[0]):
    renders = {"splat": snakemake.input.zenith_png, "ortho": snakemake.input.ortho_png}
    run_geolocate(snakemake.input.dtm, renders, snakemake.input.zenith, snakemake.input.footprint,
                  snakemake.input.sparse, snakemake.input.splat, snakemake.input.satellite, snakemake.output.cameras,
                  snakemake.output.report, build(GeolocateSettings, snakemake.params.settings, "geolocate"),
                  zenith_geo_tif=snakemake.output.zenith_geo)
