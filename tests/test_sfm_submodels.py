"""The models beside the largest: which are written to be geolocated on their own, and the
verified photo pairs that link models (read back from the SfM database)."""

import pycolmap
from helpers import reconstruction_with_centres

from wrivinder.sfm.model import ground_posed_images
from wrivinder.sfm.reconstruct import reconstruct
from wrivinder.sfm.settings import SfmSettings
from wrivinder.sfm.submodels import (
    MAX_PAIRS_PER_MODEL_PAIR,
    cross_model_pairs,
    model_image_names,
    models_to_geolocate,
    write_submodels,
)


def _model(names):
    return reconstruction_with_centres({n: (float(i), 0.0, 0.0) for i, n in enumerate(names)})


def test_only_models_beside_the_largest_with_enough_photos_are_written(tmp_path):
    models = [_model([f"a{i}" for i in range(8)]), _model(["b0", "b1", "b2"]), _model([f"c{i}" for i in range(5)])]
    chosen = models_to_geolocate(models, min_images=4)
    assert chosen == [0, 2]
    write_submodels(models, chosen, tmp_path / "submodels", {2: ["c4"]})
    assert sorted(p.name for p in (tmp_path / "submodels").iterdir()) == ["2"]
    assert model_image_names(pycolmap.Reconstruction(tmp_path / "submodels" / "2")) == [f"c{i}" for i in range(5)]
    assert ground_posed_images(tmp_path / "submodels" / "2") == {"c4"}  # travels with the model
    overlapping = [models[0], _model(["a5", "a6", "a7", "d0", "d1"]), _model(["e0", "e1", "e2", "e3"])]
    assert models_to_geolocate(overlapping, min_images=4) == [0, 2]  # model 1 adds only 2 new photos
    write_submodels(models, [0], tmp_path / "none", {})
    assert (tmp_path / "none").is_dir() and not list((tmp_path / "none").iterdir())


def test_pairs_verified_across_models_come_from_the_database(tiny_scene, tmp_path):
    run = reconstruct(tiny_scene / "images", tmp_path, SfmSettings(threads=1))
    names = run.names
    split = [_model(names[:7]), _model(names[5:])]  # photos 5 and 6 in both (COLMAP's mapper can do that)
    pairs = cross_model_pairs(tmp_path / "database.db", split)
    shared = [p for p in pairs if p.get("shared")]
    assert [p["images"] for p in shared] == [[names[5], names[5]], [names[6], names[6]]]
    pairs = [p for p in pairs if not p.get("shared")]
    assert 0 < len(pairs) <= MAX_PAIRS_PER_MODEL_PAIR
    db = pycolmap.Database.open(str(tmp_path / "database.db"))
    ids = {img.name: img.image_id for img in db.read_all_images()}
    for pair in pairs:
        a, b = pair["images"]
        assert pair["models"] == [0, 1] and a in names[:7] and b in names[5:] and a != b
        assert pair["inliers"] == db.read_two_view_geometry(ids[a], ids[b]).inlier_matches.shape[0]
    db.close()
    assert [p["inliers"] for p in pairs] == sorted((p["inliers"] for p in pairs), reverse=True)
    # the real run found one model: no pair crosses models
    assert run.cross_pairs == [] and len(run.models) == 1
