"""splat.json and scene.json: the one value each hands on."""

from wrivinder.handoff.scene_json import camera_height
from wrivinder.handoff.splat_json import held_out_psnr
from wrivinder.io import write_json


def test_the_held_out_psnr_or_none(tmp_path):
    write_json(tmp_path / "splat.json", {"held_out": {"psnr": 24.5}})
    write_json(tmp_path / "none.json", {"held_out": {}})
    assert held_out_psnr(tmp_path / "splat.json") == 24.5 and held_out_psnr(tmp_path / "none.json") is None


def test_the_scene_s_camera_height_or_none(tmp_path):
    write_json(tmp_path / "scene.json", {"camera_height": {"camera_height_m": 50.0, "source": "scene.yaml"}})
    write_json(tmp_path / "eye.json", {"camera_height": None})
    assert camera_height(tmp_path / "scene.json") == (50.0, "scene.yaml")
    assert camera_height(tmp_path / "eye.json") is None and camera_height(None) is None
