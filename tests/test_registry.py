from pathlib import Path

import pytest
import yaml

from wrivinder.errors import InputError
from wrivinder.registry import SceneNotFound, SceneRegistry
from wrivinder.typed_settings import SettingsError

REPO = Path(__file__).resolve().parents[1]


def test_the_registry_lists_the_fifteen_mc_sat_scenes_and_the_paper_s_figures_beside(registry):
    mc_sat = {name: registry.table_entry(name) for name in registry.entries if registry.table_entry(name)["paper"]}
    assert len(mc_sat) == 15 and set(mc_sat) == set(registry.paper)
    assert mc_sat["APL_Front_Door"]["paper"] == {"run_time_min": 228, "world2model_m": 0.96, "p67_m": 1.86,
                                                 "mean_m": 1.96, "centroid_m": 0.86}
    assert {v["dataset_type"] for v in mc_sat.values()} == {"Image Density", "Reconstructed Area"}
    assert registry.table_entry("synth_tiny")["paper"] is None


def test_the_registry_and_the_paper_s_figures_hold_to_their_schema(registry):
    import jsonschema

    jsonschema.validate(registry.entries, yaml.safe_load((REPO / "schemas/scenes.schema.yaml").read_text()))
    for figures in registry.paper.values():
        assert set(figures) == {"run_time_min", "world2model_m", "p67_m", "mean_m", "centroid_m"}


def test_synthetic_scenes_of_both_kinds_and_crs(registry):
    names = registry.synthetic_names()
    kinds = {registry.synthetic_settings(n).kind for n in names}
    crs = {registry.synthetic_settings(n).crs for n in names}
    assert kinds == {"image_density", "reconstructed_area"} and {"UTM", "EPSG:3857"} <= crs
    tiny = registry.synthetic_settings("synth_tiny")
    assert tiny.image_size == (400, 300) and tiny.arc_radii == (8.0,) and tiny.ground_texel_m == 0.05


def test_a_misspelt_synthetic_key_names_the_scene(registry):
    entries = {"mine": {"synthetic": {"kind": "image_density", "seed": 1, "n_imgaes": 5}}}
    with pytest.raises(SettingsError, match="mine.synthetic.n_imgaes"):
        SceneRegistry(entries, Path("s"), Path("y")).synthetic_settings("mine")


def test_scene_resolution_order(registry, tmp_path):
    assert SceneRegistry(registry.entries, Path("d"), Path("syn"), Path("/repo")).root("lund") == \
        Path("/repo/../shared/data/lund")
    assert SceneRegistry(registry.entries, Path("d"), Path("syn")).root("synth_tiny") == Path("syn/synth_tiny")
    assert SceneRegistry(registry.entries, tmp_path, Path("syn")).root("my_site") == tmp_path / "my_site"


def test_missing_mc_sat_scene_says_where_and_what(registry, tmp_path):
    mine = SceneRegistry(registry.entries, tmp_path, Path("syn"))
    with pytest.raises(SceneNotFound) as err:
        mine.require_on_disk("APL_Front_Door")
    text = str(err.value)
    assert str(tmp_path / "APL_Front_Door") in text and "images/" in text and "satellite.tif" in text
    assert "ULTRAA" in text and "scenes_dir" in text
    (tmp_path / "APL_Front_Door" / "images").mkdir(parents=True)
    assert mine.require_on_disk("APL_Front_Door") == tmp_path / "APL_Front_Door"


def test_the_scenes_with_data_are_the_synthetic_ones_and_those_on_disk(registry, tmp_path):
    (tmp_path / "APL_Back_Door" / "images").mkdir(parents=True)
    names = SceneRegistry(registry.entries, tmp_path, Path("syn"), REPO).with_data()
    assert set(registry.synthetic_names()) | {"APL_Back_Door"} <= set(names)
    assert "APL_Front_Door" not in names and "siteSTR0001" not in names
    assert ("lund" in names) == (REPO / registry.entries["lund"]["root"] / "images").is_dir()
    assert names == [s for s in registry.entries if s in names]  # registry order


def test_an_unreadable_registry_is_an_error_naming_it(tmp_path):
    (tmp_path / "scenes.yaml").write_text("- a list\n- not a mapping\n")
    config = {"scenes_file": "scenes.yaml", "paper_figures": "missing.yaml", "scenes_dir": "d", "synthetic_dir": "s"}
    with pytest.raises(InputError, match="scenes.yaml"):
        SceneRegistry.from_config(config, tmp_path)
    (tmp_path / "scenes.yaml").write_text("mine: {}\n")
    with pytest.raises(InputError, match="missing.yaml"):
        SceneRegistry.from_config(config, tmp_path)
