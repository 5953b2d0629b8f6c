# Structure from motion: photos -> sparse COLMAP model of the largest component.


rule sfm:
    input:
        images=scene_images,
        checked="results/{scene}/scene.json",
    output:
        sparse=directory("results/{scene}/sparse"),
        report="results/{scene}/sfm.json",
    params:
        settings=wcfg.sfm_settings(config),
    conda:
        "../envs/wrivinder.yaml"
    threads: 2
    resources:
        mem_mb=8000,
        runtime=60,
    log:
        stage_log("sfm"),
    benchmark:
        stage_benchmark("sfm")
    script:
        "../workflow_scripts/sfm.py"
