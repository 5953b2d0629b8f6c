from pathlib import Path

import pytest

from wrivinder.config import (SceneNotFound, require_scene_on_disk, scene_root, sfm_settings, synthetic_scene_names,
                              synthetic_settings)
from wrivinder.sfm.settings import SfmSettings
from wrivinder.synthetic.settings import SyntheticSettings


def test_registry_lists_the_fifteen_mc_sat_scenes_with_paper_figures(config):
    mc_sat = {k: v for k, v in config["scenes"].items() if "paper" in v}
    assert len(mc_sat) == 15
    assert mc_sat["APL_Front_Door"]["paper"] == {"run_time_min": 228, "world2model_m": 0.96, "p67_m": 1.86,
                                                 "mean_m": 1.96, "centroid_m": 0.86}
    assert {v["dataset_type"] for v in mc_sat.values()} == {"Image Density", "Reconstructed Area"}


def test_synthetic_scenes_of_both_kinds_and_crs(config):
    names = synthetic_scene_names(config)
    kinds = {synthetic_settings(config, n)["kind"] for n in names}
    crs = {synthetic_settings(config, n)["crs"] for n in names}
    assert kinds == {"image_density", "reconstructed_area"} and {"UTM", "EPSG:3857"} <= crs
    tiny = SyntheticSettings(**synthetic_settings(config, "synth_tiny"))
    assert tiny.image_size == (400, 300) and tiny.ground_texel_m == config["synthetic_defaults"]["ground_texel_m"]
    assert SfmSettings(**sfm_settings(config)).seed == config["seed"]


def test_scene_resolution_order(config, tmp_path):
    assert scene_root(config, "lund", Path("/repo")) == Path("/repo/../shared/data/lund")
    assert scene_root(config, "synth_tiny") == Path("data/synthetic/synth_tiny")
    assert scene_root({**config, "scenes_dir": str(tmp_path)}, "my_site") == tmp_path / "my_site"


def test_missing_mc_sat_scene_says_where_and_what(config, tmp_path):
    with pytest.raises(SceneNotFound) as err:
        require_scene_on_disk({**config, "scenes_dir": str(tmp_path)}, "APL_Front_Door")
    text = str(err.value)
    assert str(tmp_path / "APL_Front_Door") in text and "images/" in text and "satellite.tif" in text
    assert "ULTRAA" in text and "scenes_dir" in text
    (tmp_path / "APL_Front_Door" / "images").mkdir(parents=True)
    assert require_scene_on_disk({**config, "scenes_dir": str(tmp_path)}, "APL_Front_Door") == tmp_path / "APL_Front_Door"
