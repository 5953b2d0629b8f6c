"""Rule metrics: sfm.json + sparse/ (+ cameras_gps.csv, models.json, ground truth) -> metrics.json."""
from wrivinder.logs import logging_to

with logging_to(snakemake.log[0]):
    from wrivinder.evaluation import run_metrics
    from wrivinder.typed_settings import build
    from wrivinder.world2model_settings import World2ModelSettings

    inp = snakemake.input
    run_metrics(snakemake.output[0], scene=snakemake.wildcards.scene, sfm_json=inp.sfm, sparse_dir=inp.sparse,
                scene_root=snakemake.params.root, cameras_gps=inp.get("cameras_gps"),
                ground_truth_csv=inp.get("ground_truth"), models_json=inp.get("models"),
                benchmark_dir=snakemake.params.benchmarks,
                world2model_settings=build(World2ModelSettings, snakemake.params.settings, "world2model"))
