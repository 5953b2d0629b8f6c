from dataclasses import dataclass, field

import pytest

from wrivinder.typed_settings import SettingsError, as_params, build, inherited, runtime


@dataclass(frozen=True)
class Inner:
    size: tuple[int, ...] = (1, 2)
    name: str | None = None


@dataclass(frozen=True)
class Outer:
    inner: Inner = field(default_factory=Inner)
    scale: float = 1.0
    seed: int = inherited(0, "seed")
    threads: int = runtime(2)


def test_nested_mappings_become_nested_dataclasses_and_lists_tuples():
    built = build(Outer, {"inner": {"size": [3, 4]}, "scale": 2.0}, "outer")
    assert built == Outer(Inner((3, 4)), 2.0)


def test_unknown_keys_are_named_with_their_path_and_what_the_section_takes():
    with pytest.raises(SettingsError, match=r"outer\.inner\.sise.*takes size, name"):
        build(Outer, {"inner": {"sise": [3]}}, "outer")


def test_a_config_may_not_set_inherited_or_runtime_fields_a_script_may():
    for key in ("seed", "threads"):
        with pytest.raises(SettingsError, match=f"outer.{key}"):
            build(Outer, {key: 1}, "outer", config_only=True)
    assert build(Outer, {"seed": 1, "threads": 1}, "outer") == Outer(seed=1, threads=1)


def test_params_drop_runtime_fields_and_the_sections_another_rule_reads():
    assert as_params(Outer(threads=8)) == {"inner": {"size": (1, 2), "name": None}, "scale": 1.0, "seed": 0}
    assert as_params(Outer(), without=("inner",)) == {"scale": 1.0, "seed": 0}
