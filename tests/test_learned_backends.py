"""Learned backends (ground segmentation, monocular metric depth): label mapping, voting,
the depth-scale estimator, and the loaders on tiny random-weight checkpoints made here
(nothing is downloaded). Without weights the default path is unchanged."""

import cv2
import numpy as np
import pycolmap
import pytest
import torch
from test_zenith_vertical import _angle, _world

from wrivinder.config import mono_depth_enabled, segmentation_needs_photos, workflow_settings
from wrivinder.errors import InputError
from wrivinder.metric.depth import DepthEstimator, depth_pairs
from wrivinder.metric.footprint import estimate_scale
from wrivinder.metric.settings import MetricSettings
from wrivinder.scale import scale_from_depth_pairs
from wrivinder.sfm.model import image_observations, sparse_points
from wrivinder.zenith import stage
from wrivinder.zenith.segment import (
    GroundLabels,
    Segmenter,
    ground_label_ids,
    label_points,
    majority_vote,
    normalise_label,
    segment_ground,
)
from wrivinder.zenith.settings import SegmentationSettings, ZenithSettings
from wrivinder.zenith.vertical import find_vertical

W, H, F = 200, 100, 100.0
LABELS = {0: "road", 1: "sky", 2: "grass-merged", 3: "building-other-merged"}


# ---------------------------------------------------------------- helpers: tiny scene, tiny models

def _tiny_scene(root):
    """Three identity-rotation cameras 0.2 apart in x facing +z; points with x < 0 on the
    plane z = 4, x > 0 on z = 8 (left half of every photo near, right half far); photos on disk."""
    rng = np.random.default_rng(0)
    left = np.c_[rng.uniform(-3, -0.6, 40), rng.uniform(-1.5, 1.5, 40), np.full(40, 4.0)]
    right = np.c_[rng.uniform(1.2, 6, 40), rng.uniform(-3, 3, 40), np.full(40, 8.0)]
    X = np.vstack([left, right])
    rec = pycolmap.Reconstruction()
    rec.add_camera_with_trivial_rig(pycolmap.Camera.create_from_model_name(1, "SIMPLE_PINHOLE", F, W, H))
    (root / "images").mkdir(parents=True)
    for i in range(3):
        t = np.array([0.2 * (i - 1), 0.0, 0.0])
        Xc = X + t
        uv = Xc[:, :2] / Xc[:, 2:] * F + [W / 2, H / 2]
        rec.add_image_with_trivial_frame(pycolmap.Image(name=f"im{i}.png", keypoints=uv, camera_id=1, image_id=i + 1),
                                         pycolmap.Rigid3d(pycolmap.Rotation3d(np.eye(3)), t))
        cv2.imwrite(str(root / "images" / f"im{i}.png"), rng.integers(0, 255, (H, W, 3), dtype=np.uint8))
    for k in range(len(X)):
        track = pycolmap.Track()
        for i in range(3):
            track.add_element(i + 1, k)
        rec.add_point3D(X[k], track)
    (root / "sparse").mkdir()
    rec.write(root / "sparse")
    return rec


def _tiny_segformer(folder):
    pytest.importorskip("transformers")
    from transformers import SegformerConfig, SegformerForSemanticSegmentation, SegformerImageProcessor

    torch.manual_seed(0)
    config = SegformerConfig(num_labels=4, id2label=LABELS, label2id={v: k for k, v in LABELS.items()},
                             hidden_sizes=[8, 16, 16, 16], depths=[1, 1, 1, 1], num_attention_heads=[1, 1, 1, 1],
                             decoder_hidden_size=16)
    SegformerForSemanticSegmentation(config).save_pretrained(folder)
    SegformerImageProcessor(size={"height": 64, "width": 64}).save_pretrained(folder)
    return folder


