import json

import numpy as np
import pytest
from PIL import Image

from wrivinder.errors import InputError
from wrivinder.trend import plot_trend, read_history


def test_history_becomes_a_trend_plot(tmp_path):
    rows = [{"date": f"2026-12-1{d}T03:00:00", "commit": c, "scene": s, "mean_m": m, "run_time_min": t}
            for d, c in ((5, "ff68684"), (8, "3da9bfc")) for s, m, t in (("V1", 0.04, 12.0), ("R1", 1.4, 22.0))]
    rows.append({"date": "2026-12-18T03:00:00", "commit": "3da9bfc", "scene": "lund", "mean_m": None,
                 "run_time_min": 3.0})  # a scene without geolocation: run time only
    (tmp_path / "history.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    plot_trend(read_history(tmp_path / "history.jsonl"), tmp_path / "trend.png")
    picture = np.asarray(Image.open(tmp_path / "trend.png"))
    assert picture.shape[0] > 500 and picture.std() > 10


def test_an_empty_history_is_named(tmp_path):
    (tmp_path / "history.jsonl").write_text("")
    with pytest.raises(InputError, match="no nightly runs"):
        read_history(tmp_path / "history.jsonl")
