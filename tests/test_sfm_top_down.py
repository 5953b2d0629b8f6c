"""Top-down views of the ground: their geometry on a plane built in memory, their matching on a
texture and its turned copy, and a photo of the tiny scene taken out of its model and posed back."""

from types import SimpleNamespace

import cv2
import numpy as np
import pycolmap
import pytest
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from wrivinder.sfm.left_out_features import match_counts
from wrivinder.sfm.settings import SfmSettings
from wrivinder.sfm.top_down import (
    MIN_VIEW_MATCHES,
    OFF_GROUND_PX,
    GroundFrame,
    Neighbour,
    ViewFeatures,
    ViewGrid,
    draw_view,
    pitch_order,
    pitch_range,
    pose_on_top_down,
    sharing_ground,
    view_matches,
    view_neighbours,
)

CAMERA = pycolmap.Camera.create_from_model_id(1, pycolmap.CameraModelId.SIMPLE_RADIAL, 500.0, 640, 480)


def _texture(size: int, seed: int) -> np.ndarray:
    """Blurred noise at two scales: grain that SIFT finds, like asphalt's."""
    rng = np.random.default_rng(seed)
    coarse = cv2.resize(rng.random((size // 8, size // 8)).astype(np.float32), (size, size))
    fine = cv2.GaussianBlur(rng.random((size, size)).astype(np.float32), (0, 0), 1.5)
    return cv2.normalize(0.6 * coarse + 0.4 * fine, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)


def test_a_pitched_frame_sees_the_ground_ahead_where_its_pose_puts_it():
    frame = GroundFrame.of_pitch(-20.0, 1.6)
    assert frame.pitch_deg() == pytest.approx(-20.0)
    ahead = 1.6 / np.tan(np.radians(20.0))  # the ground point on the optical axis
    assert frame.photo_xy(CAMERA, [[0.0, ahead]])[0] == pytest.approx([320.0, 240.0], abs=1e-6)
    assert np.isnan(frame.photo_xy(CAMERA, [[0.0, -1.0]])).all()  # behind the camera
    # the same camera posed in a world whose up is z: of_pose recovers the frame
    cam_from_world = frame.cam_from_local  # local = world here
    posed = GroundFrame.of_pose(cam_from_world, np.array([0, 0, 1.6]), np.array([0, 0, 1.0]), 1.6)
    assert posed.cam_from_local == pytest.approx(frame.cam_from_local)
    assert posed.world([[0.0, ahead]])[0] == pytest.approx([0.0, ahead, 0.0])
    assert posed.normal == pytest.approx([0, 0, 1.0])


def test_a_turned_camera_draws_the_ground_in_its_own_frame():
    """A camera turned 30 degrees about the up and moved: its frame's x, y are its right and ahead."""
    turn = Rotation.from_euler("z", 30, degrees=True).as_matrix()  # local -> world
    level = GroundFrame.of_pitch(-25.0, 1.5)
    centre = np.array([3.0, -2.0, 1.5])
    posed = GroundFrame.of_pose(level.cam_from_local @ turn.T, centre, np.array([0, 0, 1.0]), 1.5)
    assert posed.ahead == pytest.approx(turn @ [0, 1.0, 0]) and posed.right == pytest.approx(turn @ [1.0, 0, 0])
    world = posed.world([[0.5, 4.0]])[0]
    in_cam = posed.cam_from_local @ turn.T @ (world - centre)
    assert np.asarray(CAMERA.img_from_cam(in_cam[None]))[0] == pytest.approx(posed.photo_xy(CAMERA, [[0.5, 4.0]])[0])


def test_a_pixels_ray_meets_the_ground_where_the_frame_draws_it():
    frame = GroundFrame.of_pitch(-20.0, 1.6)
    ground = np.array([[0.0, 4.0], [-2.5, 9.0], [3.0, 1.5]])
    assert frame.ground_of(CAMERA, frame.photo_xy(CAMERA, ground)) == pytest.approx(ground)
    assert np.isnan(frame.ground_of(CAMERA, [[320.0, 0.0]])).all()  # above the horizon at -20 deg
    grid = ViewGrid.for_height(1.6)  # 1-13 m ahead, 9.6 m either side
    assert grid.holds(np.r_[ground, [[0.0, 14.0], [10.0, 4.0], [np.nan, np.nan]]]).tolist() == [
        True, True, True, False, False, False]
    assert grid.ground_xy(grid.view_xy(ground)) == pytest.approx(ground)  # view pixels and back
    assert grid.view_xy([[grid.xs[0], grid.ys[0]]])[0] == pytest.approx([0.0, 0.0])
    turned = GroundFrame.of_pose(frame.cam_from_local, np.array([2.0, -1.0, 1.6]), np.array([0, 0, 1.0]), 1.6)
    assert turned.local(turned.world(ground) + [0, 0, 0.3]) == pytest.approx(ground)  # height dropped


def test_a_neighbours_ground_is_refused_where_its_photo_sees_a_point_off_the_ground():
    """A roof point the neighbour sees at some pixel: ground cast there is not used; ground
    elsewhere, where the photo sees no point off its ground, is."""
    frame = GroundFrame.of_pitch(-20.0, 1.6)
    roof_at, bare = [0.0, 4.0], [1.5, 6.0]
    roof_px = frame.photo_xy(CAMERA, [roof_at])[0] + [0.5 * OFF_GROUND_PX, 0]
    neighbour = Neighbour(1, "n.jpg", frame, None, CAMERA, cKDTree([roof_px]), 0.5)
    assert neighbour.on_ground(np.array([roof_at, bare])).tolist() == [False, True]
    assert Neighbour(1, "n.jpg", frame, None, CAMERA, None, 0.0).on_ground(np.array([roof_at])).tolist() == [True]


def test_a_photo_of_a_textured_ground_is_drawn_back_as_that_texture():
    """A photo rendered from the texture on the ground, then drawn top-down from the same
    frame, is the texture on the grid (where the photo covers it)."""
    height, texture_m = 1.6, 16.0
    texture = _texture(800, 0)  # 16 m square, 2 cm pixels, centred ahead of the camera
    frame = GroundFrame.of_pitch(-30.0, height)
    rays = np.c_[np.asarray(CAMERA.cam_from_img(np.stack(np.meshgrid(np.arange(640) + 0.5, np.arange(480) + 0.5),
                                                         -1).reshape(-1, 2))), np.ones(640 * 480)]
    local = rays @ frame.cam_from_local  # camera -> local directions
    t = height / -local[:, 2]
    hit = t[:, None] * local[:, :2]  # ground x, y
    u = ((hit[:, 0] + texture_m / 2) / texture_m * 800).reshape(480, 640).astype(np.float32) - 0.5
    v = ((texture_m - hit[:, 1]) / texture_m * 800).reshape(480, 640).astype(np.float32) - 0.5
    photo = cv2.remap(texture, u, v, cv2.INTER_LINEAR, borderValue=0)
    grid = ViewGrid.for_height(height)
    view, covered = draw_view(photo, CAMERA, frame, grid)
    gx, gy = np.meshgrid(grid.xs, grid.ys)
    truth = cv2.remap(texture, ((gx + texture_m / 2) / texture_m * 800).astype(np.float32) - 0.5,
                      ((texture_m - gy) / texture_m * 800).astype(np.float32) - 0.5, cv2.INTER_LINEAR)
    inside = covered & (gy < 6.0) & (np.abs(gx) < 7.0)  # near ground, drawn from many photo pixels
    assert inside.sum() > 20000
    assert np.median(np.abs(view[inside].astype(float) - truth[inside])) < 6


def test_views_of_the_same_ground_match_at_their_turn_and_views_of_other_ground_do_not():
    texture = _texture(600, 1)
    covered = np.ones(texture.shape, bool)
    turn = cv2.getRotationMatrix2D((300, 300), 25, 1.0)
    turn[:, 2] += (40, -30)
    turned = cv2.warpAffine(texture, turn, (600, 600))
    turned_covered = cv2.warpAffine(np.ones(texture.shape, np.uint8), turn, (600, 600)) > 0
    a, b = ViewFeatures(texture, covered), ViewFeatures(turned, turned_covered)
    pairs, scale = view_matches(a, b)
    assert len(pairs) > 100 and scale == pytest.approx(1.0, abs=0.01)
    moved = np.c_[a.xy[pairs[:, 0]], np.ones(len(pairs))] @ turn.T
    assert np.median(np.linalg.norm(moved - b.xy[pairs[:, 1]], axis=1)) < 1.0
    other = ViewFeatures(_texture(600, 2), covered)
    assert len(view_matches(a, other)[0]) < MIN_VIEW_MATCHES


def test_a_posed_views_neighbours_are_those_that_see_its_ground():
    """A photo posed at the origin looking along y: a neighbour a step to its right sees its
    ground, one 40 m ahead of it or one looking back from behind it does not; keypoints just
    beyond the photo's ground count within the margin for the pose's error."""
    height = 1.6
    grid, up = ViewGrid.for_height(height), np.array([0, 0, 1.0])
    level = GroundFrame.of_pitch(-20.0, height).cam_from_local
    frame = GroundFrame.of_pose(level, np.array([0, 0, height]), up, height)
    covered = draw_view(np.zeros((480, 640), np.uint8), CAMERA, frame, grid)[1]
    rng = np.random.default_rng(0)
    keypoints = SimpleNamespace(xy=rng.uniform([0, 0], [len(grid.xs), len(grid.ys)], (400, 2)))

    def neighbour(centre, turn_deg=0.0):
        turn = Rotation.from_euler("z", turn_deg, degrees=True).as_matrix()
        posed = GroundFrame.of_pose(level @ turn.T, np.array(centre, float), up, height)
        return Neighbour(1, f"{centre}", posed, keypoints, CAMERA, None, 0.0)

    beside, far, back = neighbour([1.0, 0, height]), neighbour([0, 40.0, height]), neighbour([0, -2.0, height], 180)
    assert sharing_ground([beside, far, back], frame, grid, covered) == [beside]
    # keypoints a metre beyond the ground the photo covers: within the margin
    edge = grid.ys[0] + 1.0  # a metre farther than the view reaches
    just_beyond = SimpleNamespace(xy=np.c_[np.linspace(200, 700, 30), np.full(30, (grid.ys[0] - edge) / grid.pixel)])
    beyond = Neighbour(2, "beyond", frame, just_beyond, CAMERA, None, 0.0)
    assert sharing_ground([beyond], frame, grid, covered) == [beyond]


def test_the_pitches_tried_span_the_models_photos():
    held = np.linspace(-28, -12, 30)
    pitches = pitch_range([GroundFrame.of_pitch(p, 1.6) for p in held])
    assert np.allclose(np.diff(pitches), 6.0) and len(pitches) == 4
    assert np.abs(held[:, None] - pitches[None]).min(axis=1).max() <= 3.0 + 1e-9  # each within half a step


def test_the_pitches_the_neighbours_are_held_at_are_tried_first():
    pitches = [-32.0, -26.0, -20.0, -14.0, -8.0]
    neighbours = [GroundFrame.of_pitch(p, 1.6) for p in (-27.0, -25.5, -13.0)]
    assert pitch_order(pitches, neighbours) == [-26.0, -14.0, -20.0, -32.0, -8.0]
    assert pitch_order(pitches, [])[0] == -20.0  # no neighbour: from the middle outward


def test_neighbours_are_the_nearest_in_capture_order_then_the_strongest_matches():
    names = [f"IMG_{i:04d}.jpg" for i in range(30)]
    registered = set(names) - {"IMG_0010.jpg", "IMG_0011.jpg"}
    counts = {("IMG_0010.jpg", "IMG_0025.jpg"): 40, ("IMG_0003.jpg", "IMG_0010.jpg"): 5}
    near = view_neighbours("IMG_0010.jpg", names, registered, counts, 2, 2)
    assert near == ["IMG_0008.jpg", "IMG_0009.jpg", "IMG_0012.jpg", "IMG_0025.jpg", "IMG_0003.jpg"]
    assert view_neighbours("IMG_0010.jpg", None, registered, counts, 2, 1) == ["IMG_0025.jpg"]


def test_a_complete_model_is_left_as_it_is(tiny_run, tiny_scene):
    run, work = tiny_run
    model = pycolmap.Reconstruction(run.models[0])
    assert pose_on_top_down([model], work / "database.db", tiny_scene / "images", run.names,
                            match_counts(work / "database.db"), SfmSettings(threads=1), 0) == []
    assert model.num_reg_images() == len(run.names)


@pytest.mark.parametrize("name", ["IMG_0003.jpg", "IMG_0008.jpg"])
def test_a_photo_taken_out_of_the_tiny_model_is_posed_back_on_its_neighbours_views(tiny_run, tiny_scene, name):
    run, work = tiny_run
    model = pycolmap.Reconstruction(run.models[0])
    image = model.find_image_with_name(name)
    image_id, before = image.image_id, image.projection_center()
    model.deregister_frame(image.frame_id)
    leaves = pose_on_top_down([model], work / "database.db", tiny_scene / "images", run.names,
                              match_counts(work / "database.db"), SfmSettings(threads=1), 0)
    assert [(leaf.image, leaf.top_down) for leaf in leaves] == [(name, True)]
    assert leaves[0].inliers >= 15 and leaves[0].neighbours
    spacing = np.median([np.linalg.norm(model.image(i).projection_center() - before)
                         for i in model.reg_image_ids() if i != image_id])
    assert np.linalg.norm(model.image(image_id).projection_center() - before) < 0.05 * spacing
    assert model.num_reg_images() == len(run.names)
