"""Ray-cast shading of a synthetic world (open3d RaycastingScene; no GPU, no Vulkan)."""

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from .geometry import (
    CAR,
    CROWN,
    FACADE,
    FACADE_TEXEL_M,
    GROUND,
    ROOF,
    ROOF_BOX,
    ROOF_TEXEL_M,
    TRUNK,
    build_geometry,
    facade_texture,
    roof_texture,
)
from .paint import paint_ground
from .plan import WorldPlan
from .textures import DetailField, MipTexture


@dataclass(frozen=True)
class Lighting:
    sun_azimuth_deg: float  # clockwise from north
    sun_elevation_deg: float
    ambient: tuple = (0.45, 0.47, 0.52)
    sun: tuple = (0.62, 0.60, 0.55)
    shadows: bool = True

    @property
    def sun_dir(self) -> np.ndarray:
        az, el = np.radians(self.sun_azimuth_deg), np.radians(self.sun_elevation_deg)
        return np.array([np.sin(az) * np.cos(el), np.cos(az) * np.cos(el), np.sin(el)])


class World:
    """Textures and geometry of one planned world, rendered for photos or for the satellite."""

    def __init__(self, plan: WorldPlan, ground_texel_m: float, rng: np.random.Generator):
        self.plan = plan
        ground = paint_ground(plan, ground_texel_m, rng)
        self.ground_half = ground.half_extent
        self.ground = MipTexture(ground.image.astype(np.float32) / 255.0, ground_texel_m)
        del ground
        self.detail = DetailField(rng)
        self.facades = [facade_texture(b, rng) for b in plan.buildings]
        self.roofs = [roof_texture(b, rng) for b in plan.buildings]
        self.geometry = {view: build_geometry(plan, view, np.random.default_rng(rng.integers(1 << 31)))
                         for view in ("photos", "satellite")}
        self.scenes = {view: g.raycasting_scene() for view, g in self.geometry.items()}

    def cast(self, view: str, origins: np.ndarray, dirs: np.ndarray) -> dict:
        rays = o3d.core.Tensor(np.hstack([origins, dirs]).astype(np.float32))
        hit = self.scenes[view].cast_rays(rays)
        return {"t": hit["t_hit"].numpy(), "prim": hit["primitive_ids"].numpy().astype(np.int64),
                "normal": hit["primitive_normals"].numpy()}

    def _albedo(self, view, points, prim, footprint):
        geo = self.geometry[view]
        mat = geo.material[prim]
        out = geo.rgb[prim].copy()
        amp = np.full(len(prim), 0.3, np.float32)
        detail_a, detail_b = points[:, 0] + 0.7 * points[:, 2], points[:, 1] - 0.5 * points[:, 2]
        sel = mat == GROUND
        if sel.any():
            u = (points[sel, 0] + self.ground_half) / self.ground.texel_m
            v = (self.ground_half - points[sel, 1]) / self.ground.texel_m
            rgba = self.ground.sample(u, v, footprint[sel])
            out[sel], amp[sel] = rgba[:, :3], rgba[:, 3]
        for i, bld in enumerate(self.plan.buildings):
            on_wall = (mat == FACADE) & (geo.owner[prim] == i)
            if on_wall.any():
                corners = bld.corners
                sides = np.roll(corners, -1, axis=0) - corners
                lengths = np.linalg.norm(sides, axis=1)
                start = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
                k = geo.wall[prim[on_wall]]
                rel = points[on_wall, :2] - corners[k]
                s = start[k] + np.clip(np.sum(rel * sides[k], axis=1) / lengths[k], 0, lengths[k])
                rgba = self.facades[i].sample(s / FACADE_TEXEL_M, (bld.height - points[on_wall, 2]) / FACADE_TEXEL_M,
                                              footprint[on_wall])
                out[on_wall], amp[on_wall] = rgba[:, :3], rgba[:, 3]
                detail_a[on_wall], detail_b[on_wall] = s, points[on_wall, 2]
            on_roof = (mat == ROOF) & (geo.owner[prim] == i)
            if on_roof.any():
                e0, e1 = bld.corners[1] - bld.corners[0], bld.corners[3] - bld.corners[0]
                rel = points[on_roof, :2] - bld.corners[0]
                a = rel @ e0 / np.linalg.norm(e0)
                b = rel @ e1 / np.linalg.norm(e1)
                rgba = self.roofs[i].sample(a / ROOF_TEXEL_M, b / ROOF_TEXEL_M, footprint[on_roof])
                out[on_roof], amp[on_roof] = rgba[:, :3], rgba[:, 3]
        amp[mat == CROWN] = 0.9
        amp[(mat == TRUNK) | (mat == ROOF_BOX)] = 0.4
        amp[mat == CAR] = 0.1
        detail = self.detail.sample(detail_a, detail_b, footprint)
        return out * np.clip(1.0 + amp[:, None] * detail[:, None], 0.05, 2.0)

    def shade(self, view: str, origins, dirs, footprint_of_t, lighting: Lighting, sky) -> np.ndarray:
        """Linear RGB per ray; ``footprint_of_t(t, cos)`` gives the pixel footprint on the surface."""
        hit = self.cast(view, origins, dirs)
        ok = np.isfinite(hit["t"])
        rgb = np.empty((len(dirs), 3), np.float32)
        rgb[~ok] = sky(dirs[~ok])
        t, prim, normal = hit["t"][ok], hit["prim"][ok], hit["normal"][ok]
        d = dirs[ok]
        cos = np.sum(normal * d, axis=1)
        normal[cos > 0] *= -1
        points = origins[ok] + t[:, None] * d
        albedo = self._albedo(view, points, prim, footprint_of_t(t, np.abs(cos)))
        sun = lighting.sun_dir.astype(np.float32)
        lambert = np.clip(normal @ sun, 0, 1)
        if lighting.shadows:
            lit = lambert > 0
            shadow_origins = points[lit] + normal[lit] * 0.02
            blocked = self.scenes[view].test_occlusions(
                o3d.core.Tensor(np.hstack([shadow_origins, np.tile(sun, (lit.sum(), 1))]).astype(np.float32))).numpy()
            lambert[np.flatnonzero(lit)[blocked]] = 0
        light = np.asarray(lighting.ambient, np.float32) + lambert[:, None] * np.asarray(lighting.sun, np.float32)
        rgb[ok] = albedo * light
        return rgb


def sky_gradient(dirs: np.ndarray) -> np.ndarray:
    up = np.clip(dirs[:, 2], 0, 1)[:, None]
    return (1 - up) * np.array([0.85, 0.88, 0.92], np.float32) + up * np.array([0.42, 0.58, 0.85], np.float32)


def to_srgb8(linear: np.ndarray) -> np.ndarray:
    return (np.clip(linear, 0, 1) ** (1 / 2.2) * 255 + 0.5).astype(np.uint8)
