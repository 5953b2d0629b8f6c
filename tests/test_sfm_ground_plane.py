"""The ground around a registered photo, and where its pixels meet it: exact geometry built in memory."""

from dataclasses import replace

import numpy as np
from ground_helpers import ground, ground_and_wall, project, surface_scene, wall

from wrivinder.sfm.ground_plane import ground_patch, lift_to_ground, model_up


def test_the_ground_under_a_photo_is_found_and_its_pixels_meet_it_where_the_points_are():
    rng = np.random.default_rng(3)
    rec, _, _, matches = surface_scene(ground, rng)
    up = model_up(rec, rng)
    assert up @ [0, 0, 1] > np.cos(np.radians(0.5))  # the zenith stage's vertical, not the photos' mean up
    patch = ground_patch(rec, 1, [2], up, rng)
    assert patch is not None and abs(patch.height - 1.6) < 0.01 and patch.normal @ [0, 0, 1] > 0.9999
    image = rec.image(1)
    pixels = np.array([image.points2D[int(k)].xy for k in matches[:, 0]])
    lifted = lift_to_ground(rec, 1, patch, pixels)
    hit = np.isfinite(lifted).all(axis=1)
    assert hit.mean() > 0.8 and np.abs(lifted[hit, 2]).max() < 0.01  # on the ground plane z = 0
    again, inside = project(image.cam_from_world(), lifted[hit])
    assert inside.all() and np.abs(again - pixels[hit]).max() < 1e-6  # on the pixel's own ray


def test_a_wall_is_not_taken_for_ground():
    rng = np.random.default_rng(1)
    rec, _, _, _ = surface_scene(wall, rng)
    assert ground_patch(rec, 1, [2], np.array([0.0, 0.0, 1.0]), rng) is None  # no plane within 25 deg of level


def test_matches_on_a_wall_above_the_ground_are_not_cast_onto_it():
    rng = np.random.default_rng(4)
    upper_wall = lambda rng, n: wall(rng, n, bottom=0.8)  # noqa: E731
    rec, _, _, matches = surface_scene(ground_and_wall, rng, seen_once_surface=upper_wall)
    patch = ground_patch(rec, 1, [2], model_up(rec, rng), rng)
    assert patch is not None and abs(patch.height - 1.6) < 0.05  # 3 m of ground before the wall
    image = rec.image(1)
    lifted = lift_to_ground(rec, 1, patch, [image.points2D[int(k)].xy for k in matches[:, 0]])
    assert np.isfinite(lifted).all(axis=1).mean() < 0.1  # their nearest model points are wall, not ground


def test_a_pixel_with_no_model_point_near_is_cast_but_not_around_a_photo_posed_on_the_ground():
    rng = np.random.default_rng(5)
    rec, _, _, matches = surface_scene(ground, rng)
    patch = ground_patch(rec, 1, [2], model_up(rec, rng), rng)
    image = rec.image(1)
    pixels = np.array([image.points2D[int(k)].xy for k in matches[:, 0]])
    # only the model points low in the photo are left, and none of them counts as ground
    low = patch.pixels[:, 1] > np.median(patch.pixels[:, 1])
    walls_low = replace(patch, pixels=patch.pixels[low], on_ground=np.zeros(low.sum(), bool))
    close_points = (np.linalg.norm(pixels[:, None] - walls_low.pixels[None], axis=2) < 640 / 12).sum(axis=1)
    far, near = close_points == 0, close_points >= 3
    assert far.sum() > 10 and near.sum() > 10
    lifted = np.isfinite(lift_to_ground(rec, 1, walls_low, pixels)).all(axis=1)
    assert lifted[far].mean() > 0.8  # nothing says they are not ground
    assert not lifted[near].any()  # their nearest model points are off the ground
    leaf = replace(walls_low, cast_unmapped=False)  # its own ground is inferred: only where points say so
    assert not np.isfinite(lift_to_ground(rec, 1, leaf, pixels)).all(axis=1).any()
