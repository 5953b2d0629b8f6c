# The placement search's candidates verified by fine alignment and judged (placed or ambiguous),
# the model -> world similarity, and the cameras' GPS.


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
        cameras="results/{scene}/cameras_gps.csv",
        geojson="results/{scene}/cameras.geojson",
        report="results/{scene}/geolocate.json",
    params:
        settings=wcfg.geolocate_settings(config),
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
