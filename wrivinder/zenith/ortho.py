"""The true orthophoto of the ground: every zenith pixel's point on the fitted ground plane,
looked up in each photo that sees it unoccluded, and blended by a per-pixel weighted median.

Why beside the splat render: a top-down view of the splats shows their floaters and
needles, while the photos' own pixels of the ground are sharp and carry the real paint,
kerbs and stripes the satellite sees. A ground point is hidden in a photo where something is
clearly nearer along that ray (a wall, a car, a tree in between): the splats' depth, or
the SfM points standing above the ground band, whichever is nearer (the points hold the
walls where a poorly trained splat is thin). A splat whose held-out PSNR is under
``splat_occlusion_min_psnr`` is not asked: its floaters would hide most of the ground
(on a 13.5 dB walk they left 4 % of the mosaic where the SfM points alone leave 22 %).
Each view is weighted by the squared sine of its elevation over the ground (foreshortening:
a grazing view smears one photo pixel over many metres) and views under
``min_elevation_deg`` are not used. Same frame and pixel size as ``zenith.png``."""

import logging
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pycolmap
import torch

from ..errors import InputError
from ..handoff.splat_json import held_out_psnr
from ..handoff.zenith_json import ZenithJson
from ..io import write_json
from ..sfm.model import ground_posed_images, load_reconstruction, sparse_points, view_image_ids
from ..splat.ply import GaussianCloud, read_ply
from ..splat.rasterize import Camera, rasterize
from .frame import ZenithFrame
from .png import write_rgba_png
from .settings import OrthoSettings

log = logging.getLogger(__name__)


@dataclass
class OrthoView:
    """One registered photo, ready to be sampled: colours, its occlusion depth, its pose."""
    name: str
    camera: pycolmap.Camera
    cam_from_world: np.ndarray  # (3, 4)
    centre: np.ndarray  # (3,) model frame
    photo: np.ndarray  # (h, w, 3) uint8 RGB, at ``photo_scale`` x the camera's size
    photo_scale: float
    depth: np.ndarray  # (hd, wd) float32 nearest occluder depth (inf: nothing there)
    depth_K: np.ndarray  # (3, 3) pinhole intrinsics of ``depth``


def _read_photo(path: Path, max_px: int) -> tuple[np.ndarray, float]:
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise InputError(path, "could not read the photo the SfM model names")
    scale = min(1.0, max_px / max(bgr.shape[:2]))
    if scale < 1:
        bgr = cv2.resize(bgr, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), scale


def _splat_depth(cloud_t: dict | None, cam_from_world: np.ndarray, camera: pycolmap.Camera, downscale: float):
    """Expected depth of the splats seen from a photo (pinhole, distortion ignored: this is
    an occlusion test at 1/``downscale`` size); all inf without splats."""
    width, height = max(8, int(round(camera.width / downscale))), max(8, int(round(camera.height / downscale)))
    K = np.array(camera.calibration_matrix(), np.float64)
    K[0] *= width / camera.width
    K[1] *= height / camera.height
    if cloud_t is None:
        return np.full((height, width), np.inf, np.float32), K
    viewmat = np.eye(4)
    viewmat[:3] = cam_from_world
    cam = Camera(torch.tensor(viewmat, dtype=torch.float32), torch.tensor(K, dtype=torch.float32), width, height)
    with torch.no_grad():
        _, alpha, depth, _ = rasterize(cloud_t["means"], cloud_t["quats"], cloud_t["log_scales"],
                                       cloud_t["logit_opacities"], cloud_t["colours"], cam)
    depth = depth.numpy().astype(np.float32)
    depth[alpha.numpy() < 0.5] = np.inf  # too little there to hide anything
    return depth, K


def _points_depth(points: np.ndarray, cam_from_world: np.ndarray, K: np.ndarray, shape, radius_px: int = 1):
    """Nearest depth of ``points`` per pixel of a (h, w) grid, each point spread over a
    (2 r + 1)^2 square (inf: no point there)."""
    depth = np.full(shape, np.inf, np.float32)
    cam = points @ cam_from_world[:, :3].T + cam_from_world[:, 3]
    cam = cam[cam[:, 2] > 1e-6]
    uv = cam[:, :2] / cam[:, 2:] @ K[:2, :2].T + K[:2, 2]
    col, row = np.floor(uv[:, 0]).astype(np.int64), np.floor(uv[:, 1]).astype(np.int64)
    inside = (col >= 0) & (col < shape[1]) & (row >= 0) & (row < shape[0])
    np.minimum.at(depth, (row[inside], col[inside]), cam[inside, 2].astype(np.float32))
    if radius_px > 0:
        kernel = np.ones((2 * radius_px + 1, 2 * radius_px + 1), np.uint8)
        depth = cv2.erode(depth, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=np.inf)
    return depth


