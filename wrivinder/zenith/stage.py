"""The zenith stage: vertical and ground from the SfM model (optionally with learned ground
labels, zenith/segment.py), then the splats rendered straight down (RGBA, alpha = coverage)
and the sparse points in the same view."""

import logging
import time
from pathlib import Path

import cv2
import numpy as np
import torch

from ..handoff.zenith_json import ZenithJson
from ..satellite import read_tile_grid
from ..scale import camera_height_prior, scale_from_camera_heights
from ..sfm.model import camera_poses, load_reconstruction, sparse_points
from ..splat.ply import read_ply
from ..splat.rasterize import Camera, rasterize
from ..splat.sh import sh_to_rgb
from .frame import make_frame, near_cameras, seen_ground_mask
from .png import write_rgba_png
from .segment import segment_ground
from .settings import ZenithSettings
from .vertical import find_vertical

log = logging.getLogger(__name__)


def render_points(frame, points, colours) -> np.ndarray:
    pix = frame.model_to_pixel(points)
    img = np.zeros((frame.height, frame.width, 4), np.uint8)
    low_first = np.argsort(pix[:, 2])  # higher points drawn over lower ones
    for (c, r, _), rgb in zip(pix[low_first], colours[low_first]):
        if 0 <= c < frame.width and 0 <= r < frame.height:
            cv2.circle(img, (int(c), int(r)), 1, tuple(int(v) for v in rgb) + (255,), -1)
    return img


def find_ground(rec, xyz, centres, R, images_dir, settings: ZenithSettings):
    """(Vertical, segmentation report): geometric ground, or learned labels intersected with
    the plane band; learned labels that give no plane fall back to geometric (reported)."""
    rng = np.random.default_rng(settings.seed)
    labels = segment_ground(settings.segmentation, rec, images_dir, len(xyz))
    if labels.mask is not None:
        try:
            return find_vertical(xyz, centres, R, rng, semantic=labels.mask), labels.report
        except ValueError as err:
            reason = f"learned ground labels give no ground plane ({err}): geometric ground used"
            log.warning("zenith: %s", reason)
            labels.report.update(backend="geometric", reason=reason)
            rng = np.random.default_rng(settings.seed)
    return find_vertical(xyz, centres, R, rng), labels.report


def run_zenith(sparse_dir, splat_ply, satellite, png_out, points_png_out, json_out, settings: ZenithSettings,
               images_dir=None, scene_json=None) -> dict:
    t0 = time.perf_counter()
    rec = load_reconstruction(sparse_dir)
    xyz, rgb = sparse_points(rec)
    R, centres = camera_poses(rec)
    vertical, segmentation = find_ground(rec, xyz, centres, R, images_dir, settings)
    prior_m, _ = camera_height_prior(settings.camera_height_m, scene_json)
    provisional = scale_from_camera_heights(vertical.camera_heights, prior_m)
    pixel_m = settings.default_pixel_m
    if satellite is not None and Path(satellite).is_file():
        pixel_m = settings.pixel_gsd_fraction * float(np.mean(read_tile_grid(satellite).ground_sampling_distance_m()))
    cam_height = float(np.median(vertical.camera_heights))
    ground = xyz[vertical.ground_mask]
    ground = ground[near_cameras(ground, centres, vertical.up, settings.frame_radius_heights * cam_height)]
    cell = settings.frame_cell_heights * cam_height
    frame = make_frame(vertical.up, vertical.ground_offset, ground, centres, pixel_m / provisional.metres_per_unit,
                       cell)
    if max(frame.width, frame.height) > settings.max_pixels:
        factor = max(frame.width, frame.height) / settings.max_pixels
        frame = make_frame(vertical.up, vertical.ground_offset, ground, centres, frame.units_per_pixel * factor, cell)
    cloud = read_ply(splat_ply)
    height = frame.model_to_pixel(cloud.means)[:, 2]
    keep = np.abs(height) < settings.ground_band_frac * cam_height
    viewmat, K = frame.viewmat_and_K(eye_height=10 * cam_height)
    camera = Camera(torch.tensor(viewmat, dtype=torch.float32), torch.tensor(K, dtype=torch.float32),
                    frame.width, frame.height, "ortho")
    means = torch.tensor(cloud.means[keep])
    down = torch.tensor(-vertical.up, dtype=torch.float32).expand(len(means), 3)
    with torch.no_grad():
        degree = int(round(cloud.sh.shape[1] ** 0.5)) - 1
        colours = sh_to_rgb(torch.tensor(cloud.sh[keep]), down, degree)
        out_rgb, alpha, _, _ = rasterize(means, torch.tensor(cloud.quats[keep]), torch.tensor(cloud.log_scales[keep]),
                                         torch.tensor(cloud.logit_opacities[keep]), colours, camera)
    seen = seen_ground_mask(frame, ground, cell)
    colour = np.clip(out_rgb.numpy() / np.maximum(alpha.numpy(), 1e-6)[..., None], 0, 1)
    alpha = alpha.numpy() * seen
    rgba = np.dstack([colour * 255, alpha * 255]).astype(np.uint8)
    write_rgba_png(png_out, rgba)
    write_rgba_png(points_png_out, render_points(frame, xyz, (rgb * 255).astype(np.uint8)))
    report = {"vertical": {"up_model": vertical.up, "method": vertical.method, "conditioning": vertical.conditioning,
                           "candidates": vertical.candidates, "first_vertical": vertical.hint,
                           "why": "the candidate whose smallest/middle eigenvalue ratio is lower is better defined"},
              "ground_plane": {"normal_model": vertical.up, "offset_model": vertical.ground_offset,
                               "points": int(vertical.ground_mask.sum()), "of_points": len(xyz),
                               "framed_points": len(ground),
                               "framed_within_units": settings.frame_radius_heights * cam_height},
              "segmentation": segmentation,
              "provisional_scale": provisional.as_dict(), "pixel_m_target": pixel_m,
              "rendered_gaussians": int(keep.sum()), "of_gaussians": len(cloud),
              "seen_ground_fraction": float(seen.mean()), "coverage": float((alpha > 0.5).mean()),
              "seconds": time.perf_counter() - t0}
    handed_on = ZenithJson(frame, vertical.camera_heights.tolist(), cam_height, settings.ground_band_frac * cam_height)
    report = handed_on.write(json_out, report)
    log.info("zenith: up by %s, %d ground points, %dx%d px at %.3g m, %d Gaussians rendered", vertical.method,
             vertical.ground_mask.sum(), frame.width, frame.height, pixel_m, keep.sum())
    return report
