# Placing the zenith render on the satellite tile (Deep Template Matcher or its NCC baseline).


rule dtm:
    input:
        zenith_png="results/{scene}/zenith.png",
        ortho_png="results/{scene}/zenith_ortho.png",
        footprint="results/{scene}/footprint.json",
        satellite=required_satellite,
    output:
        heatmap="results/{scene}/dtm_heatmap.npy",
        picture=report("results/{scene}/dtm_heatmap.png", caption="../report/dtm_heatmap.rst", category="Scenes",
                       subcategory="{scene}", labels={"scene": "{scene}", "figure": "DTM heatmap"}),
        report="results/{scene}/dtm.json",
    params:
        settings=as_params(SETTINGS.dtm),
    conda:
        "../envs/wrivinder.yaml"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=20,
    log:
        stage_log("dtm"),
    benchmark:
        stage_benchmark("dtm")
    script:
        "../workflow_scripts/dtm.py"
