"""The satellite tile of a synthetic world: a north-up grid in a real CRS (EPSG:3857 like
ESRI, UTM like NAIP), rendered with its own sun, colour response, blur, noise and parked
cars, slightly off nadir so tall things lean, then written as a GeoTIFF."""

from dataclasses import dataclass

import cv2
import numpy as np
import rasterio
from pyproj import CRS, Transformer
from rasterio.transform import from_origin

from ..geodesy import LocalFrame, utm_crs
from .render import Lighting, World


@dataclass(frozen=True)
class SatelliteLook:
    """How the satellite differs from the ground photos."""

    lighting: Lighting
    gains: tuple = (1.08, 1.0, 0.86)
    gamma: float = 0.9
    haze: float = 0.04
    blur_px: float = 0.7
    noise: float = 2.5 / 255
    off_nadir_deg: float = 3.0
    off_nadir_azimuth_deg: float = 30.0


def tile_crs(name: str, frame: LocalFrame) -> CRS:
    return utm_crs(frame.lat0, frame.lon0) if name.upper() == "UTM" else CRS.from_user_input(name)


def tile_grid(frame: LocalFrame, crs: CRS, centre_xy, size_m: float, gsd_m: float):
    """Affine transform and size of a north-up tile of ``size_m`` ground metres at ``gsd_m``."""
    to_crs = Transformer.from_crs(frame.crs, crs, always_xy=True)
    cx, cy = to_crs.transform(centre_xy[0], centre_xy[1])
    ex, ey = to_crs.transform(centre_xy[0] + 1.0, centre_xy[1])
    nx, ny = to_crs.transform(centre_xy[0], centre_xy[1] + 1.0)
    crs_per_m = float(np.hypot(nx - cx, ny - cy) + np.hypot(ex - cx, ey - cy)) / 2  # 1/cos(lat) for 3857
    pixel = gsd_m * crs_per_m
    n = int(round(size_m / gsd_m))
    return from_origin(cx - n / 2 * pixel, cy + n / 2 * pixel, pixel, pixel), n


def render_tile(world: World, frame: LocalFrame, crs: CRS, transform, n: int, look: SatelliteLook,
                rng: np.random.Generator, supersample: int = 2) -> np.ndarray:
    """(n, n, 3) uint8: each sub-pixel's ground point found through the CRS, then ray-cast."""
    offs = (np.arange(supersample) + 0.5) / supersample
    cols = (np.arange(n)[:, None] + offs[None]).ravel()
    cc, rr = np.meshgrid(cols, cols)
    x, y = transform @ (cc.ravel(), rr.ravel())
    lx, ly = Transformer.from_crs(crs, frame.crs, always_xy=True).transform(x, y)
    ground = np.stack([lx, ly, np.zeros_like(lx)], -1)
    e, az = np.radians(look.off_nadir_deg), np.radians(look.off_nadir_azimuth_deg)
    d = np.array([np.sin(e) * np.sin(az), np.sin(e) * np.cos(az), -np.cos(e)])
    top = max([b.height for b in world.plan.buildings] + [30.0]) + 5.0
    origins = ground - d * (top / -d[2])
    dirs = np.broadcast_to(d, origins.shape).copy()
    gsd_sub = abs(transform.a) / supersample
    rgb = world.shade("satellite", origins, dirs, lambda t, cos: gsd_sub / np.maximum(cos, 0.05), look.lighting,
                      sky=lambda dd: np.full((len(dd), 3), 0.5, np.float32))
    rgb = rgb.reshape(n, supersample, n, supersample, 3).mean(axis=(1, 3))
    rgb = np.clip(rgb * np.asarray(look.gains, np.float32), 0, 1) ** look.gamma
    rgb = look.haze + (1 - look.haze) * rgb
    rgb = cv2.GaussianBlur(rgb, (0, 0), look.blur_px)
    rgb = rgb + rng.normal(0, look.noise, rgb.shape).astype(np.float32)
    return (np.clip(rgb, 0, 1) ** (1 / 2.2) * 255 + 0.5).astype(np.uint8)


def write_geotiff(path, rgb: np.ndarray, crs: CRS, transform) -> None:
    profile = dict(driver="GTiff", width=rgb.shape[1], height=rgb.shape[0], count=3, dtype="uint8", crs=crs,
                   transform=transform, compress="deflate", photometric="RGB", tiled=True, blockxsize=256,
                   blockysize=256)
    with rasterio.open(path, "w", **profile) as ds:
        ds.write(np.moveaxis(rgb, -1, 0))
