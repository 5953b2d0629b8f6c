# Structure from motion: photos -> sparse COLMAP model of the largest component, and the other
# models big enough to be geolocated on their own (a checkpoint: how many is known only after it).


checkpoint sfm:
    input:
        images=scene_images,
        checked="results/{scene}/scene.json",
    output:
        sparse=directory("results/{scene}/sparse"),
        submodels=directory("results/{scene}/submodels"),
        report="results/{scene}/sfm.json",
    wildcard_constraints:
        scene=SCENE,
    params:
        settings=wcfg.sfm_settings(config),
    conda:
        "../envs/wrivinder.yaml"
    threads: 2
    resources:
        mem_mb=8000,
        runtime=60,
    log:
        stage_log("sfm"),
    benchmark:
        stage_benchmark("sfm")
    script:
        "../workflow_scripts/sfm.py"


rule submodel:
    """Model k of the scene's SfM as the sparse/ of its own run folder, models/<k>/."""
    input:
        "results/{scene}/submodels",
    output:
        directory("results/{scene}/models/{k}/sparse"),
    wildcard_constraints:
        scene=SCENE,
        k="[0-9]+",
    localrule: True
    shell:
        "cp -r {input}/{wildcards.k} {output}"


def geolocated_runs(wildcards):
    """The run folders of every geolocated model of the scene: the largest's, then models/<k>."""
    submodels = Path(checkpoints.sfm.get(scene=wildcards.scene).output.submodels)
    indices = sorted(int(p.name) for p in submodels.iterdir() if p.is_dir() and p.name.isdigit())
    return [f"results/{wildcards.scene}"] + [f"results/{wildcards.scene}/models/{k}" for k in indices]
