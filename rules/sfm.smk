# Structure from motion: photos -> sparse COLMAP model of the largest component, and the other
# models big enough to be geolocated on their own (a checkpoint: how many is known only after it).


checkpoint sfm:
    input:
        images=scene_photos,
        checked="results/{scene}/scene.json",
    output:
        sparse=directory("results/{scene}/sparse"),
        submodels=directory("results/{scene}/submodels"),
        report="results/{scene}/sfm.json",
    wildcard_constraints:
        scene=SCENE,
    params:
        images_dir=scene_images,
        settings=as_params(SETTINGS.sfm),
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
    conda:
        "../envs/wrivinder.yaml"
    log:
        "results/{scene}/logs/submodel_{k}.log",
    shell:
        "cp -r {input:q}/{wildcards.k} {output:q} 2> {log:q}"
