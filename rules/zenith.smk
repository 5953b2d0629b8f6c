# Vertical, ground and the top-down view; then its metric scale and satellite footprint.


def optional_satellite(wildcards):
    return scene_files(wildcards).get("satellite", [])


# The learned backends' extra inputs exist only when config selects them (with local
# weights): otherwise these are empty and the default rules' inputs are as they always were.
def segmentation_photos(wildcards):
    return scene_images(wildcards) if wcfg.segmentation_needs_photos(config) else []


rule ortho:
    """The photos' own ground pixels on the ground plane, in the zenith frame (true orthophoto)."""
    input:
        sparse="results/{scene}/sparse",
        splat="results/{scene}/splat.ply",
        splat_report="results/{scene}/splat.json",
        zenith="results/{scene}/zenith.json",
        images=scene_images,
    output:
        png="results/{scene}/zenith_ortho.png",
        report="results/{scene}/zenith_ortho.json",
    params:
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


def mono_depth_sparse(wildcards):
    return f"results/{wildcards.scene}/sparse" if wcfg.mono_depth_enabled(config) else []


def mono_depth_photos(wildcards):
    return scene_images(wildcards) if wcfg.mono_depth_enabled(config) else []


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
