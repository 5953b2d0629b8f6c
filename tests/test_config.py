"""The settings test: the stages' dataclasses, config.yaml and the schema say the same thing.

The dataclasses are the one definition of each parameter and its default. config.yaml lists
the values a user may want to change, at those defaults; the schema types every field."""

from dataclasses import fields, is_dataclass
from pathlib import Path

import pytest
import yaml

from wrivinder.config import WORKFLOW_KEYS, WorkflowSettings, mono_depth_enabled, workflow_settings
from wrivinder.typed_settings import SettingsError, as_params, build, configurable, default_of

REPO = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((REPO / "schemas/config.schema.yaml").read_text())


def _schema_gaps(cls, schema: dict, where: str) -> list[str]:
    """Fields without a schema entry and schema entries without a field, by dotted path."""
    props = schema.get("properties", {})
    own = configurable(cls)
    gaps = [f"{where}.{name}: no schema entry" for name in own if name not in props]
    gaps += [f"{where}.{name}: in the schema, no such setting" for name in props if name not in own]
    for name, f in own.items():
        default = default_of(f)
        if is_dataclass(default) and name in props:
            gaps += _schema_gaps(type(default), props[name], f"{where}.{name}")
    return gaps


def test_every_setting_has_a_schema_entry_and_every_entry_a_setting():
    stages = {k: v for k, v in SCHEMA["properties"].items() if k not in WORKFLOW_KEYS}
    assert _schema_gaps(WorkflowSettings, {"properties": stages}, "config") == []
    assert set(WORKFLOW_KEYS) <= set(SCHEMA["properties"])


def _disagreements(node, given: dict, where: str) -> list[str]:
    out = []
    for name, value in given.items():
        default = getattr(node, name)
        if is_dataclass(default):
            out += _disagreements(default, value, f"{where}.{name}")
        elif (tuple(value) if isinstance(value, list) else value) != default:
            out.append(f"{where}.{name}: config.yaml {value!r}, default {default!r}")
    return out


def test_config_yaml_holds_the_defaults(config):
    sections = {k: v for k, v in config.items() if k not in WORKFLOW_KEYS}
    assert _disagreements(WorkflowSettings(), sections, "config") == []


def test_an_unknown_key_is_an_error_naming_its_path(config):
    with pytest.raises(SettingsError, match=r"config\.dtm\.train\.stpes"):
        workflow_settings({**config, "dtm": {"train": {"stpes": 3}}})
    with pytest.raises(SettingsError, match=r"config\.dtm\.seed"):  # the workflow's seed is every stage's
        workflow_settings({**config, "dtm": {"seed": 3}})


def test_inherited_settings_take_the_values_they_name(config):
    settings = workflow_settings({**config, "seed": 7, "metric": {"camera_height_m": 1.5},
                                  "geolocate": {"verdict": {"min_confidence": 0.4}}})
    assert {s.seed for s in (settings.sfm, settings.splat, settings.zenith, settings.metric, settings.dtm,
                             settings.geolocate, settings.world2model)} == {7}
    assert settings.zenith.camera_height_m == 1.5 and settings.geolocate.merge.min_confidence == 0.4


def test_a_rule_s_params_rebuild_the_same_settings_without_runtime_fields(settings):
    for section in fields(settings):
        stage = getattr(settings, section.name)
        if not is_dataclass(stage):
            continue
        params = as_params(stage)
        assert "threads" not in params
        assert build(type(stage), params, section.name) == stage


def test_lists_become_tuples_and_mono_depth_needs_its_weights(config):
    settings = workflow_settings({**config, "dtm": {"scales": [1.0, 1.1]},
                                  "zenith": {"segmentation": {"ground_classes": ["road"]}}})
    assert settings.dtm.scales == (1.0, 1.1) and settings.zenith.segmentation.ground_classes == ("road",)
    with pytest.raises(ValueError, match="metric.depth_weights"):
        workflow_settings({**config, "metric": {"backend": "mono_depth"}})
    assert mono_depth_enabled(workflow_settings({**config, "metric": {"backend": "mono_depth", "depth_weights": "/w"}}))


def test_every_backend_the_schema_offers_is_in_its_stage_s_registry():
    from wrivinder.dtm.stage import BACKENDS as DTM
    from wrivinder.geolocate.fine import BACKENDS as FINE
    from wrivinder.geolocate.fine import FALLBACKS
    from wrivinder.metric.footprint import BACKENDS as METRIC
    from wrivinder.sfm.reconstruct import MAPPERS
    from wrivinder.zenith.segment import BACKENDS as SEGMENTATION

    stages = SCHEMA["properties"]
    fine = stages["geolocate"]["properties"]["fine"]["properties"]
    choices = {"dtm.backend": (stages["dtm"]["properties"]["backend"], DTM),
               "geolocate.fine.backend": (fine["backend"], FINE),
               "geolocate.fine.fallback": (fine["fallback"], FALLBACKS),
               "metric.backend": (stages["metric"]["properties"]["backend"], METRIC),
               "zenith.segmentation.backend": (stages["zenith"]["properties"]["segmentation"]["properties"]["backend"],
                                               SEGMENTATION),
               "sfm.mapper": (stages["sfm"]["properties"]["mapper"], tuple(MAPPERS))}
    assert {k: sorted(s["enum"]) for k, (s, _) in choices.items()} == {k: sorted(r) for k, (_, r) in choices.items()}
