# The placement search's candidates verified by fine alignment and judged (placed or ambiguous),
# the model -> world similarity and the cameras' GPS, per SfM model; then every model's cameras
# merged, each model's confidence checked against the others'.


rule geolocate:
    input:
        dtm=RUN.dtm_json,
        zenith_png=RUN.zenith_png,
        ortho_png=RUN.ortho_png,
        zenith=RUN.zenith_json,
        footprint=RUN.footprint_json,
        sparse=RUN.sparse,
        splat=RUN.splat_ply,
        satellite=required_satellite,
    output:
        cameras=RUN.cameras_model_csv,
        report=RUN.geolocate_json,
        zenith_geo=RUN.zenith_geo_tif,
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
        sparse=RUN.sparse,
        splat=RUN.splat_ply,
        geolocate=RUN.geolocate_json,
    output:
        sparse=directory(RUN.sparse_geo),
        ply=RUN.splat_geo_ply,
        report=RUN.georeferenced_json,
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
        sfm=RUN.sfm_json,
        geolocate=lambda w: [f"{run}/geolocate.json" for run in geolocated_runs(w)],
        cameras=lambda w: [f"{run}/cameras_model.csv" for run in geolocated_runs(w)],
    output:
        cameras=RUN.cameras_gps_csv,
        geojson=RUN.cameras_geojson,
        report=RUN.models_json,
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
