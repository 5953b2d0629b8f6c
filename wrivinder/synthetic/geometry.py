"""Triangle geometry of a planned world with per-triangle material tables, and the
facade and roof textures of its buildings."""

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from .plan import WorldPlan
from .textures import MipTexture, smooth_noise

GROUND, FACADE, ROOF, CROWN, TRUNK, CAR, ROOF_BOX = range(7)
FACADE_TEXEL_M, ROOF_TEXEL_M = 0.04, 0.08


@dataclass
class Geometry:
    vertices: np.ndarray  # (V, 3) float32
    triangles: np.ndarray  # (T, 3) uint32
    material: np.ndarray  # (T,) int
    owner: np.ndarray  # (T,) building index for FACADE/ROOF, else -1
    wall: np.ndarray  # (T,) wall index 0..3 for FACADE, else -1
    rgb: np.ndarray  # (T, 3) base colour of untextured materials

    def raycasting_scene(self) -> o3d.t.geometry.RaycastingScene:
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.core.Tensor(self.vertices), o3d.core.Tensor(self.triangles))
        return scene


class _Builder:
    def __init__(self):
        self.v, self.t, self.mat, self.owner, self.wall, self.rgb = [], [], [], [], [], []
        self.nv = 0

    def add(self, verts, tris, material, rgb=(0.5, 0.5, 0.5), owner=-1, wall=None):
        verts, tris = np.asarray(verts, np.float32), np.asarray(tris, np.int64)
        self.v.append(verts)
        self.t.append(tris + self.nv)
        self.nv += len(verts)
        n = len(tris)
        self.mat.append(np.full(n, material))
        self.owner.append(np.full(n, owner))
        self.wall.append(np.full(n, -1) if wall is None else np.asarray(wall))
        self.rgb.append(np.tile(np.asarray(rgb, np.float32), (n, 1)))

    def box(self, corners, z0, z1, material, rgb, owner=-1, walls_material=None, top=True):
        """Extruded footprint: 4 walls (2 triangles each) then the top."""
        c = np.asarray(corners, float)
        verts = np.vstack([np.c_[c, np.full(4, z0)], np.c_[c, np.full(4, z1)]])
        tris, wall = [], []
        for k in range(4):
            j = (k + 1) % 4
            tris += [[k, j, 4 + j], [k, 4 + j, 4 + k]]
            wall += [k, k]
        self.add(verts, tris, material if walls_material is None else walls_material, rgb, owner, wall)
        if top:
            self.add(verts, [[4, 5, 6], [4, 6, 7]], material, rgb, owner)

    def geometry(self) -> Geometry:
        return Geometry(np.vstack(self.v), np.vstack(self.t).astype(np.uint32), np.concatenate(self.mat),
                        np.concatenate(self.owner), np.concatenate(self.wall), np.vstack(self.rgb))


def _oriented_rect(xy, yaw, length, width):
    c, s = np.cos(yaw), np.sin(yaw)
    half = np.array([[-length, -width], [length, -width], [length, width], [-length, width]]) / 2
    return np.asarray(xy) + half @ np.array([[c, s], [-s, c]])


def _tree(builder, tree, rng):
    sphere = o3d.geometry.TriangleMesh.create_sphere(radius=1.0, resolution=8)
    v = np.asarray(sphere.vertices)
    bumps = 1.0 + 0.18 * rng.standard_normal(len(v))
    v = v * bumps[:, None] * [tree.crown_r, tree.crown_r, tree.crown_h / 2]
    v += [tree.xy[0], tree.xy[1], tree.trunk_h + tree.crown_h / 2]
    builder.add(v, np.asarray(sphere.triangles), CROWN, tree.rgb)
    trunk = o3d.geometry.TriangleMesh.create_cylinder(radius=0.18, height=tree.trunk_h + 0.5, resolution=8, split=1)
    tv = np.asarray(trunk.vertices) + [tree.xy[0], tree.xy[1], (tree.trunk_h + 0.5) / 2]
    builder.add(tv, np.asarray(trunk.triangles), TRUNK, (0.30, 0.22, 0.15))


def _car(builder, car):
    body = _oriented_rect(car.xy, car.yaw, 4.4, 1.85)
    builder.box(body, 0.25, 1.0, CAR, car.rgb)
    cabin = _oriented_rect(car.xy, car.yaw, 2.4, 1.6)
    builder.box(cabin, 1.0, 1.45, CAR, np.asarray(car.rgb) * 0.9, walls_material=CAR, top=False)
    builder.add(np.c_[cabin, np.full(4, 1.45)], [[0, 1, 2], [0, 2, 3]], CAR, car.rgb)
    builder.rgb[-2][:] = (0.08, 0.09, 0.11)  # cabin sides are windows


