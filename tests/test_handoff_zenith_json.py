import numpy as np
import pytest

from wrivinder.errors import InputError
from wrivinder.handoff.zenith_json import ZenithJson
from wrivinder.io import write_json
from wrivinder.zenith.frame import ZenithFrame


def _zenith() -> ZenithJson:
    return ZenithJson(ZenithFrame(np.eye(3), np.zeros(3), 0.05, 120, 80), [1.0, 1.1, 0.9], 1.0, 0.35)


def test_what_the_zenith_stage_writes_is_what_the_others_read(tmp_path):
    written = _zenith().write(tmp_path / "zenith.json", {"seconds": 1.0})
    read = ZenithJson.read(tmp_path / "zenith.json")
    assert read.frame.width == 120 and read.camera_heights_units == [1.0, 1.1, 0.9] and read.ground_band_units == 0.35
    assert written["seconds"] == 1.0


def test_a_zenith_json_from_an_older_version_says_what_to_rerun(tmp_path):
    write_json(tmp_path / "zenith.json", {"zenith": _zenith().frame.as_dict()})
    with pytest.raises(InputError, match="zenith.json: has no camera_heights_units.*rerun the zenith stage"):
        ZenithJson.read(tmp_path / "zenith.json")
    with pytest.raises(InputError, match="not found; run the zenith stage first"):
        ZenithJson.read(tmp_path / "missing.json")
