import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from wrivinder.zenith.vertical import camera_up_prior, find_vertical, joint_plane_vertical, pca_vertical


def _world(seed=0, tilt_deg=25.0, outliers=300, n_ground=2000, n_plinth=0, height_m=None, pitch=-0.15):
    """Ground plane z=0 with ``n_ground`` points, walls (with ``n_plinth`` points on a line
    0.45 m up along them) and clutter, 40 cameras 1.7 m up (or all ``height_m`` up) looking
    towards the origin with forward z ``pitch`` before normalising (-0.15: nearly level), all
    turned by a random rotation (the model frame)."""
    rng = np.random.default_rng(seed)
    ground = np.c_[rng.uniform(-15, 15, (n_ground, 2)), rng.normal(0, 0.01, n_ground)]
    clutter = np.c_[rng.uniform(-15, 15, (outliers, 2)), rng.uniform(0.3, 8, outliers)]
    wall = np.c_[rng.uniform(-15, 15, 500), np.full(500, 12.0), rng.uniform(0, 6, 500)]
    plinth = np.c_[rng.uniform(-15, 15, n_plinth), np.where(rng.random(n_plinth) < 0.5, 12.0, -12.0),
                   rng.normal(0.45, 0.01, n_plinth)]
    a = np.linspace(0, np.pi, 40)
    centres = np.c_[9 * np.cos(a), 9 * np.sin(a) - 3,
                    rng.uniform(1.4, 1.9, 40) if height_m is None else rng.normal(height_m, 0.1, 40)]
    R_cw = []
    for c in centres:  # look at the origin, level
        f = -c / np.linalg.norm(c)
        f[2] = pitch
        f /= np.linalg.norm(f)
        r = np.cross(f, [0, 0, 1.0])
        r /= np.linalg.norm(r)
        R_cw.append(np.stack([r, np.cross(f, r), f]))
    turn = Rotation.from_euler("xyz", [tilt_deg, -40, 70], degrees=True).as_matrix()
    s = 0.37  # model units per metre
    to_model = lambda p: s * p @ turn.T  # noqa: E731
    return (to_model(np.vstack([ground, clutter, wall, plinth])), to_model(centres), np.array(R_cw) @ turn.T,
            turn @ [0, 0, 1.0], n_ground, s)


def _angle(a, b):
    return np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))


def test_camera_up_prior_is_the_true_up_for_level_photos():
    _, _, R, up, _, _ = _world()
    assert _angle(camera_up_prior(R), up) < 9.0  # photos tilted down 8.5 deg: the prior is that close


def test_pca_sign_rule_points_towards_the_cameras():
    points, centres, _, up, n_ground, _ = _world()
    v, _ = pca_vertical(points[:n_ground], centres, -up)  # even a hint that is upside down...
    v_right, _ = pca_vertical(points[:n_ground], centres, up)
    assert _angle(v_right, up) < 2.0 and _angle(-v, up) < 2.0  # ...only flips the sign it is given


def test_joint_plane_fit_with_outliers_recovers_the_vertical_and_the_ground():
    points, centres, R, up, n_ground, scale = _world()
    v = find_vertical(points, centres, R, np.random.default_rng(1))
    assert _angle(v.up, up) < 0.3
    assert v.ground_mask[:n_ground].mean() > 0.95 and v.ground_mask[n_ground:].mean() < 0.05
    np.testing.assert_allclose(np.median(v.camera_heights) / scale, 1.65, atol=0.05)
    assert v.method in v.candidates and set(v.conditioning) == {"pca", "joint_planes", "centres_plane"}
    assert v.hint["source"] == "centres_plane"
    jp, _ = joint_plane_vertical(points[:n_ground], centres, up)
    assert _angle(jp, up) < 0.3


def test_no_ground_below_the_cameras_is_an_error():
    points, centres, R, up, _, _ = _world()
    with pytest.raises(ValueError, match="below the cameras"):
        find_vertical(points[:5], centres, R, np.random.default_rng(0))



def test_a_plinth_line_with_more_points_than_the_ground_is_not_taken_for_it():
    """Facades with a dark plinth 0.45 m up give a horizontal line of SfM points along every
    wall; seen at grazing angles the ground can hold fewer. The ground is the lower level."""
    points, centres, R, up, n_ground, scale = _world(n_ground=700, n_plinth=1500)
    v = find_vertical(points, centres, R, np.random.default_rng(1))
    np.testing.assert_allclose(np.median(v.camera_heights) / scale, 1.65, atol=0.05)
    assert v.ground_mask[:n_ground].mean() > 0.95 and v.ground_mask[-1500:].mean() < 0.05
    assert _angle(v.up, up) < 0.5


def test_photos_pitched_down_from_a_drone_keep_the_vertical():
    """Cameras 12 m up, pitched about 53 deg down (R1's drone photos are 55-62 deg): the
    photos' image-up is far off the vertical, the plane of the camera centres is not."""
    points, centres, R, up, n_ground, scale = _world(height_m=12.0, pitch=-1.35)
    assert _angle(camera_up_prior(R), up) > 45
    v = find_vertical(points, centres, R, np.random.default_rng(1))
    assert v.hint["source"] == "centres_plane" and v.hint["angle_between_deg"] > 45
    assert _angle(v.up, up) < 1.0
    np.testing.assert_allclose(np.median(v.camera_heights) / scale, 12.0, atol=0.3)


def test_cameras_along_a_line_fall_back_to_the_photos_up():
    points, centres, R, up, _, _ = _world()
    line = centres.copy()
    line[:] = centres[0] + np.outer(np.linspace(0, 1, len(centres)), centres[-1] - centres[0])
    v = find_vertical(points, line, R, np.random.default_rng(1))
    assert v.hint["source"] == "camera_up" and "centres_plane" not in v.conditioning