def build_geometry(plan: WorldPlan, view: str, rng: np.random.Generator) -> Geometry:
    """Triangles of the world as seen by ``view`` ('photos' or 'satellite'): parked cars differ."""
    b = _Builder()
    h = plan.half_extent * 1.5
    b.add([[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]], [[0, 1, 2], [0, 2, 3]], GROUND)
    for i, bld in enumerate(plan.buildings):
        b.box(bld.corners, 0.0, bld.height, ROOF, bld.roof_rgb, owner=i, walls_material=FACADE)
        for _ in range(int(rng.integers(0, 4))):  # rooftop plant rooms and HVAC units
            e0 = bld.corners[1] - bld.corners[0]
            e1 = bld.corners[3] - bld.corners[0]
            centre = bld.corners[0] + rng.uniform(0.2, 0.8) * e0 + rng.uniform(0.2, 0.8) * e1
            yaw = np.arctan2(e0[1], e0[0])
            rect = _oriented_rect(centre, yaw, rng.uniform(1.5, 5), rng.uniform(1.5, 4))
            b.box(rect, bld.height, bld.height + rng.uniform(0.8, 2.5), ROOF_BOX, (0.70, 0.70, 0.70))
    for tree in plan.trees:
        _tree(b, tree, rng)
    for car in plan.cars:
        if (car.in_photos if view == "photos" else car.in_satellite):
            _car(b, car)
    return b.geometry()


def facade_texture(bld, rng) -> MipTexture:
    """Walls unrolled along the perimeter: plinth, storeys of windows, the entrance door.
    RGB albedo plus an alpha channel giving the fine-detail amplitude."""
    sides = np.linalg.norm(np.roll(bld.corners, -1, axis=0) - bld.corners, axis=1)
    w_px, h_px = int(np.ceil(sides.sum() / FACADE_TEXEL_M)), int(np.ceil(bld.height / FACADE_TEXEL_M))
    s = (np.arange(w_px) + 0.5) * FACADE_TEXEL_M
    z = bld.height - (np.arange(h_px) + 0.5) * FACADE_TEXEL_M  # row 0 at the roof line
    ss, zz = np.meshgrid(s, z)
    base = np.asarray(bld.facade_rgb, np.float32)
    tone = 0.85 + 0.3 * smooth_noise((h_px, w_px), 2.0 / FACADE_TEXEL_M, rng)
    img = np.empty((h_px, w_px, 4), np.float32)
    img[..., :3] = base * tone[..., None]
    img[..., 3] = 0.45
    wall_start = np.concatenate([[0.0], np.cumsum(sides)[:-1]])
    s_local = ss - wall_start[np.searchsorted(wall_start, ss, side="right") - 1]
    storey = zz // bld.storey_m
    in_storey = zz - storey * bld.storey_m
    bay = (s_local + 0.5 * bld.bay_m) % bld.bay_m
    window = (in_storey > 0.9) & (in_storey < 2.4) & (np.abs(bay - bld.bay_m / 2) < 0.65) & (zz < bld.height - 0.8)
    frame = window & ((in_storey < 0.98) | (in_storey > 2.32) | (np.abs(bay - bld.bay_m / 2) > 0.57))
    glass_var = smooth_noise((h_px, w_px), 1.5 / FACADE_TEXEL_M, rng)
    img[window] = np.c_[0.10 + 0.12 * glass_var[window, None] * [1.0, 1.1, 1.3], np.full(window.sum(), 0.1)]
    img[frame, :3] = 0.85
    img[zz < 0.45, :3] *= 0.6
    img[(zz > bld.height - 0.5), :3] *= 0.8
    if bld.door_s is not None:
        door = (np.abs(ss - bld.door_s) < 1.1) & (zz < 2.6)
        img[door, :3] = (0.25, 0.16, 0.10)
        img[door & (np.abs(ss - bld.door_s) < 0.9) & (zz > 0.3) & (zz < 2.3), :3] = (0.15, 0.18, 0.2)
        img[(np.abs(ss - bld.door_s) < 2.0) & (zz > 2.8) & (zz < 3.3), :3] = (0.85, 0.75, 0.2)  # sign board
    return MipTexture(np.clip(img, 0, 1), FACADE_TEXEL_M)


def roof_texture(bld, rng) -> MipTexture:
    """Roof albedo in roof coordinates (along wall 0, along wall 3): gravel tone, parapet, vents."""
    e0 = np.linalg.norm(bld.corners[1] - bld.corners[0])
    e1 = np.linalg.norm(bld.corners[3] - bld.corners[0])
    w_px, h_px = int(np.ceil(e0 / ROOF_TEXEL_M)), int(np.ceil(e1 / ROOF_TEXEL_M))
    img = np.empty((h_px, w_px, 4), np.float32)
    img[..., :3] = np.asarray(bld.roof_rgb) * (0.8 + 0.4 * smooth_noise((h_px, w_px), 4 / ROOF_TEXEL_M, rng))[..., None]
    img[..., 3] = 0.3
    rim = int(0.5 / ROOF_TEXEL_M)
    img[:rim, :, :3] = img[-rim:, :, :3] = img[:, :rim, :3] = img[:, -rim:, :3] = 0.8
    for _ in range(int(e0 * e1 / 40)):
        x, y = rng.integers(rim, max(w_px - rim - 8, rim + 1)), rng.integers(rim, max(h_px - rim - 8, rim + 1))
        img[y:y + 8, x:x + 8, :3] = rng.uniform(0.15, 0.9)
    return MipTexture(img, ROOF_TEXEL_M)
