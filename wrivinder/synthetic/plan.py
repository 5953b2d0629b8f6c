"""The procedural layout of a synthetic place: a street grid of blocks with roads,
sidewalks, lawns, parking lots, plazas, buildings, trees and cars, all in the scene's
local metric frame (x east, y north, z up; metres)."""

from dataclasses import dataclass, field

import numpy as np

ROAD_W, SIDEWALK_W = 10.0, 3.0
BLOCK_U, BLOCK_V = 64.0, 48.0  # block interior inside the sidewalks
PITCH_U, PITCH_V = BLOCK_U + 2 * SIDEWALK_W + ROAD_W, BLOCK_V + 2 * SIDEWALK_W + ROAD_W


@dataclass
class Building:
    corners: np.ndarray  # (4, 2) footprint, counter-clockwise
    height: float
    facade_rgb: tuple
    roof_rgb: tuple
    storey_m: float
    bay_m: float
    door_s: float | None = None  # facade coordinate of the entrance on wall 0


@dataclass
class Tree:
    xy: tuple
    crown_r: float
    crown_h: float
    trunk_h: float
    rgb: tuple


@dataclass
class Car:
    xy: tuple
    yaw: float
    rgb: tuple
    in_photos: bool
    in_satellite: bool


@dataclass
class GroundPatch:
    kind: str  # asphalt, sidewalk, lawn, parking, plaza, gravel
    polygon: np.ndarray  # (N, 2) world xy


@dataclass
class WorldPlan:
    half_extent: float
    grid_rotation: float  # radians, grid u axis from east, counter-clockwise
    patches: list = field(default_factory=list)
    lines: list = field(default_factory=list)  # (p0, p1, width_m, rgb)
    buildings: list = field(default_factory=list)
    trees: list = field(default_factory=list)
    cars: list = field(default_factory=list)
    entrance_xy: np.ndarray | None = None
    entrance_normal: np.ndarray | None = None
    loop_path: np.ndarray | None = None  # closed polyline around the central block

    def to_world(self, uv) -> np.ndarray:
        c, s = np.cos(self.grid_rotation), np.sin(self.grid_rotation)
        uv = np.asarray(uv, float)
        return np.stack([c * uv[..., 0] - s * uv[..., 1], s * uv[..., 0] + c * uv[..., 1]], axis=-1)

    def rect(self, u0, v0, u1, v1) -> np.ndarray:
        return self.to_world([[u0, v0], [u1, v0], [u1, v1], [u0, v1]])


def _colour(rng, base, spread=0.06):
    return tuple(float(np.clip(b + rng.normal(0, spread), 0.03, 0.97)) for b in base)


FACADES = [(0.62, 0.34, 0.26), (0.78, 0.72, 0.60), (0.60, 0.61, 0.62), (0.85, 0.82, 0.74), (0.45, 0.40, 0.36)]
ROOFS = [(0.42, 0.42, 0.44), (0.55, 0.53, 0.50), (0.30, 0.31, 0.33), (0.66, 0.64, 0.60)]
CARS = [(0.8, 0.8, 0.82), (0.1, 0.1, 0.12), (0.6, 0.08, 0.08), (0.15, 0.25, 0.55), (0.5, 0.5, 0.52), (0.9, 0.9, 0.88)]


def _building(plan, rng, u0, v0, u1, v1, door_on_front=False):
    corners = plan.rect(u0, v0, u1, v1)
    b = Building(corners=corners, height=float(rng.uniform(7, 16)),
                 facade_rgb=_colour(rng, FACADES[rng.integers(len(FACADES))]),
                 roof_rgb=_colour(rng, ROOFS[rng.integers(len(ROOFS))], 0.04), storey_m=float(rng.uniform(3.2, 3.8)),
                 bay_m=float(rng.uniform(2.6, 3.6)))
    if door_on_front:
        b.door_s = (u1 - u0) / 2
    plan.buildings.append(b)
    return b


def _tree_at(plan, rng, uv):
    r = float(rng.uniform(1.8, 3.2))
    plan.trees.append(Tree(tuple(plan.to_world(np.asarray(uv, float))), r, float(rng.uniform(1.6, 2.4) * r),
                           float(rng.uniform(1.8, 3.0)), _colour(rng, (0.18, 0.34, 0.12), 0.05)))


def _trees_along(plan, rng, p0, p1, spacing, jitter=1.0):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    length = float(np.hypot(*(p1 - p0)))
    for t in np.arange(spacing / 2, length, spacing) / length:
        _tree_at(plan, rng, p0 + t * (p1 - p0) + rng.normal(0, jitter, 2))


