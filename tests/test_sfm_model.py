import numpy as np
import pytest

from wrivinder.errors import InputError
from wrivinder.sfm.model import (
    camera_poses,
    ground_posed_images,
    image_observations,
    load_reconstruction,
    sparse_points,
    view_image_ids,
    write_ground_posed,
)


def test_the_model_s_points_poses_and_tracks_line_up(tiny_sfm):
    out, _ = tiny_sfm
    rec = load_reconstruction(out / "sparse")
    xyz, rgb = sparse_points(rec)
    R, centres = camera_poses(rec)
    tracks = image_observations(rec)
    assert xyz.shape == rgb.shape and len(xyz) == len(rec.points3D) and 0 <= rgb.min() and rgb.max() <= 1
    assert R.shape == (len(centres), 3, 3) and len(tracks) == len(centres) == len(rec.reg_image_ids())
    obs = tracks[0]
    seen = xyz[obs.point_index]  # each observation projects near its pixel
    cam = obs.cam_from_world @ np.c_[seen, np.ones(len(seen))].T
    camera = rec.cameras[rec.image(sorted(rec.reg_image_ids())[0]).camera_id]
    pixels = np.array([camera.img_from_cam(c) for c in cam.T])
    assert np.median(np.linalg.norm(pixels - obs.xy, axis=1)) < 2.0


def test_a_folder_without_a_model_says_to_run_the_sfm_stage(tmp_path):
    with pytest.raises(InputError, match="run the sfm stage first"):
        load_reconstruction(tmp_path)


def test_photos_posed_on_the_ground_are_not_views_to_build_the_scene_from(tiny_sfm, tmp_path):
    out, _ = tiny_sfm
    rec = load_reconstruction(out / "sparse")
    assert ground_posed_images(out / "sparse") == frozenset()  # the mapper registered every photo
    write_ground_posed(tmp_path, ["IMG_0003.jpg", "IMG_0007.jpg"])
    leave_out = ground_posed_images(tmp_path)
    views = [rec.image(i).name for i in view_image_ids(rec, leave_out)]
    assert len(views) == 10 and views == sorted(views) and not leave_out & set(views)
