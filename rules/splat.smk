# 3D Gaussian Splatting in the SfM frame: sparse/ + photos -> splat.ply, splat.json.


rule splat:
    input:
        sparse=RUN.sparse,
        images=scene_photos,
    output:
        ply=RUN.splat_ply,
        report=RUN.splat_json,
    params:
        images_dir=scene_images,
        settings=as_params(SETTINGS.splat),
    conda:
        "../envs/wrivinder.yaml"
    threads: 2
    resources:
        mem_mb=6000,
        runtime=60,
    log:
        stage_log("splat"),
    benchmark:
        stage_benchmark("splat")
    script:
        "../workflow_scripts/splat.py"
