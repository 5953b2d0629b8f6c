import pytest

from wrivinder.errors import InputError
from wrivinder.handoff.dtm_json import DtmJson
from wrivinder.placement import Placement

PEAK = {**Placement((10, 10), 0, 0.5, (100, 100)).as_dict(), "score": 0.4, "scale_factor": 0.9}


def test_every_render_s_peaks_and_scale_check_best_first(tmp_path):
    DtmJson.write(tmp_path / "dtm.json", {"best": PEAK, "heatmap": {"scale_factors": [0.9, 1.0]},
                                          "sources": {"ortho": {"best": PEAK, "peaks": [PEAK], "scale_check": {}},
                                                      "splat": {"best": PEAK}}})
    dtm = DtmJson.read(tmp_path / "dtm.json", (100, 100))
    assert list(dtm.renders) == ["ortho", "splat"] and len(dtm.renders["ortho"].peaks) == 2
    assert dtm.renders["splat"].scale_check is None and dtm.scale_factors == [0.9, 1.0]


def test_a_search_for_another_render_or_without_a_best_is_refused(tmp_path):
    DtmJson.write(tmp_path / "dtm.json", {"best": PEAK, "peaks": []})
    with pytest.raises(InputError, match="100x100 render but zenith.json's is 120x80; rerun the dtm stage"):
        DtmJson.read(tmp_path / "dtm.json", (120, 80))
    with pytest.raises(InputError, match="no usable 'best' placement"):
        DtmJson.write(tmp_path / "bad.json", {"best": {"score": 1.0}})
    assert not (tmp_path / "bad.json").exists()