def _cars_in_rows(plan, rng, u0, v0, u1, v1, stall_w=2.6, p_photo=0.5, p_sat=0.6):
    for u in np.arange(u0 + stall_w / 2, u1 - stall_w / 2, stall_w):
        for v, yaw in ((v0 + 2.6, np.pi / 2), (v1 - 2.6, -np.pi / 2)):
            in_photos, in_sat = rng.random() < p_photo, rng.random() < p_sat
            if in_photos or in_sat:
                plan.cars.append(Car(tuple(plan.to_world([u, v])), yaw + plan.grid_rotation,
                                     CARS[rng.integers(len(CARS))], in_photos, in_sat))
        for uu in (u0, u + stall_w / 2):
            for v in (v0, v1):
                plan.lines.append((plan.to_world([uu, v]), plan.to_world([uu, v + (5.2 if v == v0 else -5.2)]), 0.12,
                                   (0.9, 0.9, 0.85)))


def _block(plan, rng, bu, bv, kind):
    """Fill the block interior centred at grid (bu, bv)."""
    u0, v0, u1, v1 = bu - BLOCK_U / 2, bv - BLOCK_V / 2, bu + BLOCK_U / 2, bv + BLOCK_V / 2
    plan.patches.append(GroundPatch("lawn", plan.rect(u0, v0, u1, v1)))
    if kind == "parking":
        plan.patches.append(GroundPatch("parking", plan.rect(u0 + 3, v0 + 3, u1 - 3, v1 - 3)))
        _cars_in_rows(plan, rng, u0 + 4, v0 + 3, u1 - 4, v1 - 3)
        _trees_along(plan, rng, (u0 + 1.2, v0 + 1.2), (u1 - 1.2, v0 + 1.2), 9.0, 0.3)
    elif kind == "plaza":
        plan.patches.append(GroundPatch("plaza", plan.rect(u0 + 2, v0 + 2, u1 - 2, v1 - 2)))
        for uv in rng.uniform([u0 + 6, v0 + 6], [u1 - 6, v1 - 6], (6, 2)):
            _tree_at(plan, rng, uv)
    elif kind == "park":
        plan.patches.append(GroundPatch("gravel", plan.rect(u0, bv - 1.5, u1, bv + 1.5)))
        for uv in rng.uniform([u0 + 3, v0 + 3], [u1 - 3, v1 - 3], (12, 2)):
            if abs(uv[1] - bv) > 3:
                _tree_at(plan, rng, uv)
    else:  # buildings
        w, d = rng.uniform(24, 40), rng.uniform(18, 30)
        cu, cv = bu + rng.uniform(-6, 6), bv + rng.uniform(-4, 4)
        _building(plan, rng, cu - w / 2, cv - d / 2, cu + w / 2, cv + d / 2)
        plan.patches.append(GroundPatch("sidewalk", plan.rect(cu - 1.5, v0, cu + 1.5, cv - d / 2)))
        _trees_along(plan, rng, (u0 + 2, v1 - 2), (u1 - 2, v1 - 2), 10.0)


def _entrance_features(plan, rng, u0, v0, u1, v1):
    """What makes one entrance plaza unlike another, seen from the ground and from above:
    a band of brick paving from one side past the door, then flower beds and lawn islands
    off the walkway to the door, laid out at random so the plaza is not symmetric about it."""
    door_u, walkway = (u0 + u1) / 2, 1.8
    band_v = rng.uniform(v0 + 2, v1 - 3)  # a brick band across the plaza, off centre
    band_u0, band_u1 = (u0, door_u + rng.uniform(1, 6)) if rng.random() < 0.5 else (door_u - rng.uniform(1, 6), u1)
    plan.patches.append(GroundPatch("brick", plan.rect(band_u0, band_v, band_u1, band_v + rng.uniform(1.0, 1.8))))
    placed = []
    for kind in rng.permutation(["flowers_red", "flowers_yellow", "lawn", "flowers_red",
                                 "lawn"])[:int(rng.integers(3, 6))]:
        for _ in range(30):
            w, d = rng.uniform(2.0, 5.0), rng.uniform(1.0, 2.5)
            cu, cv = rng.uniform(u0 + w / 2 + 0.5, u1 - w / 2 - 0.5), rng.uniform(v0 + d / 2 + 0.5, v1 - d / 2 - 0.5)
            clear_of_walkway = abs(cu - door_u) > w / 2 + walkway
            clear_of_others = all(abs(cu - pu) > (w + pw) / 2 + 1 or abs(cv - pv) > (d + pd) / 2 + 1
                                  for pu, pv, pw, pd in placed)
            if clear_of_walkway and clear_of_others:
                placed.append((cu, cv, w, d))
                plan.patches.append(GroundPatch(kind, plan.rect(cu - w / 2, cv - d / 2, cu + w / 2, cv + d / 2)))
                break


