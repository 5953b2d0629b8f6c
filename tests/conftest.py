"""Shared fixtures: the tiny synthetic scene of config.yaml, made once per test session."""

from pathlib import Path

import cv2  # noqa: F401  (before pycolmap anywhere in the session)
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def config() -> dict:
    return yaml.safe_load((REPO / "config.yaml").read_text())


@pytest.fixture(scope="session")
def tiny_scene(tmp_path_factory, config) -> Path:
    from wrivinder.config import synthetic_settings
    from wrivinder.synthetic.make_scene import make_scene
    from wrivinder.synthetic.settings import SyntheticSettings

    root = tmp_path_factory.mktemp("scenes") / "synth_tiny"
    make_scene(SyntheticSettings(**synthetic_settings(config, "synth_tiny")), root)
    return root


@pytest.fixture(scope="session")
def tiny_sfm(tmp_path_factory, tiny_scene, config):
    from wrivinder.config import sfm_settings
    from wrivinder.sfm.reconstruct import run_sfm
    from wrivinder.sfm.settings import SfmSettings

    out = tmp_path_factory.mktemp("results")
    # one thread: pycolmap's multi-threaded mapping is not bit-reproducible, and the tiny
    # scene's vertical then wanders by tenths of a degree around the 1-degree test bound
    settings = SfmSettings(**{**sfm_settings(config), "threads": 1})
    report = run_sfm(tiny_scene / "images", out / "sparse", out / "sfm.json", settings)
    return out, report


@pytest.fixture(scope="session")
def tiny_splat(tmp_path_factory, tiny_sfm, tiny_scene):
    """A short splat training on the tiny scene (enough for the zenith stage to have splats)."""
    from wrivinder.splat.settings import SplatSettings
    from wrivinder.splat.train import train_splats

    out, _ = tiny_sfm
    train_splats(out / "sparse", tiny_scene / "images", out / "splat.ply", out / "splat.json",
                 SplatSettings(iterations=60, downscale=4.0))
    return out
