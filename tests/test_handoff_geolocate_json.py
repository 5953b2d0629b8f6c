import pytest

from wrivinder.errors import InputError
from wrivinder.handoff.geolocate_json import GeolocateJson
from wrivinder.io import write_json
from wrivinder.placement import Placement


def test_the_verdict_and_placement_others_repeat(tmp_path):
    placement = Placement((10, 20), 30.0, 0.5, (100, 100))
    write_json(tmp_path / "models.json", {"verdict": "placed", "confidence": 0.9, "source": "ortho",
                                          "placement": placement.as_dict(), "coverage": {"fraction_placed": 1.0}})
    read = GeolocateJson.read(tmp_path / "models.json", "merge_models")
    assert read.as_dict() == {"verdict": "placed", "confidence": 0.9, "source": "ortho",
                              "placement": placement.as_dict()}
    assert read.coverage == {"fraction_placed": 1.0}


def test_a_report_without_a_verdict_or_similarity_says_what_to_rerun(tmp_path):
    write_json(tmp_path / "geolocate.json", {"placement": None})
    with pytest.raises(InputError, match="has no verdict, confidence.*rerun the geolocate stage"):
        GeolocateJson.read(tmp_path / "geolocate.json")
    write_json(tmp_path / "geolocate.json", {"verdict": "ambiguous", "confidence": 0.1})
    with pytest.raises(InputError, match="no usable model -> world similarity"):
        GeolocateJson.read(tmp_path / "geolocate.json").model_to_local()
