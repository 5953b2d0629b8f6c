# Check a scene's input folder once, before any stage spends time on it.


rule scene_check:
    input:
        unpack(scene_files),
        images=scene_photos,
    output:
        RUN.scene_json,
    wildcard_constraints:
        scene=SCENE,
    params:
        min_images=config["sfm"]["min_images"],
        root=lambda w: str(scene_root(w.scene)),
    conda:
        "../envs/wrivinder.yaml"
    resources:
        mem_mb=2000,
        runtime=5,
    log:
        stage_log("scene_check"),
    script:
        "../workflow_scripts/scene_check.py"
