"""The orthorectified ground mosaic: exact on a hand-made textured plane, blind where the
splats hide the ground, robust to one wrong view, and placed better than the splat render
on the tiny scene."""

import cv2
import numpy as np
import pycolmap

from wrivinder.zenith.frame import ZenithFrame
from wrivinder.zenith.ortho import OrthoView, _points_depth, ortho_mosaic, weighted_median
from wrivinder.zenith.settings import OrthoSettings

FOCAL, W, H = 300.0, 320, 240


def texture(x, y):
    """Ground colour (0-255) at metric ground coordinates: smooth, no two places alike."""
    r = 128 + 100 * np.sin(0.9 * x) * np.cos(0.5 * y)
    g = 128 + 100 * np.cos(0.7 * x + 0.3 * y)
    b = 128 + 100 * np.sin(0.4 * y - 0.2 * x)
    return np.stack([r, g, b], -1)


def look_at(centre, target):
    """cam_from_world (3, 4) of a camera at ``centre`` looking at ``target`` (world z up)."""
    z = np.asarray(target, float) - centre
    z /= np.linalg.norm(z)
    x = np.cross(z, [0, 0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z])
    return np.column_stack([R, -R @ centre])


def photo_of_plane(cam_from_world):
    """What the camera sees of the textured plane z = 0 (sky: black)."""
    camera = pycolmap.Camera.create_from_model_name(1, "SIMPLE_PINHOLE", FOCAL, W, H)
    u, v = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    rays_cam = np.stack([(u - W / 2) / FOCAL, (v - H / 2) / FOCAL, np.ones_like(u)], -1)
    R, t = cam_from_world[:, :3], cam_from_world[:, 3]
    centre = -R.T @ t
    rays = rays_cam @ R
    s = -centre[2] / np.where(rays[..., 2] < -1e-9, rays[..., 2], np.nan)
    ground = centre + s[..., None] * rays
    img = np.nan_to_num(texture(ground[..., 0], ground[..., 1]))
    return camera, np.clip(img, 0, 255).astype(np.uint8)


