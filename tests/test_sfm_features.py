"""Feature extraction: affine-adapted SIFT frames when asked for."""

import numpy as np
import pycolmap

from wrivinder.sfm.features import extract


def _frames(database) -> np.ndarray:
    db = pycolmap.Database.open(str(database))
    frames = np.vstack([np.asarray(db.read_keypoints(image.image_id)) for image in db.read_all_images()])
    db.close()
    return frames  # x, y, a11, a12, a21, a22


def test_affine_shape_gives_sheared_frames(tiny_scene, tmp_path):
    names = sorted(p.name for p in (tiny_scene / "images").iterdir())[:2]
    for affine in (False, True):
        database = tmp_path / f"affine_{affine}.db"
        extract(database, tiny_scene / "images", names, "SIMPLE_RADIAL", 640, 2000, 1, affine_shape=affine)
        a = _frames(database)[:, 2:]
        # a similarity frame has a11 == a22 and a12 == -a21; an affine one generally not
        sheared = (np.abs(a[:, 0] - a[:, 3]) + np.abs(a[:, 1] + a[:, 2])) > 1e-3 * np.abs(a).max(axis=1)
        if affine:
            assert sheared.mean() > 0.5
        else:
            assert sheared.mean() < 0.01
