# The placement search's candidates verified by fine alignment and judged (placed or ambiguous),
# the model -> world similarity and the cameras' GPS, per SfM model; then every model's cameras
# merged, each model's confidence checked against the others'.


rule geolocate:
    input:
        dtm="results/{scene}/dtm.json",
        zenith_png="results/{scene}/zenith.png",
        ortho_png="results/{scene}/zenith_ortho.png",
        zenith="results/{scene}/zenith.json",
        footprint="results/{scene}/footprint.json",
        sparse="results/{scene}/sparse",
        splat="results/{scene}/splat.ply",
        satellite=required_satellite,
    output:
        cameras="results/{scene}/cameras_model.csv",
        report="results/{scene}/geolocate.json",
        zenith_geo="results/{scene}/zenith_geo.tif",
    params:
        settings=as_params(SETTINGS.geolocate, without=("merge",)),
    conda:
        "../envs/wrivinder.yaml"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    log:
        stage_log("geolocate"),
    benchmark:
        stage_benchmark("geolocate")
    script:
        "../workflow_scripts/geolocate.py"


rule georeference:
    """The model and the splats in the local metric frame the geolocation found."""
    input:
        sparse="results/{scene}/sparse",
        splat="results/{scene}/splat.ply",
        geolocate="results/{scene}/geolocate.json",
    output:
        sparse=directory("results/{scene}/sparse_geo"),
        ply="results/{scene}/splat_geo.ply",
        report="results/{scene}/georeferenced.json",
    conda:
        "../envs/wrivinder.yaml"
    resources:
        mem_mb=2000,
        runtime=5,
    log:
        stage_log("georeference"),
    benchmark:
        stage_benchmark("georeference")
    script:
        "../workflow_scripts/georeference.py"


rule merge_models:
    input:
        sfm="results/{scene}/sfm.json",
        geolocate=lambda w: [f"{run}/geolocate.json" for run in geolocated_runs(w)],
        cameras=lambda w: [f"{run}/cameras_model.csv" for run in geolocated_runs(w)],
    output:
        cameras="results/{scene}/cameras_gps.csv",
        geojson="results/{scene}/cameras.geojson",
        report="results/{scene}/models.json",
    wildcard_constraints:
        scene=SCENE,
    params:
        settings=as_params(SETTINGS.geolocate.merge),
    conda:
        "../envs/wrivinder.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    log:
        stage_log("merge_models"),
    benchmark:
        stage_benchmark("merge_models")
    script:
        "../workflow_scripts/merge_models.py"
