from pathlib import Path

import pytest

from wrivinder.ground_truth import scene_ground_truth

LUND = Path(__file__).resolve().parents[2] / "shared" / "data" / "lund"


def test_csv_wins_when_present(tiny_scene):
    gt, source = scene_ground_truth(tiny_scene)
    assert source == "cameras_gt.csv" and len(gt) == 12


@pytest.mark.skipif(not LUND.is_dir(), reason="shared Lund photos not present")
def test_exif_gps_when_no_csv():
    gt, source = scene_ground_truth(LUND)
    assert source == "exif_gps" and len(gt) == 29
    assert gt["lat"].between(55.69, 55.71).all() and gt["lon"].between(13.18, 13.21).all()


def test_no_truth_at_all(tmp_path):
    import numpy as np
    from PIL import Image
    (tmp_path / "images").mkdir()
    Image.fromarray(np.zeros((20, 20, 3), np.uint8)).save(tmp_path / "images" / "a.png")
    assert scene_ground_truth(tmp_path) == (None, "none")
