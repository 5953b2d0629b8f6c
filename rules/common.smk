# Input functions, wildcard constraints and scene resolution shared by all rules.
from pathlib import Path

from snakemake.exceptions import WorkflowError

from wrivinder import config as wcfg
from wrivinder.errors import InputError
from wrivinder.handoff.run_files import run_files
from wrivinder.scene import list_images
from wrivinder.typed_settings import as_params


# {scene} is a scene, or one of its SfM models beside the largest: results/<scene>/models/<k>/
# holds that model's stages (splat to geolocate) under the same rules. Rules that are per
# scene only (scene check, SfM, the merge, metrics, overlay) constrain it to SCENE: any
# folder name (spaces and accents too), without a slash.
SCENE = "[^/]+"


wildcard_constraints:
    scene=f"{SCENE}(/models/[0-9]+)?",


SYNTHETIC_SCENES = REGISTRY.synthetic_names()
RUN = run_files("{scene}")  # every rule's files: RUN.zenith_json is "results/{scene}/zenith.json"


def scene_of(run):
    """The scene a run folder belongs to: 'V2/models/1' -> 'V2'."""
    return run.split("/models/")[0]


def scene_root(run):
    """The scene's folder; a scene with no data on disk stops the DAG build here."""
    try:
        return REGISTRY.require_on_disk(scene_of(run))
    except InputError as err:
        raise WorkflowError(str(err)) from None


def scene_images(wildcards):
    """The scene's photo folder, for the scripts that read it (the inputs are scene_photos)."""
    return str(scene_root(wildcards.scene) / "images")


def scene_photos(wildcards):
    """Every photo as an input of its own: Snakemake notices a photo replaced in place only
    through its file, never through the folder. A synthetic scene's photos are made by its
    rule, whose output is the folder."""
    root = scene_root(wildcards.scene)
    if scene_of(wildcards.scene) in SYNTHETIC_SCENES:
        return str(root / "images")
    try:
        return [str(root / "images" / name) for name in list_images(root / "images")]
    except InputError as err:
        raise WorkflowError(str(err)) from None


def scene_files(wildcards):
    """The scene's inputs beside its photos (scene_photos) that exist; a synthetic scene's are all made by its rule."""
    root = scene_root(wildcards.scene)
    files = {}
    for key, name in (("satellite", "satellite.tif"), ("ground_truth", "cameras_gt.csv"), ("metadata", "scene.yaml")):
        if scene_of(wildcards.scene) in SYNTHETIC_SCENES or (root / name).exists():
            files[key] = str(root / name)
    return files


def stage_log(stage):
    return RUN.log(stage)


def stage_benchmark(stage):
    return RUN.benchmark(stage)


def required_satellite(wildcards):
    """The scene's satellite tile; stages that place the render cannot run without one."""
    files = scene_files(wildcards)
    if "satellite" not in files:
        root = scene_root(wildcards.scene)
        raise WorkflowError(f"{root / 'satellite.tif'}: scene {scene_of(wildcards.scene)!r} has no satellite tile, "
                            "so its render cannot be placed (SfM, splats and World2Model still run)")
    return files["satellite"]
