# Structure from motion: photos -> sparse COLMAP model of the largest component, and the other
# models big enough to be geolocated on their own (a checkpoint: how many is known only after it).


checkpoint sfm:
    input:
        images=scene_photos,
        checked=RUN.scene_json,
    output:
        sparse=directory(RUN.sparse),
        submodels=directory(RUN.submodels),
        report=RUN.sfm_json,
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
        RUN.submodels,
    output:
        directory(RUN.model("{k}").sparse),
    wildcard_constraints:
        scene=SCENE,
        k="[0-9]+",
    localrule: True
    conda:
        "../envs/wrivinder.yaml"
    log:
        RUN.log("submodel_{k}"),
    shell:
        "cp -r {input:q}/{wildcards.k} {output:q} 2> {log:q}"
