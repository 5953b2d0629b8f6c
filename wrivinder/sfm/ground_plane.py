"""The ground around a registered photo, and where its pixels meet it.

The ground is locally a plane: the model points that a photo and its registered partners see,
where a plane below the camera and near the model's up holds enough of them. A pixel of the
photo meets it along its ray, only where the ground is (the model points nearest to the pixel
lie on the plane, or none is near it and the ray meets the plane within the ground seen), and
not at grazing range; near the hit the plane is refitted to the ground
points close by, so a sloped or cambered road is followed. ``ground_resection`` poses the
photos the mapper left out on such points.
"""

from dataclasses import dataclass

import numpy as np
import pycolmap

from ..zenith.vertical import find_vertical, ransac_plane
from .model import camera_poses, sparse_points

# The plane of the ground around a photo: points within 1 % of their median distance from the
# camera, a normal within 25 degrees of the model's up, and at least this many of them.
PLANE_TOLERANCE = 0.01
MAX_TILT_DEG = 25.0
MIN_GROUND_POINTS = 10
PLANE_TRIALS = 300
# A matched pixel is cast onto the ground only where the ground is: 5 of the 6 model points
# nearest to it in the photo lie on the plane, or fewer than 3 model points lie within 1/12 of the
# photo's larger side of it and its ray meets the plane no farther than 90 % of the ground points
# are (ground no second photo saw: on V2 the road beside a walk, where the only verified matches of
# IMG_0054 lie; not the top of a wall that stands where the seen ground ends; ground_resection
# checks the pose drawn from it). Rays that meet the ground more than 15 camera
# heights away graze it and are not cast; near the hit, the plane is refitted to the ground
# points within 4 camera heights (8 or more), so a sloped or cambered road is followed.
NEAREST_PIXELS, NEAREST_ON_GROUND = 6, 5
UNMAPPED_RADIUS_FRACTION, UNMAPPED_MAX_POINTS, UNMAPPED_RANGE_QUANTILE = 1 / 12, 3, 0.9
MAX_RANGE_HEIGHTS = 15.0
LOCAL_RADIUS_HEIGHTS = 4.0
MIN_LOCAL_POINTS = 8


@dataclass
class GroundPatch:
    """The ground around one registered photo, from the 3-D points it and its partners see."""
    points: np.ndarray  # (G, 3) model points on the ground
    pixels: np.ndarray  # (P, 2) where the candidate points project in the photo
    on_ground: np.ndarray  # (P,) bool: which of them are ground
    centre: np.ndarray  # a point of the plane
    normal: np.ndarray  # unit, pointing up to the camera
    height: float  # the camera's height above the plane, model units
    # cast where no model point is near too; False around a photo posed on the ground itself: its
    # pose was never adjusted and its ground is inferred, so only its seen ground is cast (on V2 this
    # changes nothing: the same 141 photos posed with or without it)
    cast_unmapped: bool = True


def model_up(rec: pycolmap.Reconstruction, rng) -> np.ndarray | None:
    """Up in the model, as the zenith stage finds it (ground plane and camera centres); None
    where the model has no ground plane below its cameras."""
    points, _ = sparse_points(rec)
    rotations, centres = camera_poses(rec)
    try:
        return find_vertical(points.astype(np.float64), centres, rotations, rng).up
    except ValueError:
        return None


def _in_photo(rec, image_id, xyz) -> tuple[np.ndarray, np.ndarray]:
    """Pixels of the points in front of the photo and inside it, and which points those are."""
    image = rec.image(image_id)
    camera = rec.cameras[image.camera_id]
    pose = image.cam_from_world()
    in_cam = xyz @ pose.rotation.matrix().T + pose.translation
    front = in_cam[:, 2] > 0
    pixels = np.full((len(xyz), 2), np.nan)
    if front.any():
        pixels[front] = np.asarray(camera.img_from_cam(in_cam[front]))
    inside = front & (pixels[:, 0] >= 0) & (pixels[:, 1] >= 0) & (pixels[:, 0] < camera.width) & (
        pixels[:, 1] < camera.height)
    return pixels[inside], inside


