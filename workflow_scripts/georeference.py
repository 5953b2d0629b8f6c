"""Rule georeference: sparse/ + splat.ply + geolocate.json -> sparse_geo/, splat_geo.ply, georeferenced.json."""
from wrivinder.geolocate.georeference import run_georeference
from wrivinder.logs import logging_to

with logging_to(snakemake.log[0]):
    run_georeference(snakemake.input.sparse, snakemake.input.splat, snakemake.input.geolocate,
                     snakemake.output.sparse, snakemake.output.ply, snakemake.output.report)
