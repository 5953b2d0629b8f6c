"""Make one synthetic MC-Sat-style scene folder (scene layout) from its settings."""

import logging
import time
from dataclasses import asdict

import numpy as np
import pandas as pd
import yaml
from tqdm import tqdm

from ..exif import camera_exif, save_jpeg
from ..geodesy import LocalFrame
from ..io import atomic_dir, write_json
from .cameras import PinholeCamera, image_density_poses, reconstructed_area_poses
from .plan import plan_world
from .render import Lighting, World, sky_gradient, to_srgb8
from .satellite import SatelliteLook, render_tile, tile_crs, tile_grid, write_geotiff
from .settings import SyntheticSettings

log = logging.getLogger(__name__)
KINDS = {"image_density": "Image Density", "reconstructed_area": "Reconstructed Area"}


def _photo_lighting(rng) -> Lighting:
    return Lighting(sun_azimuth_deg=float(rng.uniform(0, 360)), sun_elevation_deg=float(rng.uniform(45, 65)),
                    ambient=(0.50, 0.52, 0.56), sun=(0.55, 0.53, 0.50))


def _satellite_look(rng, photo_sun_azimuth) -> SatelliteLook:
    az = (photo_sun_azimuth + rng.uniform(90, 270)) % 360
    return SatelliteLook(lighting=Lighting(sun_azimuth_deg=float(az), sun_elevation_deg=float(rng.uniform(35, 60)),
                                           ambient=(0.30, 0.33, 0.38), sun=(0.85, 0.80, 0.72)),
                         off_nadir_deg=float(rng.uniform(1, 6)), off_nadir_azimuth_deg=float(rng.uniform(0, 360)))


def make_scene(settings: SyntheticSettings, out_root) -> dict:
    """Render photos, ground truth and the satellite tile into ``out_root`` (replaced whole)."""
    if settings.kind not in KINDS:
        raise ValueError(f"synthetic kind must be one of {sorted(KINDS)}, not {settings.kind!r}")
    t0 = time.perf_counter()
    rng = np.random.default_rng(settings.seed)
    frame = LocalFrame(settings.lat, settings.lon, settings.alt)
    offset = rng.uniform(-settings.tile_offset_frac, settings.tile_offset_frac, 2) * settings.tile_m
    half = settings.tile_m / 2 * np.sqrt(2) + np.abs(offset).max() + 25.0
    plan = plan_world(rng, half, settings.grid_rotation_deg, settings.kind)
    world = World(plan, settings.ground_texel_m, rng)
    log.info("world planned and painted: %d buildings, %d trees, %d cars (%.1f s)", len(plan.buildings),
             len(plan.trees), len(plan.cars), time.perf_counter() - t0)

    width, height = settings.image_size
    camera = PinholeCamera(width, height, settings.focal_35mm / 36.0 * max(width, height))
    if settings.kind == "image_density":
        poses = image_density_poses(plan, settings.n_images, rng, settings.arc_radii, settings.arc_spread_deg)
    else:
        poses = reconstructed_area_poses(plan, settings.n_images, rng, settings.walk_inward_deg)
    centre = plan.entrance_xy if settings.kind == "image_density" else np.zeros(2)
    lighting = _photo_lighting(rng)
    look = _satellite_look(rng, lighting.sun_azimuth_deg)

    with atomic_dir(out_root) as tmp:
        (tmp / "images").mkdir()
        exif = camera_exif(camera.focal_px, width, height, "wrivinder", "synthetic-pinhole")
        n = settings.supersample
        for pose in tqdm(poses, desc="photos", mininterval=5):
            origins, dirs, pixel_angle = camera.rays(pose.R, pose.C, n)
            rgb = world.shade("photos", origins, dirs,
                              lambda t, cos, pixel_angle=pixel_angle: t * pixel_angle / np.maximum(cos, 0.05) * 0.7,
                              lighting, sky_gradient)
            rgb = rgb.reshape(height, n, width, n, 3).mean(axis=(1, 3))
            noisy = rgb + rng.normal(0, 1.2 / 255, rgb.shape).astype(np.float32)
            save_jpeg(tmp / "images" / pose.name, to_srgb8(noisy), exif)
        lat, lon, alt = frame.to_wgs84(np.array([p.C for p in poses]))
        pd.DataFrame({"image": [p.name for p in poses], "lat": lat, "lon": lon, "alt": alt}).to_csv(
            tmp / "cameras_gt.csv", index=False, float_format="%.9f")

        crs = tile_crs(settings.crs, frame)
        transform, size = tile_grid(frame, crs, centre + offset, settings.tile_m, settings.gsd_m)
        sat = render_tile(world, frame, crs, transform, size, look, rng, settings.satellite_supersample)
        write_geotiff(tmp / "satellite.tif", sat, crs, transform)
        (tmp / "scene.yaml").write_text(yaml.safe_dump({
            "dataset_type": KINDS[settings.kind], "source": "synthetic (wrivinder)",
            "satellite_source": f"synthetic render, {crs.to_string()}, {settings.gsd_m} m GSD",
            "notes": "Procedural scene; exact ground truth in cameras_gt.csv and synthetic_truth.json."}))
        truth = {
            "settings": asdict(settings), "frame": {"lat0": frame.lat0, "lon0": frame.lon0, "alt0": frame.alt0,
                                                   "crs": frame.crs.srs},
            "up": [0.0, 0.0, 1.0], "photographed_centre_xy": centre, "tile_centre_xy": centre + offset,
            "camera": {"width": width, "height": height, "focal_px": camera.focal_px},
            "poses": [{"image": p.name, "R_cam_from_world": p.R, "C_world": p.C} for p in poses],
            "photo_lighting": asdict(lighting), "satellite_look": asdict(look),
            "satellite": {"crs": crs.to_string(), "transform": list(transform)[:6], "size_px": size},
        }
        write_json(tmp / "synthetic_truth.json", truth)
    seconds = time.perf_counter() - t0
    log.info("scene %s: %d photos, satellite %dx%d px in %s (%.1f s)", out_root, len(poses), size, size,
             crs.to_string(), seconds)
    return {"images": len(poses), "satellite_px": size, "seconds": seconds}