def _plane_ransac(points, camera_centre, up, rng) -> np.ndarray | None:
    """Inlier mask of the ground plane under the camera (most points within tolerance)."""
    tolerance = PLANE_TOLERANCE * np.median(np.linalg.norm(points - camera_centre, axis=1))
    plane = ransac_plane(points, up, tolerance, rng, PLANE_TRIALS, MAX_TILT_DEG, below=camera_centre)
    if plane is None:
        return None
    normal, offset = plane
    return np.abs(points @ normal - offset) < tolerance


def _fit_plane(points, up) -> tuple[np.ndarray, np.ndarray]:
    centre = points.mean(axis=0)
    normal = np.linalg.svd(points - centre, full_matrices=False)[2][2]
    return centre, (normal if normal @ up > 0 else -normal)


def ground_patch(rec, image_id, partner_ids, up, rng) -> GroundPatch | None:
    """The ground around a registered photo from the points it and its registered partners
    (photos it has a verified pair with) see: a leaf or a photo at the model's edge sees
    little of its own; None when no plane of enough ground points fits."""
    ids = set()
    for i in (image_id, *partner_ids):
        ids |= {p.point3D_id for p in rec.image(i).get_observation_points2D()}
    if len(ids) < MIN_GROUND_POINTS:
        return None
    xyz = np.array([rec.points3D[i].xyz for i in sorted(ids)])
    pixels, inside = _in_photo(rec, image_id, xyz)
    xyz = xyz[inside]
    if len(xyz) < MIN_GROUND_POINTS:
        return None
    camera_centre = rec.image(image_id).projection_center()
    on_ground = _plane_ransac(xyz, camera_centre, up, rng)
    if on_ground is None or on_ground.sum() < MIN_GROUND_POINTS:
        return None
    centre, normal = _fit_plane(xyz[on_ground], up)
    return GroundPatch(xyz[on_ground], pixels, on_ground, centre, normal, float(normal @ (camera_centre - centre)))


def lift_to_ground(rec, image_id, patch: GroundPatch, xy) -> np.ndarray:
    """(K, 3) points where the photo's pixels ``xy`` (COLMAP convention) meet the ground; NaN
    rows where a pixel is not on ground or its ray grazes it."""
    image = rec.image(image_id)
    camera = rec.cameras[image.camera_id]
    xy = np.asarray(xy, np.float64).reshape(-1, 2)
    out = np.full((len(xy), 3), np.nan)
    if len(xy) == 0:
        return out
    distance = np.linalg.norm(xy[:, None] - patch.pixels[None], axis=2)
    nearest = np.argsort(distance, axis=1)[:, :NEAREST_PIXELS]
    radius = UNMAPPED_RADIUS_FRACTION * max(camera.width, camera.height)
    unmapped = (distance < radius).sum(axis=1) < UNMAPPED_MAX_POINTS
    mapped = patch.on_ground[nearest].sum(axis=1) >= NEAREST_ON_GROUND
    centre = image.projection_center()
    seen_range = np.quantile(np.linalg.norm(patch.points - centre, axis=1), UNMAPPED_RANGE_QUANTILE)
    rays = np.c_[np.asarray(camera.cam_from_img(xy)), np.ones(len(xy))] @ image.cam_from_world().rotation.matrix()
    for k in np.flatnonzero(mapped | (unmapped & patch.cast_unmapped)):
        hit = _ray_plane(centre, rays[k], patch.centre, patch.normal)
        if hit is None or np.linalg.norm(hit - centre) > MAX_RANGE_HEIGHTS * patch.height:
            continue
        if not mapped[k] and np.linalg.norm(hit - centre) > seen_range:
            continue
        local = patch.points[np.linalg.norm(patch.points - hit, axis=1) < LOCAL_RADIUS_HEIGHTS * patch.height]
        if len(local) >= MIN_LOCAL_POINTS:
            local_centre, local_normal = _fit_plane(local, patch.normal)
            if local_normal @ patch.normal > np.cos(np.radians(MAX_TILT_DEG)):
                hit = _ray_plane(centre, rays[k], local_centre, local_normal)
        if hit is not None:
            out[k] = hit
    return out


def _ray_plane(origin, direction, centre, normal) -> np.ndarray | None:
    """Where the ray meets the plane from above, or None (parallel, or facing away)."""
    denominator = direction @ normal
    if denominator >= -1e-9:
        return None
    return origin + (normal @ (centre - origin)) / denominator * direction

