import logging

import pytest

from wrivinder.errors import InputError
from wrivinder.logs import logging_to


def test_bad_input_is_one_line_and_exit_1(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        with logging_to(tmp_path / "stage.log") as log:
            log.info("working")
            raise InputError(tmp_path / "satellite.tif", "GeoTIFF has no CRS")
    assert stop.value.code == 1
    err = capsys.readouterr().err
    assert "wrivinder error:" in err and "satellite.tif: GeoTIFF has no CRS" in err and "Traceback" not in err
    text = (tmp_path / "stage.log").read_text()
    assert "working" in text and "GeoTIFF has no CRS" in text
    assert not any(isinstance(h, logging.StreamHandler) and getattr(h.stream, "name", "") == str(tmp_path / "stage.log")
                   for h in logging.getLogger().handlers)


def test_other_errors_keep_their_traceback(tmp_path):
    with pytest.raises(ZeroDivisionError):
        with logging_to(tmp_path / "stage.log"):
            1 / 0
    assert "ZeroDivisionError" in (tmp_path / "stage.log").read_text()
