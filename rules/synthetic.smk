# Synthetic MC-Sat-style scenes with exact ground truth, in the scene layout.
SYN = config["synthetic_dir"]


rule synthetic_scene:
    output:
        images=directory(f"{SYN}/{{scene}}/images"),
        satellite=f"{SYN}/{{scene}}/satellite.tif",
        ground_truth=f"{SYN}/{{scene}}/cameras_gt.csv",
        metadata=f"{SYN}/{{scene}}/scene.yaml",
        truth=f"{SYN}/{{scene}}/synthetic_truth.json",
    wildcard_constraints:
        scene="|".join(SYNTHETIC_SCENES) or "(?!)",
    params:
        settings=lambda w: as_params(REGISTRY.synthetic_settings(w.scene)),
    conda:
        "../envs/wrivinder.yaml"
    threads: 2
    resources:
        mem_mb=6000,
        runtime=30,
    log:
        f"{SYN}/logs/{{scene}}.log",
    benchmark:
        f"{SYN}/benchmarks/{{scene}}.tsv"
    script:
        "../workflow_scripts/synthetic_scene.py"
