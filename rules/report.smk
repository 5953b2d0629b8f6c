# Evaluation and reporting: metrics.json per scene, overlay.png, and the results table across scenes.
from wrivinder.results_table import registry_entry_for_params


rule metrics:
    input:
        unpack(metrics_inputs),
    output:
        RUN.metrics_json,
    wildcard_constraints:
        scene=SCENE,
    params:
        root=lambda w: str(scene_root(w.scene)),
        benchmarks=lambda w: run_files(w.scene).benchmarks_dir,
        settings=as_params(SETTINGS.world2model),
    conda:
        "../envs/wrivinder.yaml"
    resources:
        mem_mb=2000,
        runtime=5,
    log:
        stage_log("metrics"),
    benchmark:
        stage_benchmark("metrics")
    script:
        "../workflow_scripts/metrics.py"


rule overlay:
    input:
        unpack(overlay_inputs),
    output:
        report(RUN.overlay_png, caption="../report/overlay.rst", category="Scenes",
               subcategory="{scene}", labels={"scene": "{scene}", "figure": "overlay"}),
    wildcard_constraints:
        scene=SCENE,
    params:
        root=lambda w: str(scene_root(w.scene)),
    conda:
        "../envs/wrivinder.yaml"
    resources:
        mem_mb=2000,
        runtime=5,
    log:
        stage_log("overlay"),
    benchmark:
        stage_benchmark("overlay")
    script:
        "../workflow_scripts/overlay.py"


TABLE_SCENES = REGISTRY.with_data()
SATELLITE_SCENES = [s for s in TABLE_SCENES if s in SYNTHETIC_SCENES
                    or (REGISTRY.root(s) / "satellite.tif").exists()]


rule results_table:
    input:
        expand(RUN.metrics_json, scene=TABLE_SCENES),
    output:
        csv=report("results/table.csv", caption="../report/table.rst", category="Results table",
                   labels={"table": "csv"}),
        md=report("results/table.md", caption="../report/table.rst", category="Results table",
                  labels={"table": "markdown"}),
        tex="results/table.tex",
    params:
        entries={s: registry_entry_for_params(REGISTRY.table_entry(s)) for s in TABLE_SCENES},
    conda:
        "../envs/wrivinder.yaml"
    resources:
        mem_mb=1000,
        runtime=5,
    log:
        "results/logs/results_table.log",
    benchmark:
        "results/benchmarks/results_table.tsv"
    script:
        "../workflow_scripts/results_table.py"


rule trend:
    """Each scene's error and run time over the nightly runs recorded in the history."""
    input:
        Path(workflow.basedir) / "benchmarks/results/table.jsonl",  # the repository's history, from any work folder
    output:
        report("results/trend.png", caption="../report/trend.rst", category="Results table",
               labels={"table": "trend"}),
    conda:
        "../envs/wrivinder.yaml"
    log:
        "results/logs/trend.log",
    script:
        "../workflow_scripts/trend.py"


localrules:
    results_table,
    trend,
    all_scenes,


rule all_scenes:
    """Every scene with data through the pipeline: the table, each scene's overlay (and the
    figures the report shows). `snakemake --report report.html all_scenes` after a run."""
    input:
        "results/table.md",
        "results/trend.png",
        expand(RUN.overlay_png, scene=SATELLITE_SCENES),
