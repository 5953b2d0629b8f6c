# Vertical, ground and the top-down views: the splats' (zenith.png) and the photos' own ground (zenith_ortho.png).


rule ortho:
    """The photos' own ground pixels on the ground plane, in the zenith frame (true orthophoto)."""
    input:
        sparse=RUN.sparse,
        splat=RUN.splat_ply,
        splat_report=RUN.splat_json,
        zenith=RUN.zenith_json,
        images=scene_photos,
    output:
        png=RUN.ortho_png,
        report=RUN.ortho_json,
    params:
        images_dir=scene_images,
        settings=as_params(SETTINGS.ortho),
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
        sparse=RUN.sparse,
        splat=RUN.splat_ply,
        scene=lambda w: run_files(scene_of(w.scene)).scene_json,
        satellite=optional_satellite,
        images=segmentation_photos,
    output:
        png=RUN.zenith_png,
        points_png=RUN.zenith_points_png,
        report=RUN.zenith_json,
    params:
        images_dir=scene_images,
        settings=as_params(SETTINGS.zenith),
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