def view_at(centre, target, depth=None):
    centre = np.asarray(centre, float)
    cam_from_world = look_at(centre, target)
    camera, photo = photo_of_plane(cam_from_world)
    K = np.array([[FOCAL / 8, 0, W / 16], [0, FOCAL / 8, H / 16], [0, 0, 1.0]])
    depth = np.full((H // 8, W // 8), np.inf, np.float32) if depth is None else depth
    return OrthoView("v", camera, cam_from_world, centre, photo, 1.0, depth, K)


def ground_frame(size=80, metres_per_px=0.1):
    """Zenith frame over the plane z = 0: x east, y north, centred at the origin."""
    return ZenithFrame(np.eye(3), np.zeros(3), metres_per_px, size, size)


def frame_texture(frame):
    cols, rows = np.meshgrid(np.arange(frame.width) + 0.5, np.arange(frame.height) + 0.5)
    points = frame.pixel_to_model(np.column_stack([cols.ravel(), rows.ravel()]))
    return texture(points[:, 0], points[:, 1]).reshape(frame.height, frame.width, 3)


def test_weighted_median_picks_the_weighted_middle():
    values = np.array([[[1.0], [5.0]], [[2.0], [1.0]], [[9.0], [3.0]]])  # 3 views, 2 pixels, 1 channel
    weights = np.array([[1.0, 0.0], [1.0, 1.0], [5.0, 1.0]])
    out = weighted_median(values, weights)
    assert out[0, 0] == 9.0  # the heavy view outweighs the two light ones
    assert out[1, 0] in (1.0, 3.0)  # a zero weight does not count
    np.testing.assert_allclose(weighted_median(values, np.ones((3, 2)))[:, 0], [2.0, 3.0])


def test_mosaic_reproduces_the_ground_seen_from_two_cameras():
    frame = ground_frame()
    views = [view_at([-6.0, -2.0, 3.0], [0, 0, 0]), view_at([5.0, 4.0, 2.5], [0, 0, 0])]
    rgba, counts = ortho_mosaic(views, frame, OrthoSettings(block_px=32), 3.0)
    seen = rgba[..., 3] == 255
    assert seen.mean() > 0.9 and (counts[seen] >= 1).all()
    error = np.abs(rgba[..., :3].astype(float) - frame_texture(frame))[seen]
    assert np.median(error) < 1.5 and np.percentile(error, 95) < 4.0  # 0.5 and 1.1 (bilinear sampling)


def test_ground_hidden_by_splats_is_not_taken_from_that_view():
    frame = ground_frame()
    depth = np.full((H // 8, W // 8), 0.5, np.float32)  # something 0.5 m in front of the whole photo
    rgba, _ = ortho_mosaic([view_at([-6.0, -2.0, 3.0], [0, 0, 0], depth)], frame, OrthoSettings(), 3.0)
    assert (rgba[..., 3] == 0).all()


def test_a_wall_of_sfm_points_hides_the_ground_behind_it():
    frame = ground_frame()
    view = view_at([-6.0, -2.0, 3.0], [0, 0, 0])
    free = ortho_mosaic([view], frame, OrthoSettings(), 3.0)[0][..., 3] == 255
    wy, wz = np.meshgrid(np.linspace(-12, 12, 120), np.linspace(0.2, 2.5, 12))
    wall = np.column_stack([np.full(wy.size, -3.0), wy.ravel(), wz.ravel()])  # a wall at x = -3
    view.depth = _points_depth(wall, view.cam_from_world, view.depth_K, view.depth.shape)
    rgba, _ = ortho_mosaic([view], frame, OrthoSettings(), 3.0)
    x = frame.pixel_to_model(np.column_stack([np.arange(frame.width) + 0.5, np.full(frame.width, 40.5)]))[:, 0]
    seen = rgba[..., 3] == 255
    assert seen[:, x > -2.5].mean() < 0.01  # behind the wall (a few pixels leak between the points)
    assert seen[:, x < -3.5].sum() > 0.95 * free[:, x < -3.5].sum() > 0  # in front of it


def test_one_wrong_view_is_outvoted_and_flat_views_are_dropped():
    frame = ground_frame()
    views = [view_at(c, [0, 0, 0]) for c in ([-6.0, -2.0, 3.0], [5.0, 4.0, 2.5], [0.0, -7.0, 3.5])]
    views[2].photo[:] = 255  # an overexposed photo: a white lie about the ground
    rgba, _ = ortho_mosaic(views, frame, OrthoSettings(block_px=32), 3.0)
    error = np.abs(rgba[..., :3].astype(float) - frame_texture(frame))[rgba[..., 3] == 255]
    assert np.median(error) < 6.0
    steep_only, _ = ortho_mosaic(views[:1], frame, OrthoSettings(min_elevation_deg=60.0), 3.0)
    assert (steep_only[..., 3] == 0).all()  # every ground point is seen below 60 degrees


def _chroma_ncc_at_truth(rgba, sat_rgb, truth):
    """Mean NCC of CIELAB a* and b* of a render and of the tile warped into the render under
    the true placement, over the covered pixels (the tiny tile's sun and shadows differ from
    the photos', so brightness is not compared)."""
    warped = cv2.warpAffine(sat_rgb, truth.matrix_index(), (rgba.shape[1], rgba.shape[0]),
                            flags=cv2.WARP_INVERSE_MAP | cv2.INTER_LINEAR)
    mask = rgba[..., 3] > 127
    a, b = (cv2.cvtColor(x.astype(np.float32) / 255, cv2.COLOR_RGB2Lab)[mask] for x in (rgba[..., :3], warped))
    return float(np.mean([np.corrcoef(a[:, c], b[:, c])[0, 1] for c in (1, 2)]))


def test_tiny_scene_mosaic_matches_the_tile_where_the_truth_puts_it(tiny_splat, tiny_scene, tmp_path):
    from wrivinder.satellite import load_satellite
    from wrivinder.scene import load_ground_truth
    from wrivinder.sfm.model import load_reconstruction
    from wrivinder.true_placement import true_placement
    from wrivinder.world2model import camera_centres
    from wrivinder.zenith.ortho import run_ortho
    from wrivinder.zenith.png import read_rgba_png
    from wrivinder.zenith.settings import ZenithSettings
    from wrivinder.zenith.stage import run_zenith

    z = run_zenith(tiny_splat / "sparse", tiny_splat / "splat.ply", tiny_scene / "satellite.tif", tmp_path / "z.png",
                   tmp_path / "zp.png", tmp_path / "z.json", ZenithSettings())
    report = run_ortho(tiny_splat / "sparse", tiny_scene / "images", tiny_splat / "splat.ply",
                       tiny_splat / "splat.json", tmp_path / "z.json", tmp_path / "o.png", tmp_path / "o.json",
                       OrthoSettings())
    ortho = read_rgba_png(tmp_path / "o.png", (z["zenith"]["width"], z["zenith"]["height"]))
    splat = read_rgba_png(tmp_path / "z.png")
    centres = camera_centres(load_reconstruction(tiny_splat / "sparse"))
    sat = load_satellite(tiny_scene / "satellite.tif")
    truth = true_placement(ZenithFrame.from_dict(z["zenith"]), centres,
                           load_ground_truth(tiny_scene / "cameras_gt.csv", list(centres)), sat.grid)
    assert report["views"] == len(centres)
    # measured: coverage 0.48 against the 60-step splats' 0.29 (session 5's SfM), 0.61 against
    # 0.48 once SfM kept two-view tracks (denser points, so denser splats); chroma NCC 0.74
    assert report["coverage"] > max(0.45, (splat[..., 3] > 127).mean())
    assert _chroma_ncc_at_truth(ortho, sat.rgb, truth) > 0.65
    # a poorly trained splat is not asked what hides the ground: only SfM points occlude, so more is seen
    (tmp_path / "bad_splat.json").write_text('{"held_out": {"psnr": 9.0}}')
    blind = run_ortho(tiny_splat / "sparse", tiny_scene / "images", tiny_splat / "splat.ply",
                      tmp_path / "bad_splat.json", tmp_path / "z.json", tmp_path / "o2.png", tmp_path / "o2.json",
                      OrthoSettings())
    assert blind["splats_occlude"] is False and blind["coverage"] >= report["coverage"]


def test_colours_are_sampled_at_any_number_of_points():
    """A 1117 x 1117 zenith render (R1) is 1.2 M points: more than cv2.remap takes in one column."""
    from wrivinder.zenith.ortho import remap_points

    photo = np.zeros((40, 60, 3), np.uint8)
    photo[..., 0] = np.arange(60, dtype=np.uint8)[None, :]
    photo[..., 1] = np.arange(40, dtype=np.uint8)[:, None]
    rng = np.random.default_rng(0)
    px = np.c_[rng.uniform(0, 59, 40_000), rng.uniform(0, 39, 40_000)].astype(np.float32)
    colours = remap_points(photo, px)
    assert colours.shape == (40_000, 3)
    np.testing.assert_allclose(colours[:, :2], px, atol=0.51)  # bilinear on a ramp: the position itself
