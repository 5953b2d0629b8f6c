# wrivinder: geolocate ground photos on a satellite tile. Stages live in rules/*.smk;
# algorithms in the wrivinder/ library. See ../shared/DESIGN.md and README.md.
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config.yaml"


validate(config, "schemas/config.schema.yaml")


include: "rules/common.smk"
include: "rules/synthetic.smk"
include: "rules/scene.smk"
include: "rules/sfm.smk"
include: "rules/splat.smk"
include: "rules/zenith.smk"


localrules:
    demo,


rule demo:
    """The README's main job: the default scene through the stages that exist so far."""
    input:
        f"results/{config['default_scene']}/footprint.json",
