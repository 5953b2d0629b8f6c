# Vertical, ground and the top-down views: the splats' (zenith.png) and the photos' own ground (zenith_ortho.png).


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