def _tiny_dpt(folder, depth_m=3.0):
    """A tiny random DPT whose last layer is set to predict ``depth_m`` everywhere."""
    pytest.importorskip("transformers")
    from transformers import DPTConfig, DPTForDepthEstimation, DPTImageProcessor

    torch.manual_seed(0)
    config = DPTConfig(hidden_size=16, num_hidden_layers=4, num_attention_heads=1, intermediate_size=16,
                       image_size=32, patch_size=8, neck_hidden_sizes=[8, 8, 8, 8], fusion_hidden_size=8,
                       backbone_out_indices=[0, 1, 2, 3], reassemble_factors=[4, 2, 1, 0.5])
    model = DPTForDepthEstimation(config)
    last = [m for m in model.head.modules() if isinstance(m, torch.nn.Conv2d)][-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.fill_(depth_m)
    model.save_pretrained(folder)
    DPTImageProcessor(size={"height": 32, "width": 32}, keep_aspect_ratio=False).save_pretrained(folder)
    return folder


# ---------------------------------------------------------------- label mapping and voting

def test_label_names_map_to_ground_in_their_variants():
    assert normalise_label("Ground_Other") == normalise_label("ground other") == normalise_label("ground-other")
    assert normalise_label("pavement-merged") == "pavement"
    id2label = {0: "road", 1: "sky", 2: "grass-merged", 3: "building-other-merged", 4: "Floor-Marble",
                5: "floor_wood", 6: "wall-stone", 7: "playingfield", 8: "Playing Field", 9: "dirt-merged",
                10: "ceiling-tile", 11: "Sidewalk", 12: "person", 13: "platform", 14: "bridge", 15: "tree-merged"}
    assert ground_label_ids(id2label) == {0, 2, 4, 5, 7, 8, 9, 11, 13, 14}
    assert ground_label_ids(id2label, ground_classes=["Tree"]) == {15}


def test_majority_vote_over_observations():
    #                 point: 0  0  0  1  1  2  2  2  2  (3 unobserved)
    point = np.array([0, 0, 0, 1, 1, 2, 2, 2, 2])
    label = np.array([5, 2, 5, 7, 3, 1, 1, 4, 4])
    winner, share = majority_vote(point, label, 4)
    assert winner.tolist() == [5, 3, 1, -1]  # ties (points 1 and 2) go to the lower class id
    np.testing.assert_allclose(share, [2 / 3, 0.5, 0.5, 0.0])
    assert majority_vote([], [], 2)[0].tolist() == [-1, -1]


def test_point_labels_from_segmentation_maps(tmp_path):
    rec = _tiny_scene(tmp_path)
    xyz, _ = sparse_points(rec)
    def half(rgb):  # class 0 on the left half of the photo, 1 on the right
        return np.where(np.arange(rgb.shape[1]) < rgb.shape[1] // 2, 0, 1)[None].repeat(rgb.shape[0], 0)

    labels, share, photos = label_points(image_observations(rec), tmp_path / "images", half, len(xyz), downscale=2)
    assert photos == 3 and (share == 1).all()
    np.testing.assert_array_equal(labels, np.where(xyz[:, 0] < 0, 0, 1))  # near plane left, far plane right


# ---------------------------------------------------------------- depth scale (pure numpy)

def test_depth_scale_with_outliers_is_recovered():
    rng = np.random.default_rng(3)
    pairs = []
    for i in range(12):
        z = rng.uniform(0.5, 6.0, 150)  # SfM depths, model units
        d = 2.5 * z * rng.normal(1, 0.03, z.size)  # predicted metres
        bad = rng.random(z.size) < 0.2
        d[bad] = rng.uniform(0.2, 40, bad.sum())
        pairs.append((f"im{i}", z, d))
    pairs.append(("few", np.ones(5), np.ones(5)))  # under min_pairs: left out
    est = scale_from_depth_pairs(pairs, np.random.default_rng(0))
    assert est.method == "mono_depth" and est.metres_per_unit == pytest.approx(2.5, rel=0.01)
    assert 0.7 * est.total < est.inliers < 0.9 * est.total and est.total == 12 * 150
    assert len(est.details["photos"]) == 12 and est.spread < 0.02
    assert est.as_dict()["details"]["chosen_image"].startswith("im")
    with pytest.raises(ValueError, match="monocular-depth"):
        scale_from_depth_pairs([("x", np.ones(3), np.ones(3))], np.random.default_rng(0))


def test_depth_pairs_read_the_map_at_the_observations(tmp_path):
    rec = _tiny_scene(tmp_path)
    xyz, _ = sparse_points(rec)
    def truth(rgb):  # 2.5 m per unit: the near plane (left) at 10 m, the far one at 20 m
        return np.where(np.arange(rgb.shape[1]) < rgb.shape[1] // 2, 10.0, 20.0)[None].repeat(rgb.shape[0], 0)

    pairs = depth_pairs(image_observations(rec), xyz, tmp_path / "images", truth, downscale=2)
    for _, z, d in pairs:
        np.testing.assert_allclose(d, 2.5 * z)  # z is 4 on the left and 8 on the right
    est = scale_from_depth_pairs(pairs, np.random.default_rng(0), min_pairs=10)
    assert est.metres_per_unit == pytest.approx(2.5) and est.inliers == est.total


# ---------------------------------------------------------------- loaders on tiny checkpoints

def test_tiny_segformer_loads_from_disk_and_labels_the_points(tmp_path):
    rec = _tiny_scene(tmp_path)
    weights = _tiny_segformer(tmp_path / "seg")
    segmenter = Segmenter(weights)
    classes = segmenter(np.zeros((48, 80, 3), np.uint8))
    assert classes.shape == (48, 80) and set(np.unique(classes)) <= set(LABELS)
    xyz, _ = sparse_points(rec)
    result = segment_ground(SegmentationSettings("learned", str(weights)), rec, tmp_path / "images", len(xyz))
    assert result.backend == "learned" and result.mask.shape == (len(xyz),)
    assert result.report["photos"] == 3 and result.report["labelled_points"] == len(xyz)
    assert set(result.report["ground_classes"]) == {"road", "grass-merged"}


def test_tiny_mask2former_loads_through_universal_segmentation(tmp_path):
    pytest.importorskip("transformers")
    from transformers import (
        Mask2FormerConfig,
        Mask2FormerForUniversalSegmentation,
        Mask2FormerImageProcessor,
        SwinConfig,
    )

    torch.manual_seed(0)
    backbone = SwinConfig(image_size=64, patch_size=4, embed_dim=8, depths=[1, 1, 1, 1], num_heads=[1, 1, 1, 1],
                          window_size=4, out_features=["stage1", "stage2", "stage3", "stage4"])
    config = Mask2FormerConfig(backbone_config=backbone, num_labels=3, id2label=dict(list(LABELS.items())[:3]),
                               hidden_dim=32, num_queries=4, encoder_layers=1, decoder_layers=2, feature_size=32,
                               mask_feature_size=32, dim_feedforward=32, num_attention_heads=2,
                               encoder_feedforward_dim=32)
    Mask2FormerForUniversalSegmentation(config).save_pretrained(tmp_path / "m2f")
    Mask2FormerImageProcessor(size={"height": 64, "width": 64}).save_pretrained(tmp_path / "m2f")
    segmenter = Segmenter(tmp_path / "m2f")
    classes = segmenter(np.zeros((48, 80, 3), np.uint8))
    assert type(segmenter.model).__name__ == "Mask2FormerForUniversalSegmentation"
    assert classes.shape == (48, 80) and set(np.unique(classes)) <= {0, 1, 2}


def test_tiny_depth_model_loads_from_disk_and_gives_a_scale(tmp_path):
    _tiny_scene(tmp_path)  # sparse/ and images/ on disk
    weights = _tiny_dpt(tmp_path / "depth", depth_m=3.0)
    depth = DepthEstimator(weights)(np.zeros((48, 80, 3), np.uint8))
    assert depth.shape == (48, 80) and np.allclose(depth, 3.0, rtol=1e-4)
    settings = MetricSettings(backend="mono_depth", depth_weights=str(weights), depth_min_pairs=10)
    est = estimate_scale([], settings, tmp_path / "sparse", tmp_path / "images")
    assert est.method == "mono_depth" and est.details["model"] == "DPTForDepthEstimation"
    # half the points are at z = 4, half at z = 8, all predicted at 3 m: either plane's scale
    assert any(est.metres_per_unit == pytest.approx(s, rel=1e-3) for s in (3 / 4, 3 / 8))


def test_missing_or_broken_weights_are_input_errors_naming_the_folder(tmp_path):
    missing = tmp_path / "no_such_checkpoint"
    for load in (Segmenter, DepthEstimator):
        with pytest.raises(InputError) as err:
            load(missing)
        assert err.value.path == str(missing)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(InputError, match="config.json"):
        Segmenter(empty)
    broken = _tiny_segformer(tmp_path / "broken")
    (broken / "model.safetensors").write_bytes(b"not a safetensors file")
    with pytest.raises(InputError, match="weights cannot be loaded") as err:
        Segmenter(broken)
    assert err.value.path == str(broken)
    with pytest.raises(InputError, match="not one AutoModelForDepthEstimation"):
        DepthEstimator(_tiny_segformer(tmp_path / "seg"))  # a segmentation checkpoint is no depth model
    with pytest.raises(InputError):
        segment_ground(SegmentationSettings("learned", str(missing)), _tiny_scene(tmp_path / "scene"),
                       tmp_path / "scene" / "images", 80)


# ---------------------------------------------------------------- the ground with and without labels

def test_learned_labels_are_intersected_with_the_plane_band():
    points, centres, R, up, n_ground, _ = _world()
    rng = np.random.default_rng(5)
    curb = points[:200] + 0.37 * 0.06 * up + rng.normal(0, 0.001, (200, 3))  # 6 cm up: in the band
    points = np.vstack([points, curb])
    labelled = np.zeros(len(points), bool)
    labelled[:n_ground] = True
    labelled[n_ground:n_ground + 50] = True  # a few clutter points mislabelled ground
    geometric = find_vertical(points, centres, R, np.random.default_rng(1))
    learned = find_vertical(points, centres, R, np.random.default_rng(1), semantic=labelled)
    assert geometric.ground_mask[-200:].mean() > 0.9  # the plane alone takes the curb for ground
    assert not learned.ground_mask[-200:].any() and not (learned.ground_mask & ~labelled).any()
    assert learned.ground_mask[:n_ground].mean() > 0.95 and not learned.ground_mask[n_ground:n_ground + 50].any()
    assert _angle(learned.up, up) < 0.3


def test_without_weights_the_default_path_is_unchanged(config, monkeypatch):
    points, centres, R, _, _, _ = _world()
    # the default config selects no learned backend: the rules read no photos for them
    settings = workflow_settings(config)
    assert settings.zenith.segmentation == SegmentationSettings() and settings.metric.backend == "camera_height"
    assert not segmentation_needs_photos(settings) and not mono_depth_enabled(settings)
    before = find_vertical(points, centres, R, np.random.default_rng(0))
    for seg in (SegmentationSettings(), SegmentationSettings(backend="learned")):  # learned, no weights
        vertical, report = stage.find_ground(None, points, centres, R, None, ZenithSettings(segmentation=seg))
        np.testing.assert_array_equal(vertical.up, before.up)
        np.testing.assert_array_equal(vertical.ground_mask, before.ground_mask)
        assert report["backend"] == "geometric" and report["requested"] == seg.backend and report["reason"]
    assert "weights is not set" in report["reason"]
    # learned labels that give no plane: geometric, said so, same result as the default
    monkeypatch.setattr(stage, "segment_ground",
                        lambda *a: GroundLabels("learned", np.zeros(len(points), bool), {"backend": "learned"}))
    vertical, report = stage.find_ground(None, points, centres, R, None, ZenithSettings())
    np.testing.assert_array_equal(vertical.ground_mask, before.ground_mask)
    assert report["backend"] == "geometric" and "no ground plane" in report["reason"]


def test_config_keys_for_the_learned_backends(config):
    with pytest.raises(ValueError, match="metric.depth_weights"):
        workflow_settings({**config, "metric": {**config["metric"], "backend": "mono_depth"}})
    mono = workflow_settings({**config, "metric": {**config["metric"], "backend": "mono_depth", "depth_weights": "/w"}})
    assert mono.metric.depth_weights == "/w" and mono.metric.seed == config["seed"] and mono_depth_enabled(mono)
    learned = workflow_settings({**config, "zenith": {**config["zenith"], "segmentation": {
        "backend": "learned", "weights": "/s", "ground_classes": ["road"]}}})
    assert learned.zenith.segmentation == SegmentationSettings("learned", "/s", 2.0, ("road",))
    assert segmentation_needs_photos(learned)
    with pytest.raises(ValueError, match="mono_depth needs"):
        estimate_scale([], MetricSettings(backend="mono_depth"))


def test_weights_without_the_learned_packages_say_how_to_install_them(tmp_path, monkeypatch):
    import sys

    from wrivinder.checkpoints import require_transformers
    monkeypatch.setitem(sys.modules, "transformers", None)  # as if not installed
    with pytest.raises(InputError, match="requirements-learned.txt"):
        require_transformers(tmp_path, "metric.depth_weights")
