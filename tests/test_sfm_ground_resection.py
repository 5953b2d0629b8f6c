"""Left-out photos posed on the ground their registered neighbours see: exact geometry built
in memory, and photos of the tiny scene taken out of its model and posed back."""

import shutil

import numpy as np
import pycolmap
import pytest
from ground_helpers import ground, surface_scene
from scipy.spatial.transform import Rotation

from wrivinder.sfm.ground_plane import ground_patch, model_up
from wrivinder.sfm.ground_resection import correspondences, epipolar_agreement, pose_from_ground, pose_left_out
from wrivinder.sfm.matching import MIN_VERIFIED_INLIERS
from wrivinder.sfm.reconstruct import pose_redetected
from wrivinder.sfm.settings import SfmSettings


def test_a_photo_that_sees_only_untriangulated_ground_is_posed_on_it():
    rng = np.random.default_rng(0)
    rec, true_pose, left_pixels, matches = surface_scene(ground, rng)
    patch = ground_patch(rec, 1, [2], model_up(rec, rng), rng)  # its own checks: test_sfm_ground_plane.py
    corr = correspondences(rec, [(1, matches)], lambda image_id: patch)
    assert len(corr.keypoints) > 0.8 * len(matches) and (corr.point_ids < 0).all()  # none was a model point
    pose, inliers = pose_from_ground(left_pixels[corr.keypoints], corr.points, rec.cameras[1], 15)
    centre = -pose.rotation.matrix().T @ pose.translation
    true_centre = -true_pose.rotation.matrix().T @ true_pose.translation
    assert np.linalg.norm(centre - true_centre) < 0.02 and inliers.mean() > 0.95


def test_too_few_correspondences_pose_nothing():
    rng = np.random.default_rng(2)
    rec, _, left_pixels, matches = surface_scene(ground, rng)
    patch = ground_patch(rec, 1, [2], model_up(rec, rng), rng)
    corr = correspondences(rec, [(1, matches[:10])], lambda image_id: patch)
    assert pose_from_ground(left_pixels[corr.keypoints], corr.points, rec.cameras[1], 15) is None


@pytest.mark.parametrize("name", ["IMG_0001.jpg", "IMG_0006.jpg", "IMG_0012.jpg"])
def test_a_photo_taken_out_of_the_tiny_model_is_posed_back_where_it_was(tiny_run, name):
    run, work = tiny_run
    model = pycolmap.Reconstruction(run.models[0])
    image = model.find_image_with_name(name)
    image_id, before = image.image_id, image.projection_center()
    for point_id in {p.point3D_id for p in image.points2D if p.has_point3D()}:
        model.delete_point3D(point_id)  # its ground is now seen by one registered photo at most
    model.deregister_frame(image.frame_id)
    leaves = pose_left_out([model], work / "database.db", MIN_VERIFIED_INLIERS, 15, 5, 0)
    assert [leaf.image for leaf in leaves] == [name]
    assert leaves[0].cast_on_ground > 0.5 * leaves[0].correspondences  # posed on cast ground, not old points
    spacing = np.median([np.linalg.norm(model.image(i).projection_center() - before)
                         for i in model.reg_image_ids() if i != image_id])
    assert np.linalg.norm(model.image(image_id).projection_center() - before) < 0.01 * spacing
    assert model.num_reg_images() == 12


def test_a_complete_model_is_left_as_it_is(tiny_run):
    run, work = tiny_run
    model = pycolmap.Reconstruction(run.models[0])
    points = model.num_points3D()
    assert pose_left_out([model], work / "database.db", MIN_VERIFIED_INLIERS, 15, 5, 0) == []
    assert model.num_points3D() == points and model.num_reg_images() == 12


def test_a_pose_that_breaks_its_pairs_epipolar_geometry_is_told_apart_but_not_one_moved_along_the_baseline():
    rng = np.random.default_rng(6)
    rec, true_pose, left_pixels, matches = surface_scene(ground, rng)
    camera, neighbour = rec.cameras[1], rec.image(1)
    neighbour_xy = np.array([neighbour.points2D[int(k)].xy for k in matches[:, 0]])
    xy = left_pixels[matches[:, 1]]
    agreement = lambda pose: epipolar_agreement(pose, neighbour.cam_from_world(), camera, xy, camera,  # noqa: E731
                                                neighbour_xy)
    assert agreement(true_pose) == 1.0
    turned = pycolmap.Rigid3d(pycolmap.Rotation3d(Rotation.from_euler("z", 5, degrees=True).as_matrix()),
                              np.zeros(3)) * true_pose
    assert agreement(turned) < 0.2
    centre, neighbour_centre = true_pose.inverse().translation, neighbour.projection_center()
    farther = neighbour_centre + 2 * (centre - neighbour_centre)  # twice as far along the same baseline
    moved = pycolmap.Rigid3d(true_pose.rotation, -true_pose.rotation.matrix() @ farther)
    assert agreement(moved) == 1.0  # the distance is the cast ground's to give; hence the stronger pairs too


def test_a_photo_taken_out_of_the_tiny_model_is_posed_back_on_its_features_extracted_again(tiny_run, tiny_scene,
                                                                                           tmp_path):
    run, work = tiny_run
    shutil.copy(work / "database.db", tmp_path / "database.db")  # the fixture's database stays as it is
    model = pycolmap.Reconstruction(run.models[0])
    image = model.find_image_with_name("IMG_0006.jpg")
    image_id, before = image.image_id, image.projection_center()
    for point_id in {p.point3D_id for p in image.points2D if p.has_point3D()}:
        model.delete_point3D(point_id)
    model.deregister_frame(image.frame_id)
    seconds = {}
    leaves = pose_redetected([model], tmp_path / "database.db", tiny_scene / "images", run.names, tmp_path,
                              SfmSettings(threads=1), seconds, [])
    assert [(leaf.image, leaf.redetected) for leaf in leaves] == [("IMG_0006.jpg", True)] and seconds
    db = pycolmap.Database.open(str(tmp_path / "database.db"))
    keypoints = db.num_keypoints_for_image(image_id)
    db.close()
    assert len(model.image(image_id).points2D) == keypoints  # its new, denser keypoints, not the old ones
    spacing = np.median([np.linalg.norm(model.image(i).projection_center() - before)
                         for i in model.reg_image_ids() if i != image_id])
    assert np.linalg.norm(model.image(image_id).projection_center() - before) < 0.01 * spacing