def _central_block(plan, rng, kind):
    """The photographed block: a main building whose entrance faces -v, a plaza before it."""
    u0, v0, u1, v1 = -BLOCK_U / 2, -BLOCK_V / 2, BLOCK_U / 2, BLOCK_V / 2
    plan.patches.append(GroundPatch("lawn", plan.rect(u0, v0, u1, v1)))
    w, d = (34.0, 22.0) if kind == "image_density" else (40.0, 26.0)
    bv0 = v0 + (14.0 if kind == "image_density" else 11.0)
    b = _building(plan, rng, -w / 2, bv0, w / 2, bv0 + d, door_on_front=True)
    b.height = float(rng.uniform(9, 14))
    plan.patches.append(GroundPatch("plaza", plan.rect(-11, v0, 11, bv0)))
    if kind == "image_density":
        _entrance_features(plan, rng, -11, v0, 11, bv0)
    plan.patches.append(GroundPatch("gravel", plan.rect(u0 + 2, v0 + 3, -14, v0 + 6)))
    plan.patches.append(GroundPatch("parking", plan.rect(15, v0 + 1, u1 - 1, bv0 - 1)))
    _cars_in_rows(plan, rng, 16, v0 + 1, u1 - 2, bv0 - 1, p_photo=0.6, p_sat=0.6)
    for uv in ((-14.5, v0 + 9.5), (-24, v0 + 9), (-27, bv0 + d - 2), (27, bv0 + d + 3), (-20, v1 - 3), (8, v1 - 3)):
        _tree_at(plan, rng, np.asarray(uv) + rng.normal(0, 0.3, 2))
    plan.entrance_xy = plan.to_world([0.0, bv0])
    plan.entrance_normal = plan.to_world([0.0, -1.0])
    r, off_u, off_v = 3.0, BLOCK_U / 2 + SIDEWALK_W / 2, BLOCK_V / 2 + SIDEWALK_W / 2
    path = []
    for cu, cv, a0 in ((off_u - r, -off_v + r, -np.pi / 2), (off_u - r, off_v - r, 0.0),
                       (-off_u + r, off_v - r, np.pi / 2), (-off_u + r, -off_v + r, np.pi)):
        for a in np.linspace(a0, a0 + np.pi / 2, 8):
            path.append((cu + r * np.cos(a), cv + r * np.sin(a)))
    plan.loop_path = plan.to_world(np.asarray(path))


def plan_world(rng: np.random.Generator, half_extent: float, grid_rotation_deg: float, kind: str) -> WorldPlan:
    """Lay out the blocks and streets that cover ``[-half_extent, half_extent]^2``."""
    plan = WorldPlan(half_extent=half_extent, grid_rotation=np.radians(grid_rotation_deg))
    reach = half_extent * 1.5
    plan.patches.append(GroundPatch("asphalt", plan.rect(-reach, -reach, reach, reach)))
    nu, nv = int(np.ceil(reach / PITCH_U)), int(np.ceil(reach / PITCH_V))
    for iu in range(-nu, nu + 1):
        for iv in range(-nv, nv + 1):
            bu, bv = iu * PITCH_U, iv * PITCH_V
            hu, hv = BLOCK_U / 2 + SIDEWALK_W, BLOCK_V / 2 + SIDEWALK_W
            plan.patches.append(GroundPatch("sidewalk", plan.rect(bu - hu, bv - hv, bu + hu, bv + hv)))
            if iu == 0 and iv == 0:
                _central_block(plan, rng, kind)
            else:
                _block(plan, rng, bu, bv,
                       rng.choice(["buildings", "buildings", "buildings", "parking", "plaza", "park"]))
    for iu in range(-nu, nu + 2):  # road markings: dashed centre lines and crosswalks
        u = (iu - 0.5) * PITCH_U
        for v in np.arange(-reach, reach, 6.0):
            plan.lines.append((plan.to_world([u, v]), plan.to_world([u, v + 3.0]), 0.15, (0.92, 0.8, 0.3)))
    for iv in range(-nv, nv + 2):
        v = (iv - 0.5) * PITCH_V
        for u in np.arange(-reach, reach, 6.0):
            plan.lines.append((plan.to_world([u, v]), plan.to_world([u + 3.0, v]), 0.15, (0.95, 0.95, 0.95)))
        for iu in range(-nu, nu + 2):
            u = (iu - 0.5) * PITCH_U
            for k in range(-4, 5):  # zebra stripes across the road before the intersection
                vv = v + ROAD_W / 2 + 1.5
                plan.lines.append((plan.to_world([u + k * 1.0, vv]), plan.to_world([u + k * 1.0, vv + 2.5]), 0.5,
                                   (0.93, 0.93, 0.93)))
    return plan
