# The zenith render's metric scale and its footprint in satellite pixels.


rule metric:
    input:
        zenith=RUN.zenith_json,
        scene=lambda w: run_files(scene_of(w.scene)).scene_json,
        zenith_png=RUN.zenith_png,
        satellite=optional_satellite,
        sparse=mono_depth_sparse,
        images=mono_depth_photos,
    output:
        RUN.footprint_json,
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
