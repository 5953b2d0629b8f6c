"""Each bad input gets an InputError naming the file and the problem."""

import shutil

import numpy as np
import pandas as pd
import pytest
import rasterio
from PIL import Image
from rasterio.transform import from_origin

from wrivinder.errors import InputError
from wrivinder.scene import check_images, load_ground_truth, validate_scene


def _photos(folder, n, size=(64, 48)):
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    for i in range(n):
        Image.fromarray(rng.integers(0, 255, (size[1], size[0], 3), dtype=np.uint8)).save(folder / f"p{i}.jpg")
    return sorted(p.name for p in folder.iterdir())


def _tiff(path, bands=3, crs="EPSG:32616", size=64):
    kw = dict(driver="GTiff", width=size, height=size, count=bands, dtype="uint8",
              transform=from_origin(600000, 4322000, 0.5, 0.5))
    if crs:
        kw["crs"] = crs
    with rasterio.open(path, "w", **kw) as ds:
        ds.write(np.full((bands, size, size), 100, np.uint8))


def test_missing_images_folder(tmp_path):
    with pytest.raises(InputError, match="no images folder") as err:
        check_images(tmp_path / "images", 3)
    assert str(tmp_path / "images") in str(err.value)


def test_too_few_images(tmp_path):
    _photos(tmp_path / "images", 2)
    with pytest.raises(InputError, match="2 photos found, at least 3"):
        check_images(tmp_path / "images", 3)


def test_corrupt_image_is_named(tmp_path):
    _photos(tmp_path / "images", 3)
    (tmp_path / "images" / "p1.jpg").write_bytes(b"\xff\xd8\xff garbage")
    with pytest.raises(InputError, match="p1.jpg: not a readable image"):
        check_images(tmp_path / "images", 3)


@pytest.mark.parametrize("csv, problem", [
    ("image,lat,lon\np0.jpg,1,2\n", "missing column"),
    ("image,lat,lon,alt\np0.jpg,95,2,0\n", "lat outside"),
    ("image,lat,lon,alt\np0.jpg,1,x,0\n", "lon is not a finite number"),
    ("image,lat,lon,alt\nnope.jpg,1,2,0\n", "name no photo"),
    ("image,lat,lon,alt\np0.jpg,1,2,0\np0.jpg,1,2,0\n", "more than once"),
])
def test_bad_ground_truth(tmp_path, csv, problem):
    (tmp_path / "cameras_gt.csv").write_text(csv)
    with pytest.raises(InputError, match=problem):
        load_ground_truth(tmp_path / "cameras_gt.csv", ["p0.jpg", "p1.jpg"])


def test_tile_that_does_not_cover_the_scene(tmp_path):
    _photos(tmp_path / "images", 3)
    _tiff(tmp_path / "satellite.tif")  # near 39.0N 85.8W
    pd.DataFrame({"image": ["p0.jpg"], "lat": [55.7], "lon": [13.2], "alt": [0.0]}).to_csv(tmp_path / "cameras_gt.csv")
    with pytest.raises(InputError, match="does not cover the scene"):
        validate_scene(tmp_path, 3)


def test_valid_synthetic_scene_passes(tiny_scene, tmp_path):
    summary = validate_scene(tiny_scene, 3)
    assert summary["images"] == 12 and summary["ground_truth_rows"] == 12
    assert summary["gsd_m"] == pytest.approx([0.5, 0.5], rel=1e-2)
    broken = tmp_path / "copy"
    shutil.copytree(tiny_scene, broken)
    (broken / "satellite.tif").unlink()
    with pytest.raises(InputError, match="satellite tile not found"):
        validate_scene(broken, 3)


def test_camera_height_comes_from_scene_yaml_else_none(tmp_path):
    _photos(tmp_path / "images", 3)
    assert validate_scene(tmp_path, 3, need_satellite=False)["camera_height"] is None
    (tmp_path / "scene.yaml").write_text("camera_height_m: 50\n")
    said = validate_scene(tmp_path, 3, need_satellite=False)["camera_height"]
    assert said == {"camera_height_m": 50.0, "source": "scene.yaml camera_height_m"}
    (tmp_path / "scene.yaml").write_text("camera_height_m: high\n")
    with pytest.raises(InputError, match="scene.yaml.*positive number"):
        validate_scene(tmp_path, 3, need_satellite=False)


def test_photos_whose_gps_lies_off_the_tile_are_named(tmp_path):
    from wrivinder.exif import GPS_IFD
    _photos(tmp_path / "images", 3)
    _tiff(tmp_path / "satellite.tif")  # near 39.0N 85.8W
    assert validate_scene(tmp_path, 3)["photo_gps_off_tile"] == []  # no GPS: nothing to say
    exif = Image.Exif()
    exif.get_ifd(GPS_IFD).update({1: "N", 2: (55.0, 42.0, 0.0), 3: "E", 4: (13.0, 12.0, 0.0)})  # Lund
    Image.fromarray(np.zeros((48, 64, 3), np.uint8)).save(tmp_path / "images" / "p1.jpg", exif=exif)
    assert validate_scene(tmp_path, 3)["photo_gps_off_tile"] == ["p1.jpg"]
