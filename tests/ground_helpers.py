"""Shared by the ground-plane and ground-resection tests: registered photos of a surface built
in memory, with exact poses, and a left-out photo matched to points only one of them sees."""

import numpy as np
import pycolmap

WIDTH, HEIGHT, FOCAL = 640, 480, 500.0


def camera():
    return pycolmap.Camera(model="PINHOLE", width=WIDTH, height=HEIGHT, params=[FOCAL, FOCAL, WIDTH / 2, HEIGHT / 2],
                           camera_id=1)


def photo_pose(centre, heading_deg, pitch_down_deg=30.0) -> pycolmap.Rigid3d:
    """Camera-from-world of a photo at ``centre`` (z up) looking along ``heading``, pitched down."""
    h, p = np.radians(heading_deg), np.radians(pitch_down_deg)
    forward = np.array([np.cos(h) * np.cos(p), np.sin(h) * np.cos(p), -np.sin(p)])
    right = np.array([np.sin(h), -np.cos(h), 0.0])
    down = np.cross(forward, right)
    rotation = np.stack([right, down, forward])  # rows: camera x (right), y (down), z (forward)
    return pycolmap.Rigid3d(pycolmap.Rotation3d(rotation), -rotation @ np.asarray(centre, float))


def project(cam_pose, points):
    in_cam = points @ cam_pose.rotation.matrix().T + cam_pose.translation
    pixels = FOCAL * in_cam[:, :2] / in_cam[:, 2:3] + [WIDTH / 2, HEIGHT / 2]
    inside = (in_cam[:, 2] > 0) & (pixels >= 0).all(axis=1) & (pixels[:, 0] < WIDTH) & (pixels[:, 1] < HEIGHT)
    return pixels, inside


def surface_scene(surface, rng, seen_once_surface=None):
    """Two registered photos that share points of ``surface`` (triangulated), the first of them
    seeing more that no other registered photo sees; the left-out photo's true pose and its
    matches to the first photo on those (on ``seen_once_surface`` if given)."""
    rec = pycolmap.Reconstruction()
    rec.add_camera_with_trivial_rig(camera())
    poses = {1: photo_pose([0, 0, 1.6], 0), 2: photo_pose([1.5, 0, 1.6], 0)}
    left_pose = photo_pose([0.0, 1.5, 1.6], 0)
    candidates = surface(rng, 2000)
    in_view = {image_id: project(cam_pose, candidates)[1] for image_id, cam_pose in poses.items()}
    shared = candidates[in_view[1] & in_view[2]][:300]
    if seen_once_surface is not None:
        candidates = seen_once_surface(rng, 2000)
        in_view = {image_id: project(cam_pose, candidates)[1] for image_id, cam_pose in poses.items()}
    seen_once = candidates[in_view[1] & ~in_view[2] & project(left_pose, candidates)[1]][:200]
    assert len(shared) == 300 and len(seen_once) > 50
    keypoints = {1: np.r_[shared, seen_once], 2: shared}
    for image_id, cam_pose in poses.items():
        rec.add_image_with_trivial_frame(pycolmap.Image(name=f"{image_id}.png", keypoints=project(
            cam_pose, keypoints[image_id])[0], camera_id=1, image_id=image_id), cam_pose)
    for k, xyz in enumerate(shared):
        track = pycolmap.Track()
        track.add_element(1, k)
        track.add_element(2, k)
        rec.add_point3D(xyz, track)
    left_pixels = project(left_pose, seen_once)[0]
    matches = np.c_[300 + np.arange(len(seen_once)), np.arange(len(seen_once))]  # photo 1 keypoint -> left's
    return rec, left_pose, left_pixels, matches


def ground(rng, n, far=10.0):
    """Level ground (z = 0, 2 mm of noise) from 1 m to ``far`` ahead of the photos."""
    return np.c_[rng.uniform(1, far, n), rng.uniform(-4, 6, n), rng.normal(0, 0.002, n)]


def wall(rng, n, bottom=0.0):
    """A wall across the view 4 m ahead, from ``bottom`` up to 1.5 m."""
    return np.c_[np.full(n, 4.0) + rng.normal(0, 0.002, n), rng.uniform(-4, 6, n), rng.uniform(bottom, 1.5, n)]


def ground_and_wall(rng, n):
    """The ground up to a wall across it, 4 m ahead of the photos (nothing seen behind it)."""
    return rng.permutation(np.r_[ground(rng, n // 2, far=4.0), wall(rng, n - n // 2)])
