from wrivinder.handoff.sfm_json import SfmJson
from wrivinder.io import write_json


def test_a_single_model_report_reads_as_one_geolocated_model(tmp_path):
    write_json(tmp_path / "sfm.json", {"images_given": 12, "images_registered": 11})
    sfm = SfmJson.read(tmp_path / "sfm.json")
    assert sfm.geolocated_models() == [0] and sfm.models_found == [11] and sfm.cross_model_pairs == []
    assert sfm.ground_posed == frozenset()  # written before the ground resection: none


def test_the_models_that_are_geolocated(tmp_path):
    models = [{"model": 0, "images_registered": 90, "geolocated": True},
              {"model": 1, "images_registered": 4, "geolocated": False},
              {"model": 2, "images_registered": 30, "geolocated": True}]
    write_json(tmp_path / "sfm.json", {"images_given": 150, "images_registered": 90, "models": models,
                                       "models_found": [90, 30, 4], "min_model_images": 10})
    assert SfmJson.read(tmp_path / "sfm.json").geolocated_models() == [0, 2]


def test_the_photos_posed_on_the_ground(tmp_path):
    write_json(tmp_path / "sfm.json", {"images_given": 150, "images_registered": 139, "ground_posed": [
        {"image": "IMG_0010.jpg", "model": 0, "inliers": 110}, {"image": "IMG_0027.jpg", "model": 0, "inliers": 237}]})
    assert SfmJson.read(tmp_path / "sfm.json").ground_posed == {"IMG_0010.jpg", "IMG_0027.jpg"}
