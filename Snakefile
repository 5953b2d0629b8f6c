# wrivinder: geolocate ground photos on a satellite tile. Stages live in rules/*.smk;
# algorithms in the wrivinder/ library. See ../shared/DESIGN.md and README.md.
from pathlib import Path

from snakemake.utils import min_version, validate

from wrivinder import config as wcfg
from wrivinder.handoff.run_files import run_files
from wrivinder.registry import SceneRegistry

min_version("9.0")


configfile: "config.yaml"


validate(config, "schemas/config.schema.yaml")
SETTINGS = wcfg.workflow_settings(config)  # every stage's settings; a key no stage has stops here
REGISTRY = SceneRegistry.from_config(config, Path(workflow.basedir))
validate(REGISTRY.entries, "schemas/scenes.schema.yaml")


report: "report/workflow.rst"


include: "rules/common.smk"
include: "rules/inputs.smk"
include: "rules/synthetic.smk"
include: "rules/scene.smk"
include: "rules/sfm.smk"
include: "rules/splat.smk"
include: "rules/zenith.smk"
include: "rules/metric.smk"
include: "rules/dtm.smk"
include: "rules/geolocate.smk"
include: "rules/report.smk"


localrules:
    demo,


rule demo:
    """The README's main job: the default scene end to end (camera GPS, metrics, overlay, the georeferenced model)."""
    default_target: True
    input:
        run_files(config["default_scene"]).metrics_json,
        run_files(config["default_scene"]).overlay_png,
        run_files(config["default_scene"]).georeferenced_json,
