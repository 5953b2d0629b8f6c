# Placing the zenith render on the satellite tile (Deep Template Matcher or its NCC baseline).


rule dtm:
    input:
        zenith_png=RUN.zenith_png,
        ortho_png=RUN.ortho_png,
        footprint=RUN.footprint_json,
        satellite=required_satellite,
    output:
        heatmap=RUN.dtm_heatmap_npy,
        picture=report(RUN.dtm_heatmap_png, caption="../report/dtm_heatmap.rst", category="Scenes",
                       subcategory="{scene}", labels={"scene": "{scene}", "figure": "DTM heatmap"}),
        report=RUN.dtm_json,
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
