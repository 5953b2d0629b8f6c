# The zenith render's metric scale and its footprint in satellite pixels.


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
        settings=as_params(SETTINGS.metric),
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
