"""Frozen settings dataclasses built from nested dicts (a config section, a rule's params).

One loader for every stage, so a misspelt key fails with its path (``dtm.train.stpes``) instead of
being dropped, and YAML lists become the tuples the dataclasses hold. Two kinds of field are not
read from their own section: ``inherited`` ones are filled from another setting (every stage's
seed is the workflow's ``seed``), ``runtime`` ones by whatever runs the stage (its threads)."""

import types
import typing
from collections.abc import Mapping
from dataclasses import MISSING, field, fields, is_dataclass

INHERITED = "inherited_from"
RUNTIME = "runtime"


class SettingsError(ValueError):
    """A settings key no dataclass field has, or a field set where it may not be."""


def inherited(default, source: str):
    """A field whose value is the setting at dotted path ``source`` of the workflow settings."""
    return field(default=default, metadata={INHERITED: source})


def runtime(default):
    """A field set by the code that runs the stage (threads), never by the config."""
    return field(default=default, metadata={RUNTIME: True})


def configurable(cls) -> dict:
    """``cls``'s fields that a config section may set, by name."""
    return {f.name: f for f in fields(cls) if not (f.metadata.get(INHERITED) or f.metadata.get(RUNTIME))}


def default_of(f):
    return f.default_factory() if f.default is MISSING else f.default


def build(cls, values: Mapping | None, where: str, *, config_only: bool = False):
    """``cls`` from ``values``, nested dataclasses from nested mappings, lists as tuples.

    ``where`` names the section in errors. With ``config_only``, inherited and runtime fields are
    refused too: they are not the config's to set."""
    values = dict(values or {})
    allowed = configurable(cls) if config_only else {f.name: f for f in fields(cls)}
    unknown = sorted(set(values) - set(allowed))
    if unknown:
        keys = ", ".join(f"{where}.{k}" for k in unknown)
        raise SettingsError(f"unknown setting {keys}: {where} takes {', '.join(allowed)}")
    hints = typing.get_type_hints(cls)
    return cls(**{name: _convert(hints[name], value, f"{where}.{name}", config_only)
                  for name, value in values.items()})


def _convert(hint, value, where: str, config_only: bool):
    if value is None:
        return None
    if is_dataclass(hint):
        return value if isinstance(value, hint) else build(hint, value, where, config_only=config_only)
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        options = [h for h in typing.get_args(hint) if h is not type(None)]
        return _convert(options[0], value, where, config_only) if len(options) == 1 else value
    if hint is tuple or origin is tuple:
        return tuple(value)
    return value


def as_params(settings, without: tuple[str, ...] = ()) -> dict:
    """``settings`` as plain nested dicts for a rule's params (what Snakemake compares between
    runs), less its runtime fields and the sections in ``without`` that another rule reads."""
    out = {}
    for f in fields(settings):
        if f.metadata.get(RUNTIME) or f.name in without:
            continue
        value = getattr(settings, f.name)
        out[f.name] = as_params(value) if is_dataclass(value) else value
    return out
