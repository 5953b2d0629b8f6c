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
            _ = 1 / 0
    assert "ZeroDivisionError" in (tmp_path / "stage.log").read_text()


def test_the_terminal_gets_the_stage_start_end_and_progress_only(tmp_path, capfd):
    from wrivinder.progress import Progress

    path = tmp_path / "results" / "R1" / "logs" / "splat.log"
    with logging_to(path) as log:
        log.info("a detail for the log file only")
        with Progress("splat training", total=2, unit="steps", every_s=0.0) as bar:
            bar.update(1)
    err = capfd.readouterr().err
    assert "[R1 splat] started (log: " in err and "[R1 splat] done in" in err
    assert "[R1 splat] splat training: 1/2 steps (50%)" in err and "a detail" not in err
    assert "a detail for the log file only" in path.read_text() and "splat training: started" in path.read_text()
