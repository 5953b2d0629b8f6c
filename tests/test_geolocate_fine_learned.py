"""The learned keypoint matcher loads a local transformers checkpoint (a tiny random-weight
EfficientLoFTR made here: nothing is downloaded) and runs inside fine alignment."""

import numpy as np
import pytest
from test_geolocate_fine import GSD, TRUTH, _render, _start, _tile

from wrivinder.errors import InputError
from wrivinder.geolocate.fine import refine_placement
from wrivinder.geolocate.fine.learned import KeypointMatcher
from wrivinder.geolocate.settings import FineSettings


@pytest.fixture(scope="module")
def tiny_eloftr(tmp_path_factory):
    """MatchAnything's matcher architecture, a few thousand random weights, 128x128 input."""
    import torch
    pytest.importorskip("transformers")
    from transformers import EfficientLoFTRConfig, EfficientLoFTRForKeypointMatching
    from transformers.models.efficientloftr.image_processing_pil_efficientloftr import (
        EfficientLoFTRImageProcessorPil,
    )

    folder = tmp_path_factory.mktemp("eloftr")
    torch.manual_seed(0)
    # hidden_size = 4 x heads: the rotary embedding's width is fixed by the head count
    config = EfficientLoFTRConfig(stage_num_blocks=[1, 1, 1, 1], out_features=[16, 16, 32, 32], hidden_size=32,
                                  num_attention_heads=8, num_attention_layers=1, coarse_matching_threshold=0.0)
    EfficientLoFTRForKeypointMatching(config).save_pretrained(folder)
    EfficientLoFTRImageProcessorPil(size={"height": 128, "width": 128}).save_pretrained(folder)
    return folder


def test_matcher_returns_points_inside_each_image(tiny_eloftr):
    rng = np.random.default_rng(0)
    a = rng.integers(0, 255, (100, 150, 3), dtype=np.uint8)
    b = rng.integers(0, 255, (90, 60, 3), dtype=np.uint8)
    pts0, pts1, scores = KeypointMatcher(tiny_eloftr)(a, b)
    assert len(pts0) == len(pts1) == len(scores) > 0
    assert pts0.shape[1] == pts1.shape[1] == 2
    for pts, img in ((pts0, a), (pts1, b)):
        assert (pts >= 0).all() and (pts[:, 0] <= img.shape[1]).all() and (pts[:, 1] <= img.shape[0]).all()
    # sub-pixel coordinates survive the post-processing's truncation
    assert len(np.unique(np.round(np.r_[pts0, pts1] % 1, 4))) > 2


def test_fine_alignment_runs_the_checkpoint_and_keeps_its_guard(tiny_eloftr):
    """Random weights match nothing real: the result is either refused (DTM kept, with the
    reason) or an accepted move inside the bounds; either way the checkpoint really ran."""
    tile = _tile()
    render = _render(tile, TRUTH)
    settings = FineSettings(backend="learned", learned_weights=str(tiny_eloftr), learned_min_score=0.0)
    result = refine_placement(render, tile, _start(), settings, GSD)
    assert result.backend == "learned" and result.requested == "learned"
    assert result.details["learned_matches"] > 0
    assert result.accepted or (result.placement == _start() and result.reason)


def test_missing_checkpoint_is_an_input_error_naming_it(tmp_path):
    with pytest.raises(InputError, match="learned_weights names no folder"):
        KeypointMatcher(tmp_path / "no_such_folder")
    tile = _tile()
    settings = FineSettings(backend="learned", learned_weights=str(tmp_path / "gone"))
    with pytest.raises(InputError, match="gone"):
        refine_placement(_render(tile, TRUTH), tile, _start(), settings, GSD)