def load_views(rec: pycolmap.Reconstruction, images_dir, cloud: GaussianCloud | None, occluders: np.ndarray,
               settings: OrthoSettings, leave_out=frozenset()):
    """Every registered photo but ``leave_out`` (names) with its occlusion depth: that of
    ``occluders`` (SfM points above the ground band) and of the splats (``cloud``, None: not
    used), whichever is nearer."""
    cloud_t = None if cloud is None else {
        "means": torch.tensor(cloud.means, dtype=torch.float32),
        "quats": torch.tensor(cloud.quats, dtype=torch.float32),
        "log_scales": torch.tensor(cloud.log_scales, dtype=torch.float32),
        "logit_opacities": torch.tensor(cloud.logit_opacities, dtype=torch.float32),
        "colours": torch.zeros((len(cloud), 3), dtype=torch.float32)}
    views = []
    for image_id in view_image_ids(rec, leave_out):
        image = rec.image(image_id)
        camera = rec.cameras[image.camera_id]
        photo, scale = _read_photo(Path(images_dir) / image.name, settings.photo_max_px)
        cam_from_world = np.asarray(image.cam_from_world().matrix(), np.float64)
        depth, K = _splat_depth(cloud_t, cam_from_world, camera, settings.depth_downscale)
        depth = np.minimum(depth, _points_depth(occluders, cam_from_world, K, depth.shape))
        views.append(OrthoView(image.name, camera, cam_from_world, np.asarray(image.projection_center(), float),
                               photo, scale, depth, K))
    return views


def _sample_view(view: OrthoView, points: np.ndarray, up: np.ndarray, min_sin: float, tolerance: float,
                 tolerance_units: float):
    """Colours (n, 3) float32 and weights (n,) of ``points`` on the ground seen from ``view``
    (weight 0 where it is not seen)."""
    weights = np.zeros(len(points), np.float32)
    colours = np.zeros((len(points), 3), np.float32)
    ray = view.centre - points
    dist = np.linalg.norm(ray, axis=1)
    sin_elev = (ray @ up) / np.maximum(dist, 1e-12)
    cam = points @ view.cam_from_world[:, :3].T + view.cam_from_world[:, 3]
    ok = (sin_elev > min_sin) & (cam[:, 2] > 1e-6)
    if not ok.any():
        return colours, weights
    idx = np.nonzero(ok)[0]
    uv = view.camera.img_from_cam(cam[idx], check_cheirality=False)  # COLMAP pixels (centres at +0.5)
    h, w = view.photo.shape[:2]
    px = (uv * view.photo_scale - 0.5).astype(np.float32)
    inside = (px[:, 0] >= 0) & (px[:, 0] <= w - 1) & (px[:, 1] >= 0) & (px[:, 1] <= h - 1)
    # occlusion: the splats' depth where this point projects (undistorted pinhole, like the render)
    z = cam[idx, 2]
    dp = cam[idx, :2] / z[:, None] @ view.depth_K[:2, :2].T + view.depth_K[:2, 2]
    hd, wd = view.depth.shape
    dc = np.clip(dp[:, 0].astype(np.int64), 0, wd - 1)
    dr = np.clip(dp[:, 1].astype(np.int64), 0, hd - 1)
    d = view.depth[dr, dc]
    visible = inside & (d > z - np.minimum(tolerance * z, tolerance_units))
    idx, px = idx[visible], px[visible]
    if idx.size == 0:
        return colours, weights
    colours[idx] = remap_points(view.photo, px)
    weights[idx] = sin_elev[idx] ** 2
    return colours, weights


REMAP_ROW = 4096  # cv2.remap wants maps under 32767 rows and columns


