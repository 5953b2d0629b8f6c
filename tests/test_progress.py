"""Progress lines: how far, how long left, and a heartbeat while a step gives no count."""

import logging
import time

from wrivinder.progress import Progress


def test_lines_say_how_far_and_how_long_is_left(caplog):
    caplog.set_level(logging.INFO, logger="wrivinder.progress")
    with Progress("splat training", total=10, unit="steps", every_s=0.05) as bar:
        for _ in range(5):
            time.sleep(0.03)
            bar.update(1, "loss 0.1")
    lines = [r.getMessage() for r in caplog.records]
    assert lines[0] == "splat training: started" and lines[-1].startswith("splat training: done in")
    assert any("/10 steps (" in line and "left" in line and "loss 0.1" in line for line in lines[1:-1])


def test_a_step_without_a_count_still_reports(caplog):
    caplog.set_level(logging.INFO, logger="wrivinder.progress")
    with Progress("sfm matching", every_s=0.2):
        time.sleep(1.5)  # a C++ call: no update
    beats = [r.getMessage() for r in caplog.records if "so far" in r.getMessage()]
    assert len(beats) >= 1 and beats[0].startswith("sfm matching: ")
