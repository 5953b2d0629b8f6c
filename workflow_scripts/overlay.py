"""Rule overlay: satellite.tif + cameras_gps.csv + models.json (the largest model's placement)
(+ ground truth) -> overlay.png."""
from wrivinder.logs import logging_to

with logging_to(snakemake.log[0]):
    from wrivinder.overlay import run_overlay

    inp = snakemake.input
    run_overlay(inp.satellite, inp.cameras_gps, snakemake.output[0], geolocate_json=inp.placement,
                scene_root=snakemake.params.root, ground_truth_csv=inp.get("ground_truth"),
                title=snakemake.wildcards.scene)