def remap_points(photo: np.ndarray, px: np.ndarray) -> np.ndarray:
    """Bilinear colours (n, 3) of ``photo`` at the (n, 2) float pixel positions ``px``, laid out
    in rows of ``REMAP_ROW`` (a 1-column map of a large render exceeds cv2's limit)."""
    n = len(px)
    padded = np.zeros((-(-n // REMAP_ROW) * REMAP_ROW, 2), np.float32)
    padded[:n] = px
    grid = padded.reshape(-1, REMAP_ROW, 2)
    sampled = cv2.remap(photo, grid[..., 0], grid[..., 1], cv2.INTER_LINEAR)
    return sampled.reshape(-1, 3)[:n].astype(np.float32)


def weighted_median(values: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Per-pixel, per-channel weighted median: ``values`` (V, n, C), ``weights`` (V, n) -> (n, C)."""
    out = np.zeros(values.shape[1:], np.float32)
    total = weights.sum(0)
    for c in range(values.shape[2]):
        order = np.argsort(values[..., c], axis=0)
        v = np.take_along_axis(values[..., c], order, axis=0)
        cum = np.cumsum(np.take_along_axis(weights, order, axis=0), axis=0)
        first = (cum >= 0.5 * total).argmax(0)
        out[:, c] = np.take_along_axis(v, first[None], axis=0)[0]
    return out


def ortho_mosaic(views: list[OrthoView], frame: ZenithFrame, settings: OrthoSettings, camera_height: float):
    """(H, W, 4) uint8 RGBA mosaic (alpha 255 where seen) and (H, W) int views per pixel;
    ``camera_height`` (model units) sets the absolute occlusion tolerance."""
    up = frame.rotation[2]
    min_sin = float(np.sin(np.radians(settings.min_elevation_deg)))
    rgba = np.zeros((frame.height, frame.width, 4), np.uint8)
    counts = np.zeros((frame.height, frame.width), np.int32)
    # plan position and height of every camera, to skip blocks a view cannot see steeply enough
    cam_px = frame.model_to_pixel(np.array([v.centre for v in views]))
    reach_px = np.maximum(cam_px[:, 2], 0) / np.tan(np.radians(settings.min_elevation_deg)) / frame.units_per_pixel
    b = settings.block_px
    for r0 in range(0, frame.height, b):
        for c0 in range(0, frame.width, b):
            rows, cols = np.mgrid[r0:min(r0 + b, frame.height), c0:min(c0 + b, frame.width)]
            centre = np.array([c0 + cols.shape[1] / 2, r0 + rows.shape[0] / 2])
            half_diag = 0.5 * np.hypot(*cols.shape)
            near = np.hypot(*(cam_px[:, :2] - centre).T) - half_diag < reach_px
            if not near.any():
                continue
            points = frame.pixel_to_model(np.column_stack([cols.ravel() + 0.5, rows.ravel() + 0.5]), 0.0)
            samples = [_sample_view(views[i], points, up, min_sin, settings.depth_tolerance,
                                    settings.depth_tolerance_heights * camera_height)
                       for i in np.nonzero(near)[0]]
            weights = np.stack([w for _, w in samples])
            seen = (weights > 0).sum(0)
            if not seen.any():
                continue
            colours = np.stack([c for c, _ in samples])
            blended = weighted_median(colours, weights)
            ok = seen >= settings.min_views
            block = np.zeros((len(points), 4), np.uint8)
            block[ok, :3] = np.clip(np.round(blended[ok]), 0, 255).astype(np.uint8)
            block[ok, 3] = 255
            rgba[rows, cols] = block.reshape(*rows.shape, 4)
            counts[rows, cols] = seen.reshape(rows.shape)
    return rgba, counts


def run_ortho(sparse_dir, images_dir, splat_ply, splat_json, zenith_json, png_out, json_out,
              settings: OrthoSettings) -> dict:
    """Rule ortho: the mosaic in zenith.json's frame -> zenith_ortho.png and its report."""
    t0 = time.perf_counter()
    zenith = ZenithJson.read(zenith_json)
    frame = zenith.frame
    rec = load_reconstruction(sparse_dir)
    xyz, _ = sparse_points(rec)
    occluders = xyz[frame.model_to_pixel(xyz)[:, 2] > zenith.ground_band_units]
    psnr = held_out_psnr(splat_json)
    splats_occlude = psnr is None or psnr >= settings.splat_occlusion_min_psnr
    if not splats_occlude:
        log.info("ortho: splats' held-out PSNR %.1f dB < %.1f: only SfM points occlude", psnr,
                 settings.splat_occlusion_min_psnr)
    views = load_views(rec, images_dir, read_ply(splat_ply) if splats_occlude else None, occluders, settings,
                       ground_posed_images(sparse_dir))
    rgba, counts = ortho_mosaic(views, frame, settings, zenith.camera_height_median_units)
    write_rgba_png(png_out, rgba)
    seen = counts[rgba[..., 3] > 0]
    report = {"version": 1, "width": frame.width, "height": frame.height, "views": len(views),
              "occluding_points": len(occluders), "splats_occlude": splats_occlude, "splat_held_out_psnr": psnr,
              "coverage": float((rgba[..., 3] > 0).mean()),
              "views_per_pixel": {"median": float(np.median(seen)) if seen.size else 0.0,
                                  "p90": float(np.percentile(seen, 90)) if seen.size else 0.0},
              "settings": vars(settings), "seconds": time.perf_counter() - t0}
    write_json(json_out, report)
    log.info("ortho: %d photos onto the ground plane, %.1f %% of %dx%d px covered (median %d views), %.0f s",
             len(views), 100 * report["coverage"], frame.width, frame.height, report["views_per_pixel"]["median"],
             report["seconds"])
    return report
