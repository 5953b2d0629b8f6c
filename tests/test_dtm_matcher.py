import numpy as np
import pytest
import torch
from dtm_helpers import paste, render_like, textured_tile

from wrivinder.dtm.matcher import build_model, dtm_score_maps
from wrivinder.dtm.peaks import find_peaks
from wrivinder.dtm.settings import DtmSettings, NetworkSettings, TrainSettings
from wrivinder.errors import InputError
from wrivinder.placement import Placement, placement_error

ROTATIONS = np.arange(12) * 30.0


def _settings(steps=0, weights=None):
    return DtmSettings(backend="dtm", network=NetworkSettings(width=0.25, stages=2, embed_dim=32, weights=weights),
                       train=TrainSettings(steps=steps, batch=4, margin_frac=0.5), threads=1)


def test_dense_search_puts_the_peak_on_the_pasted_crop():
    """Even untrained, the Siamese features of an exact crop match best where it was pasted:
    this checks the geometry of the tile embedding, the shifts and the template canvases."""
    rgba = render_like(7, 64, 48)
    truth = Placement((171.0, 133.0), 60.0, 1.0, (64, 48))
    tile = paste(textured_tile(8), rgba, truth)
    maps, info = dtm_score_maps(tile, rgba, 1.0, ROTATIONS, [1.0], _settings())
    assert maps.stride == 4.0 and info["training"]["steps"] == 0
    best = find_peaks(maps, 1.0, 1.0, (64, 48), 0, 16.0)[0]
    err = placement_error(best.placement, truth, 1.0)
    assert err["centre_error_m"] < 3.0 and err["rotation_error_deg"] < 10.0


def test_training_runs_and_is_deterministic():
    rgba = render_like(9, 48, 32)
    tile = textured_tile(10, 200)
    runs = [dtm_score_maps(tile, rgba, 1.0, ROTATIONS[:4], [1.0], _settings(steps=3)) for _ in range(2)]
    assert runs[0][1]["training"]["steps"] == 3
    np.testing.assert_array_equal(runs[0][0].scores, runs[1][0].scores)


def test_checkpoint_from_config(tmp_path):
    model = build_model(_settings())
    path = tmp_path / "dtm.pt"
    torch.save(model.state_dict(), path)
    loaded = build_model(_settings(weights=str(path)))
    assert all(torch.equal(a, b) for a, b in zip(model.state_dict().values(), loaded.state_dict().values()))
    with pytest.raises(InputError, match="does not exist"):
        build_model(_settings(weights=str(tmp_path / "missing.pt")))
    (tmp_path / "bad.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(InputError, match="not a checkpoint"):
        build_model(_settings(weights=str(tmp_path / "bad.pt")))
