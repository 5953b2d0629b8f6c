"""Photos stored sideways with an EXIF orientation reach SfM upright, as every later stage
(OpenCV) reads them."""

import shutil

import cv2
import numpy as np
import pandas as pd
import pycolmap
import pytest
from PIL import Image

from wrivinder.exif import TAG_ORIENTATION, camera_exif, read_orientation, read_photo_info
from wrivinder.sfm.reconstruct import run_sfm
from wrivinder.sfm.settings import SfmSettings
from wrivinder.sfm.upright import upright_folder
from wrivinder.world2model import camera_centres, world2model

# pixels to store so that EXIF orientation k displays the picture upright (the inverse of each tag)
STORED = {1: lambda a: a, 2: np.fliplr, 3: lambda a: np.rot90(a, 2), 4: np.flipud,
          5: lambda a: np.transpose(a, (1, 0, 2)), 6: lambda a: np.rot90(a, 1),
          7: lambda a: np.rot90(np.transpose(a, (1, 0, 2)), 2), 8: lambda a: np.rot90(a, -1)}


def save_tagged(path, upright_rgb, orientation, exif=None):
    exif = exif if exif is not None else Image.Exif()
    exif[TAG_ORIENTATION] = orientation
    Image.fromarray(np.ascontiguousarray(STORED[orientation](upright_rgb))).save(path, quality=95, exif=exif)


@pytest.mark.parametrize("orientation", range(1, 9))
def test_upright_copy_is_what_opencv_displays(tmp_path, orientation):
    rng = np.random.default_rng(orientation)
    picture = cv2.resize(rng.integers(0, 255, (6, 9, 3), dtype=np.uint8), (90, 60), interpolation=cv2.INTER_CUBIC)
    picture[:10, :20] = 255  # a bright top-left corner: any wrong turn moves it
    save_tagged(tmp_path / "p.jpg", picture, orientation, camera_exif(80.0, 90, 60, "acme", "phone"))
    folder, turned = upright_folder(tmp_path, ["p.jpg"], tmp_path / "upright")
    assert turned == ([] if orientation == 1 else ["p.jpg"])
    assert folder == (tmp_path if orientation == 1 else tmp_path / "upright")
    copy = cv2.imread(str(folder / "p.jpg"))[..., ::-1]
    assert copy.shape == picture.shape
    assert np.abs(copy.astype(int) - picture).mean() < 3
    assert np.abs(copy.astype(int) - cv2.imread(str(tmp_path / "p.jpg"))[..., ::-1]).mean() < 3
    assert read_orientation(folder / "p.jpg") == 1
    info = read_photo_info(tmp_path / "p.jpg")
    assert (info.width, info.height) == (90, 60) and info.focal_px == pytest.approx(80.0, rel=1e-3)
    assert read_photo_info(folder / "p.jpg").focal_px == pytest.approx(80.0, rel=1e-3)


def test_sideways_photos_register_like_upright_ones(tiny_scene, tmp_path):
    """Four of the tiny scene's photos stored as a phone stores a portrait shot (pixels turned,
    Orientation 6): all photos still register, into one camera, as accurately."""
    images = tmp_path / "images"
    shutil.copytree(tiny_scene / "images", images)
    names = sorted(p.name for p in images.iterdir())
    for name in names[::3]:
        with Image.open(images / name) as im:
            exif, picture = im.getexif(), np.asarray(im.convert("RGB"))
            exif.get_ifd(0x8769)
        save_tagged(images / name, picture, 6, exif)
    report = run_sfm(images, tmp_path / "out" / "sparse", tmp_path / "out" / "sfm.json", SfmSettings(threads=1))
    assert report["exif_turned"] == names[::3]
    assert report["images_registered"] == 12 and len(report["cameras"]) == 1
    rec = pycolmap.Reconstruction(tmp_path / "out" / "sparse")
    result = world2model(camera_centres(rec), pd.read_csv(tiny_scene / "cameras_gt.csv"), 12, max_error_m=1.0)
    assert result.p67_m < 0.05
    assert not any(p.name.startswith(".sfm-") for p in (tmp_path / "out").iterdir())  # scratch copies removed
    assert read_orientation(images / names[0]) == 6  # the input photos are left as they were
