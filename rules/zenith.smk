# Vertical, ground and the top-down view; then its metric scale and satellite footprint.


def optional_satellite(wildcards):
    return scene_files(wildcards).get("satellite", [])


rule zenith:
    input:
        sparse="results/{scene}/sparse",
        splat="results/{scene}/splat.ply",
        satellite=optional_satellite,
    output:
        png="results/{scene}/zenith.png",
        points_png="results/{scene}/zenith_points.png",
        report="results/{scene}/zenith.json",
    params:
        settings=wcfg.zenith_settings(config),
    conda:
        "../envs/wrivinder.yaml"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=10,
    log:
        stage_log("zenith"),
    benchmark:
        stage_benchmark("zenith")
    script:
        "../workflow_scripts/zenith.py"


rule metric:
    input:
        zenith="results/{scene}/zenith.json",
        zenith_png="results/{scene}/zenith.png",
        satellite=optional_satellite,
    output:
        "results/{scene}/footprint.json",
    params:
        settings=wcfg.metric_settings(config),
    conda:
        "../envs/wrivinder.yaml"
    resources:
        mem_mb=2000,
        runtime=5,
    log:
        stage_log("metric"),
    benchmark:
        stage_benchmark("metric")
    script:
        "../workflow_scripts/metric.py"
