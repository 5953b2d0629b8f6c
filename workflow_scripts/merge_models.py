"""Rule merge_models: sfm.json + every geolocated model's geolocate.json and cameras_model.csv
-> cameras_gps.csv, cameras.geojson, models.json."""
from wrivinder.geolocate.merge import merge_models
from wrivinder.geolocate.settings import MergeSettings
from wrivinder.logs import logging_to
from wrivinder.typed_settings import build

with logging_to(snakemake.log[0]):
    merge_models(snakemake.input.sfm, snakemake.input.geolocate, snakemake.input.cameras, snakemake.output.cameras,
                 snakemake.output.geojson, snakemake.output.report,
                 build(MergeSettings, snakemake.params.settings, "geolocate.merge"))
