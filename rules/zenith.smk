# Vertical, ground and the top-down view; then its metric scale and satellite footprint.


rule ortho:
    """The photos' own ground pixels on the ground plane, in the zenith frame (true orthophoto)."""
    input:
        sparse="results/{scene}/sparse",
        splat="results/{scene}/splat.ply",
        splat_report="results/{scene}/splat.json",
        zenith="results/{scene}/zenith.json",
        images=scene_photos,
    output:
        png="results/{scene}/zenith_ortho.png",
        report="results/{scene}/zenith_ortho.json",
    params:
        images_dir=scene_images,
        settings=wcfg.ortho_settings(config),
    conda:
        "../envs/wrivinder.yaml"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=15,
    log:
        stage_log("ortho"),
    benchmark:
        stage_benchmark("ortho")
    script:
        "../workflow_scripts/ortho.py"


rule zenith:
    input:
        sparse="results/{scene}/sparse",
        splat="results/{scene}/splat.ply",
        scene=lambda w: f"results/{scene_of(w.scene)}/scene.json",
        satellite=optional_satellite,
        images=segmentation_photos,
    output:
        png="results/{scene}/zenith.png",
        points_png="results/{scene}/zenith_points.png",
        report="results/{scene}/zenith.json",
    params:
        images_dir=scene_images,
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
        scene=lambda w: f"results/{scene_of(w.scene)}/scene.json",
        zenith_png="results/{scene}/zenith.png",
        satellite=optional_satellite,
        sparse=mono_depth_sparse,
        images=mono_depth_photos,
    output:
        "results/{scene}/footprint.json",
    params:
        images_dir=scene_images,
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
