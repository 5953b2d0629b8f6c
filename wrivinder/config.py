"""The workflow's settings: every stage's dataclasses, filled from the config dictionary.

Knows nothing of Snakemake: the Snakefile reads config.yaml and calls ``workflow_settings``
once; each rule passes its stage's ``as_params`` and each script rebuilds the dataclass with
``typed_settings.build``. The dataclasses hold every parameter and its default; config.yaml
lists those a user may want to change (tests/test_settings.py keeps the two, and the schema,
in step)."""

from collections.abc import Mapping
from dataclasses import dataclass, field, fields, is_dataclass, replace
from pathlib import Path

import yaml

from .dtm.settings import DtmSettings
from .geolocate.settings import GeolocateSettings
from .metric.settings import MetricSettings
from .sfm.settings import SfmSettings
from .splat.settings import SplatSettings
from .typed_settings import INHERITED, build
from .world2model_settings import World2ModelSettings
from .zenith.settings import OrthoSettings, ZenithSettings

# config.yaml's keys that say where things are, not how a stage runs
WORKFLOW_KEYS = ("scenes_dir", "synthetic_dir", "scenes_file", "paper_figures", "default_scene")


@dataclass(frozen=True)
class WorkflowSettings:
    seed: int = 0  # every stage's seed
    sfm: SfmSettings = field(default_factory=SfmSettings)
    splat: SplatSettings = field(default_factory=SplatSettings)
    zenith: ZenithSettings = field(default_factory=ZenithSettings)
    ortho: OrthoSettings = field(default_factory=OrthoSettings)
    metric: MetricSettings = field(default_factory=MetricSettings)
    world2model: World2ModelSettings = field(default_factory=World2ModelSettings)
    dtm: DtmSettings = field(default_factory=DtmSettings)
    geolocate: GeolocateSettings = field(default_factory=GeolocateSettings)


def read_config(path: Path) -> dict:
    """A workflow config file as the dict Snakemake would hold (benchmarks and tests read it so)."""
    return yaml.safe_load(Path(path).read_text())


def workflow_settings(config: Mapping) -> WorkflowSettings:
    """Every stage's settings from ``config``: its sections override the defaults, an unknown key
    is an error naming its path, inherited fields take the values they name."""
    sections = {k: v for k, v in config.items() if k not in WORKFLOW_KEYS}
    settings = build(WorkflowSettings, sections, "config", config_only=True)
    settings = _fill_inherited(settings, settings)
    if settings.metric.backend == "mono_depth" and not settings.metric.depth_weights:
        raise ValueError("config metric.backend is mono_depth but metric.depth_weights is not set: give the "
                         "local folder of a metric-depth transformers checkpoint (nothing is downloaded), "
                         "or use backend camera_height")
    return settings


def _fill_inherited(node, root):
    changes = {}
    for f in fields(node):
        value = getattr(node, f.name)
        if f.metadata.get(INHERITED):
            changes[f.name] = _setting_at(root, f.metadata[INHERITED])
        elif is_dataclass(value):
            changes[f.name] = _fill_inherited(value, root)
    return replace(node, **changes)


def _setting_at(root, dotted: str):
    value = root
    for name in dotted.split("."):
        value = getattr(value, name)
    return value


def segmentation_needs_photos(settings: WorkflowSettings) -> bool:
    """The learned ground segmentation runs (backend learned with weights): the zenith rule reads the photos."""
    seg = settings.zenith.segmentation
    return seg.backend == "learned" and bool(seg.weights)


def mono_depth_enabled(settings: WorkflowSettings) -> bool:
    """The metric rule reads the SfM model and photos only for ``backend: mono_depth``."""
    return settings.metric.backend == "mono_depth"
