import json

import numpy as np
import pytest

from wrivinder.io import atomic_dir, atomic_path, read_json, write_json


def test_json_has_version_and_null_for_nan(tmp_path):
    write_json(tmp_path / "a.json", {"x": np.float32(1.5), "y": float("nan"), "z": np.arange(2)})
    data = json.loads((tmp_path / "a.json").read_text())
    assert data == {"version": 1, "x": 1.5, "y": None, "z": [0, 1]}
    assert read_json(tmp_path / "a.json")["x"] == 1.5


def test_failed_write_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError):
        with atomic_path(tmp_path / "out.txt") as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    with pytest.raises(RuntimeError):
        with atomic_dir(tmp_path / "model") as tmp:
            (tmp / "cameras.bin").write_text("half")
            raise RuntimeError("boom")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_atomic_outputs_get_the_usual_permissions(tmp_path):
    import os

    from wrivinder.io import atomic_dir, atomic_path

    umask = os.umask(0o022)
    try:
        with atomic_path(tmp_path / "a.txt") as tmp:
            tmp.write_text("x")
        with atomic_dir(tmp_path / "d") as tmp:
            (tmp / "f").write_text("y")
    finally:
        os.umask(umask)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "d").stat().st_mode & 0o777 == 0o755
