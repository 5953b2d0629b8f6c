"""Shared fixtures: config.yaml, its settings and scene registry, and the registry's tiny synthetic
scene, made once per test session."""

from pathlib import Path

import pytest

from wrivinder.config import WorkflowSettings, read_config, workflow_settings
from wrivinder.registry import SceneRegistry

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def config() -> dict:
    return read_config(REPO / "config.yaml")


@pytest.fixture(scope="session")
def settings(config) -> WorkflowSettings:
    return workflow_settings(config)


@pytest.fixture(scope="session")
def registry(config) -> SceneRegistry:
    return SceneRegistry.from_config(config, REPO)


@pytest.fixture(scope="session")
def tiny_scene(tmp_path_factory, registry) -> Path:
    from wrivinder.synthetic.make_scene import make_scene

    root = tmp_path_factory.mktemp("scenes") / "synth_tiny"
    make_scene(registry.synthetic_settings("synth_tiny"), root)
    return root


@pytest.fixture(scope="session")
def tiny_sfm(tmp_path_factory, tiny_scene, settings):
    from dataclasses import replace

    from wrivinder.sfm.reconstruct import run_sfm

    out = tmp_path_factory.mktemp("results")
    # one thread: pycolmap's multi-threaded mapping is not bit-reproducible, and the tiny
    # scene's vertical then wanders by tenths of a degree around the 1-degree test bound
    settings = replace(settings.sfm, threads=1)
    report = run_sfm(tiny_scene / "images", out / "sparse", out / "sfm.json", settings)
    return out, report


@pytest.fixture(scope="session")
def tiny_run(tiny_scene, tmp_path_factory):
    """The tiny scene's SfM without the passes for left-out photos, with its database kept
    (a test that changes the database copies it)."""
    from wrivinder.sfm.reconstruct import reconstruct
    from wrivinder.sfm.settings import SfmSettings

    work = tmp_path_factory.mktemp("sfm_work")
    return reconstruct(tiny_scene / "images", work, SfmSettings(threads=1, ground_resection=False)), work


@pytest.fixture(scope="session")
def tiny_splat(tmp_path_factory, tiny_sfm, tiny_scene):
    """A short splat training on the tiny scene (enough for the zenith stage to have splats)."""
    from wrivinder.splat.settings import SplatSettings
    from wrivinder.splat.train import train_splats

    out, _ = tiny_sfm
    train_splats(out / "sparse", tiny_scene / "images", out / "splat.ply", out / "splat.json",
                 SplatSettings(iterations=60, downscale=4.0))
    return out
