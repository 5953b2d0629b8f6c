"""The photos still left out, matched with registered neighbours on top-down views of the ground.

A photo that looks across a road at bare asphalt sees its ground at a slant that no neighbour
shares, and SIFT on the photos themselves matches it at chance level: on V2, IMG_0050, 0102 and
0134 have no verified pair at all, even with denser features (``left_out_features``). Seen from
above, the same asphalt is the same picture in both photos up to a turn and a shift. So each
registered neighbour's ground is drawn top-down, at one scale for the whole model, from its pose,
level with the model's up and at its camera's height over the ground points it sees
(``ground_plane``); the left-out photo's is drawn too, at each pitch over
the ground that the model's photos are held at, since its own tilt is not known. Matches between
the views that one turn and shift in the plane holds are the neighbour's ground points seen in
the left-out photo, and an absolute pose from them (``ground_resection.pose_from_ground``) poses
it. The photo's view is then drawn again from the pose found, matched and posed again, so that
its last pose rests on views drawn from its own tilt and height; those views are matched only
with the neighbours that see the ground they draw (on V2 2-6 of 10-15: the same poses, 49 -> 42 s).

A pose must also hold the epipolar geometry of the photo's verified pairs with the model, as
``ground_resection`` asks; where it has none, the view's matches are all it rests on. That is
safe on flat ground only: on R1 (drone photos over roofs and trees) the views alone posed
registered photos taken out of the model 0.6-8.7 m off, and their pairs refused every such pose
(benchmarks/README.md, sessions 22-23). So a match is not used where an SfM point the neighbour
sees near it stands off the plane it is cast on, and a photo with no verified pair uses only
neighbours whose views draw mostly ground. On R1 that leaves 2 of 11 such poses, but one of
them can still be 4.5 m off (the truth itself is 0.5 m off); V2's SfM still poses its five.
The photo joins its model as a leaf, as in ``ground_resection``, with its pose and no
observations; cameras_gps.csv marks it ``top_down``.
"""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import cv2
import numpy as np
import pycolmap
from scipy.spatial import cKDTree

from .ground_plane import ground_patch, model_up
from .ground_resection import Correspondences, LeafPhoto, add_leaf, holds_pairs, pose_from_ground
from .left_out_features import strongest_partners
from .matching import verified_pair_matches
from .pairs import capture_order, names_look_sequential

# The view: a pixel of 1/80 of the model's median camera height (2 cm at eye level), 6 heights
# either side and from 0.6 to 8 heights ahead (1-13 m): farther ground is drawn from too few of
# the photo's pixels to match.
PIXEL_HEIGHTS = 1 / 80
HALF_WIDTH_HEIGHTS = 6.0
NEAR_HEIGHTS, FAR_HEIGHTS = 0.6, 8.0
# The left-out photo's pitch is tried in steps of 6 degrees over the model's photos' pitches
# (2nd to 98th percentile, each within half a step of one tried), with no roll; the views drawn again
# from the pose found then take it to its own. (Views of twice the pixel, a quarter of the
# cost, lose the asphalt's grain: on V2 two of five photos then find no match at any pitch.)
PITCH_STEP_DEG = 6.0
# SIFT on the views at a low contrast threshold (asphalt is faint), mutual nearest neighbours
# passing Lowe's ratio test, and a turn, shift and scale in RANSAC within 3 view pixels (6 cm at
# eye level); a neighbour counts with this many matches that hold it, at a scale within 1.5x of 1
# (a pitch tried 3 degrees off scales the view by less). Views that share no ground hold at most
# 10 such matches on V2, at any scale; many more at a scale near 0, all on one spot.
CONTRAST_THRESHOLD = 0.01
RATIO = 0.85
RANSAC_PX = 3.0
MIN_VIEW_MATCHES = 15
MAX_SCALE_RATIO = 1.5
# A neighbour's ground counts only where its camera stands within 25 % of the median height of
# the neighbours' cameras over their ground: a plane far from that is not the ground (on V2 a few
# photos' planes put the camera 0.1-0.4 of the usual height above it, or 1.6 times it).
MAX_HEIGHT_ERROR = 0.25
# The view drawn from the pose found, matched and posed again, this many times; on the last, a
# neighbour counts only where its view matches at a scale within 5 % of 1 (both views drawn at
# the right height), the sign that its ground and the photo's pose agree.
REDRAWS = 2
MAX_SCALE_ERROR = 0.05
# The views drawn from a pose are matched only with the neighbours that see their ground, within
# this many camera heights of it (1.6 m at eye level) for the pose's error.
SHARED_MARGIN_HEIGHTS = 1.0
# A match counts only where the model does not say the neighbour's pixel is off its ground: no
# SfM point the neighbour sees within OFF_GROUND_PX of it stands more than OFF_GROUND_HEIGHTS
# camera heights (16 cm at eye level) above or below the plane it is cast on: a roof or a tree
# seen from a drone, a car at eye level. Bare asphalt holds few points, so a match with none near
# is kept, and the views are what places it.
OFF_GROUND_PX = 8.0
OFF_GROUND_HEIGHTS = 0.1
# For a photo with no verified pair with the model, whose views are all its pose rests on, a
# neighbour's view is used only where at most this share of the SfM points its photo sees on
# the view's ground stand off it: the view draws a plane, and from a drone the ground 1-8
# heights ahead is roofs and trees. Per photo, that share is at most 0.09-0.10 for 9 photos in 10
# on V1 and V2 (eye level) and at least 0.31 for 9 in 10 on R1 (drone; benchmarks/README.md,
# session 23).
MAX_OFF_GROUND_SHARE = 0.25


@dataclass(frozen=True)
class ViewGrid:
    """Where the top-down views sample the ground, in model units in each photo's own frame on
    its ground: x to its right, y ahead, the origin below the camera."""
    pixel: float
    xs: np.ndarray  # (W,) column centres
    ys: np.ndarray  # (H,) row centres, far to near

    @classmethod
    def for_height(cls, height: float) -> "ViewGrid":
        pixel = PIXEL_HEIGHTS * height
        xs = np.arange(-HALF_WIDTH_HEIGHTS * height, HALF_WIDTH_HEIGHTS * height, pixel)
        ys = np.arange(FAR_HEIGHTS * height, NEAR_HEIGHTS * height, -pixel)
        return cls(pixel, xs, ys)

    @cached_property
    def points(self) -> np.ndarray:
        """(H * W, 2) ground x, y of every pixel, row by row: each view drawn on the grid samples them."""
        gx, gy = np.meshgrid(self.xs, self.ys)
        return np.c_[gx.ravel(), gy.ravel()]

    def holds(self, ground_xy) -> np.ndarray:
        """Which ground points (x, y in a photo's frame) the views sample."""
        ground_xy = np.asarray(ground_xy, np.float64).reshape(-1, 2)
        return ((np.abs(ground_xy[:, 0]) <= self.xs[-1]) & (ground_xy[:, 1] <= self.ys[0])
                & (ground_xy[:, 1] >= self.ys[-1]))

    def ground_xy(self, view_xy) -> np.ndarray:
        """(K, 2) ground x, y of view pixels (x right, y down)."""
        view_xy = np.asarray(view_xy, np.float64).reshape(-1, 2)
        return np.c_[self.xs[0] + view_xy[:, 0] * self.pixel, self.ys[0] - view_xy[:, 1] * self.pixel]

    def view_xy(self, ground_xy) -> np.ndarray:
        """(K, 2) view pixels (x right, y down) of ground x, y: ``ground_xy``'s inverse."""
        ground_xy = np.asarray(ground_xy, np.float64).reshape(-1, 2)
        return np.c_[(ground_xy[:, 0] - self.xs[0]) / self.pixel, (self.ys[0] - ground_xy[:, 1]) / self.pixel]


@dataclass(frozen=True)
class GroundFrame:
    """A photo's frame on its ground: ``cam_from_local`` turns x right, y ahead, z up into the
    camera's axes; the camera is ``height`` above ``foot``; ``right`` and ``ahead`` are the
    model's directions of x and y."""
    cam_from_local: np.ndarray
    height: float
    foot: np.ndarray
    right: np.ndarray
    ahead: np.ndarray

    @classmethod
    def of_pose(cls, cam_from_world: np.ndarray, centre, normal, height: float) -> "GroundFrame":
        """From a camera-from-world rotation, the camera's centre and its ground's up and height."""
        axis = cam_from_world[2] - (cam_from_world[2] @ normal) * normal  # the optical axis on the ground
        ahead = axis / np.linalg.norm(axis)
        right = np.cross(ahead, normal)
        return cls(cam_from_world @ np.stack([right, ahead, normal], axis=1), height,
                   np.asarray(centre) - height * normal, right, ahead)

    @classmethod
    def of_pitch(cls, pitch_deg: float, height: float) -> "GroundFrame":
        """A camera looking ahead, ``pitch_deg`` up (negative: down), with no roll."""
        c, s = np.cos(np.radians(pitch_deg)), np.sin(np.radians(pitch_deg))
        level = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])  # x right, y down, z ahead
        return cls(np.array([[1.0, 0, 0], [0, c, s], [0, -s, c]]) @ level, height, np.zeros(3),
                   np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))

    @property
    def normal(self) -> np.ndarray:
        return np.cross(self.right, self.ahead)

    def pitch_deg(self) -> float:
        return float(np.degrees(np.arcsin(np.clip(self.cam_from_local[2, 2], -1, 1))))

    def photo_xy(self, camera: pycolmap.Camera, ground_xy) -> np.ndarray:
        """(K, 2) photo pixels (COLMAP's convention) of ground points; NaN behind the camera."""
        ground_xy = np.asarray(ground_xy, np.float64).reshape(-1, 2)
        in_cam = ground_xy @ self.cam_from_local[:, :2].T - self.height * self.cam_from_local[:, 2]
        front = in_cam[:, 2] > 0.05 * self.height
        if front.all():  # a view's whole grid, as a rule: no copy of its half a million points
            return np.asarray(camera.img_from_cam(in_cam))
        out = np.full((len(ground_xy), 2), np.nan)
        if front.any():
            out[front] = np.asarray(camera.img_from_cam(in_cam[front]))
        return out

    def ground_of(self, camera: pycolmap.Camera, photo_xy) -> np.ndarray:
        """(K, 2) ground x, y where the rays of photo pixels (COLMAP's convention) meet the
        ground; NaN where a ray does not point down."""
        rays = np.c_[np.asarray(camera.cam_from_img(np.asarray(photo_xy, np.float64).reshape(-1, 2))),
                     np.ones(len(photo_xy))] @ self.cam_from_local  # in the local frame
        down = rays[:, 2] < -1e-9
        out = np.full((len(rays), 2), np.nan)
        out[down] = rays[down, :2] * (self.height / -rays[down, 2:3])
        return out

    def world(self, ground_xy) -> np.ndarray:
        ground_xy = np.asarray(ground_xy, np.float64).reshape(-1, 2)
        return self.foot + ground_xy[:, :1] * self.right + ground_xy[:, 1:2] * self.ahead

    def local(self, world) -> np.ndarray:
        """(K, 2) ground x, y in this frame of model points (their height dropped): ``world``'s inverse."""
        offset = np.asarray(world, np.float64).reshape(-1, 3) - self.foot
        return np.c_[offset @ self.right, offset @ self.ahead]


def draw_view(photo: np.ndarray, camera: pycolmap.Camera, frame: GroundFrame, grid: ViewGrid):
    """The photo's ground drawn top-down on ``grid`` (grey), and the mask of the pixels it covers."""
    xy = frame.photo_xy(camera, grid.points) - 0.5  # COLMAP's pixel centres are at .5
    shape = (len(grid.ys), len(grid.xs))
    map_x = np.nan_to_num(xy[:, 0], nan=-1.0).reshape(shape).astype(np.float32)
    map_y = np.nan_to_num(xy[:, 1], nan=-1.0).reshape(shape).astype(np.float32)
    view = cv2.remap(photo, map_x, map_y, cv2.INTER_LINEAR, borderValue=0)
    covered = (map_x >= 0) & (map_y >= 0) & (map_x <= photo.shape[1] - 1) & (map_y <= photo.shape[0] - 1)
    return view, covered


class ViewFeatures:
    """A view's SIFT keypoints (K, 2) and descriptors."""

    def __init__(self, view: np.ndarray, covered: np.ndarray):
        mask = cv2.erode(covered.astype(np.uint8) * 255, np.ones((9, 9), np.uint8))
        found, self.descriptors = cv2.SIFT_create(contrastThreshold=CONTRAST_THRESHOLD).detectAndCompute(view, mask)
        self.xy = np.array([k.pt for k in found], np.float64).reshape(-1, 2)
        self._index = None

    def __len__(self) -> int:
        return len(self.xy)

    def index(self) -> cv2.FlannBasedMatcher:
        """FLANN kd-trees over the descriptors, built once (a registered photo's view is matched
        with many); one thread at a time may search them."""
        if self._index is None:
            self._index = cv2.FlannBasedMatcher({"algorithm": 1, "trees": 4}, {"checks": 32})
            self._index.add([self.descriptors])
            self._index.train()
        return self._index


def view_matches(a: ViewFeatures, b: ViewFeatures) -> tuple[np.ndarray, float]:
    """(M, 2) indices of ``a``'s and ``b``'s keypoints, each the other's nearest and passing the
    ratio test both ways, that one turn, shift and scale between the views holds; and that scale.
    ``b`` is the view matched with many (its kd-trees are kept)."""
    if len(a) < MIN_VIEW_MATCHES or len(b) < MIN_VIEW_MATCHES:
        return np.zeros((0, 2), np.int64), 0.0
    forward = _ratio_nearest(b.index().knnMatch(a.descriptors, k=2))
    if len(forward) < MIN_VIEW_MATCHES:
        return np.zeros((0, 2), np.int64), 0.0
    matched = sorted(set(forward.values()))  # asked back, exactly, only for these: the rest cannot pair
    nearest = cv2.BFMatcher(cv2.NORM_L2).knnMatch(b.descriptors[matched], a.descriptors, k=2)
    backward = {matched[k]: i for k, i in _ratio_nearest(nearest).items()}
    pairs = np.array([(i, j) for i, j in forward.items() if backward.get(j) == i], np.int64).reshape(-1, 2)
    if len(pairs) < MIN_VIEW_MATCHES:
        return np.zeros((0, 2), np.int64), 0.0
    cv2.setRNGSeed(0)
    similarity, inliers = cv2.estimateAffinePartial2D(a.xy[pairs[:, 0]], b.xy[pairs[:, 1]], method=cv2.RANSAC,
                                                      ransacReprojThreshold=RANSAC_PX, maxIters=5000)
    if similarity is None:
        return np.zeros((0, 2), np.int64), 0.0
    return pairs[inliers.ravel() > 0], float(np.sqrt(abs(np.linalg.det(similarity[:, :2]))))


def _ratio_nearest(knn) -> dict[int, int]:
    return {m.queryIdx: m.trainIdx for m, n in (p for p in knn if len(p) == 2) if m.distance < RATIO * n.distance}


@dataclass
class Neighbour:
    """A registered photo's top-down view and the frame it was drawn in, with the pixels of the
    SfM points it sees off that frame's ground."""
    image_id: int
    name: str
    frame: GroundFrame
    features: ViewFeatures
    camera: pycolmap.Camera
    off_ground: cKDTree | None  # None: it sees no point off its ground
    off_ground_share: float  # of the points it sees on its view's ground, the share off it

    def on_ground(self, ground_xy) -> np.ndarray:
        """Which of the ground points (x, y in its frame) no point off the ground stands near
        in its photo."""
        if self.off_ground is None or not len(ground_xy):
            return np.ones(len(ground_xy), bool)
        near = self.off_ground.query_ball_point(self.frame.photo_xy(self.camera, ground_xy), OFF_GROUND_PX)
        return np.array([not found for found in near], bool)


def pitch_range(frames: list[GroundFrame]) -> np.ndarray:
    """The pitches to try a left-out photo at: the model's photos' (module constants)."""
    pitches = [frame.pitch_deg() for frame in frames]
    low, high = np.percentile(pitches, [2, 98])
    steps = int(np.ceil((high - low) / PITCH_STEP_DEG))  # centred on the span: each within half a step
    return (low + high) / 2 + PITCH_STEP_DEG * (np.arange(steps + 1) - steps / 2)


def pitch_order(pitches, frames: list[GroundFrame]) -> list[float]:
    """``pitches`` in the order to try them: first those most of the neighbours' cameras are held
    at (within half a step), as a photo of a walk is held much as the photos beside it are; then
    from the middle of ``pitches`` outward."""
    held = np.array([frame.pitch_deg() for frame in frames])
    near = lambda pitch: int(np.sum(np.abs(held - pitch) <= PITCH_STEP_DEG / 2))  # noqa: E731
    return sorted(pitches, key=lambda pitch: (-near(pitch), abs(pitch - np.median(pitches))))


def sharing_ground(neighbours: list[Neighbour], frame: GroundFrame, grid: ViewGrid, covered) -> list[Neighbour]:
    """The neighbours with enough view keypoints on the ground that the photo's view drawn in
    ``frame`` (a pose's: placed in the model) covers, grown by ``SHARED_MARGIN_HEIGHTS`` for the
    pose's error: a neighbour that sees other ground cannot match it."""
    margin = int(np.ceil(SHARED_MARGIN_HEIGHTS * frame.height / grid.pixel))
    padded = cv2.copyMakeBorder(covered.astype(np.uint8), margin, margin, margin, margin, cv2.BORDER_CONSTANT, value=0)
    near = cv2.dilate(padded, np.ones((2 * margin + 1, 2 * margin + 1), np.uint8)) > 0

    def shares(neighbour: Neighbour) -> bool:
        ground = frame.local(neighbour.frame.world(grid.ground_xy(neighbour.features.xy)))
        cols, rows = (np.round(grid.view_xy(ground)).astype(np.int64) + margin).T
        inside = (cols >= 0) & (cols < near.shape[1]) & (rows >= 0) & (rows < near.shape[0])
        return int(near[rows[inside], cols[inside]].sum()) >= MIN_VIEW_MATCHES
    return [neighbour for neighbour in neighbours if shares(neighbour)]


def _pose_on_views(photo, camera, frame: GroundFrame, grid: ViewGrid, neighbours, min_inliers, scale_checked, pool,
                   posed=False):
    """The pose (and its correspondences) from the photo's view drawn in ``frame`` matched
    with the neighbours' views; None when too few hold. ``posed``: ``frame`` is a pose's, so
    only the neighbours ``sharing_ground`` with it are matched."""
    view, covered = draw_view(photo, camera, frame, grid)
    features = ViewFeatures(view, covered)
    if posed:
        neighbours = sharing_ground(neighbours, frame, grid, covered)
    pixels, points, used = [], [], []
    matched = pool.map(lambda neighbour: view_matches(features, neighbour.features), neighbours)
    for neighbour, (pairs, scale) in zip(neighbours, matched):
        if len(pairs) < MIN_VIEW_MATCHES or not 1 / MAX_SCALE_RATIO <= scale <= MAX_SCALE_RATIO or (
                scale_checked and abs(scale - 1) > MAX_SCALE_ERROR):
            continue
        ground = grid.ground_xy(neighbour.features.xy[pairs[:, 1]])
        kept = neighbour.on_ground(ground)
        if kept.sum() < MIN_VIEW_MATCHES:
            continue
        pixels.append(frame.photo_xy(camera, grid.ground_xy(features.xy[pairs[kept, 0]])))
        points.append(neighbour.frame.world(ground[kept]))
        used.append((neighbour, int(kept.sum())))
    if not used:
        return None
    pixels, points = np.concatenate(pixels), np.concatenate(points)
    finite = np.isfinite(pixels).all(axis=1)
    found = pose_from_ground(pixels[finite], points[finite], camera, min_inliers)
    return None if found is None else (*found, used)


def pose_from_views(photo, camera, neighbours: list[Neighbour], grid: ViewGrid, pitches, height: float,
                    min_inliers: int, pool):
    """(camera-from-world pose, inliers, [(neighbour, view matches)]) of a left-out photo from
    its neighbours' views, or None. The pitches are tried in ``pitch_order``; the first whose pose
    still holds when the photo's view is redrawn from it is kept. ``pool`` matches the neighbours'
    views in threads."""
    for pitch in pitch_order(pitches, [neighbour.frame for neighbour in neighbours]):
        found = _pose_on_views(photo, camera, GroundFrame.of_pitch(pitch, height), grid, neighbours, min_inliers,
                               False, pool)
        for redraw in range(REDRAWS):
            if found is None:
                break
            pose, _, used = found
            ground = max(used, key=lambda u: u[1])[0].frame
            centre = pose.inverse().translation
            frame = GroundFrame.of_pose(pose.rotation.matrix(), centre, ground.normal,
                                        float(ground.normal @ (centre - ground.foot)))
            found = _pose_on_views(photo, camera, frame, grid, neighbours, min_inliers, redraw == REDRAWS - 1, pool,
                                   posed=True)
        if found is not None:
            return found
    return None


def view_neighbours(photo: str, order: list[str] | None, registered: set, counts: dict, sequential: int,
                    candidates: int) -> list[str]:
    """The registered photos whose ground a left-out photo may share: its ``sequential``
    capture-order neighbours either side (``order``: the capture order, None when the names do
    not follow it), then the ``candidates`` it had the most raw matches with."""
    near = []
    if order is not None:
        k = order.index(photo)
        near = [name for name in order[max(0, k - sequential):k + sequential + 1] if name in registered]
    return list(dict.fromkeys(near + strongest_partners(photo, registered, counts, candidates)))


class _ModelViews:
    """One model's registered photos as top-down views, drawn when first asked for."""

    def __init__(self, rec, images_dir, partners: dict, rng):
        self.rec, self.images_dir, self.partners, self.rng = rec, images_dir, partners, rng
        self.up = model_up(rec, rng)
        self.by_name = {rec.image(i).name: i for i in rec.reg_image_ids()}
        self._frames, self._views = {}, {}

    def frame(self, name: str) -> GroundFrame | None:
        """The photo's frame on the ground its points and its partners' fix: level with the model
        (a plane fitted to one photo's ground tilts by a few degrees, and its view with it), at the
        median height of the camera over those points."""
        if name not in self._frames:
            image_id = self.by_name[name]
            image = self.rec.image(image_id)
            patch = ground_patch(self.rec, image_id, self.partners.get(image_id, []), self.up, self.rng)
            centre = image.projection_center()
            self._frames[name] = None if patch is None else GroundFrame.of_pose(
                image.cam_from_world().rotation.matrix(), centre, self.up,
                float(np.median((centre - patch.points) @ self.up)))
        return self._frames[name]

    def neighbour(self, name: str, grid: ViewGrid) -> Neighbour | None:
        """Its view on ``grid`` (the model's one grid), or None where it has no ground frame."""
        if name not in self._views:
            found = self.frame(name)
            self._views[name] = None
            if found is not None:
                image_id = self.by_name[name]
                camera = self.rec.cameras[self.rec.image(image_id).camera_id]
                photo = cv2.imread(str(self.images_dir / name), cv2.IMREAD_GRAYSCALE)
                view = ViewFeatures(*draw_view(photo, camera, found, grid))
                self._views[name] = Neighbour(image_id, name, found, view, camera,
                                              *self._off_ground(image_id, camera, found, grid))
        return self._views[name]

    def _off_ground(self, image_id: int, camera, frame: GroundFrame, grid: ViewGrid) -> tuple[cKDTree | None, float]:
        """The pixels of the photo's SfM points that stand off its frame's ground
        (``OFF_GROUND_HEIGHTS``), and their share among those seen on the view's ground."""
        seen = self.rec.image(image_id).get_observation_points2D()
        xyz = np.array([self.rec.points3D[p.point3D_id].xyz for p in seen]).reshape(-1, 3)
        xy = np.array([p.xy for p in seen]).reshape(-1, 2)
        off = np.abs((xyz - frame.foot) @ frame.normal) > OFF_GROUND_HEIGHTS * frame.height
        in_view = grid.holds(frame.ground_of(camera, xy))
        share = float(off[in_view].mean()) if in_view.any() else 0.0
        return (cKDTree(xy[off]) if off.any() else None), share


@dataclass
class _LeftOut:
    """What posing the left-out photos reads from the database, once for every model."""
    order: list[str] | None  # the capture order, when the names follow it
    counts: dict  # raw matches of each matched pair (sorted names)
    verified: list  # (name a, name b, (M, 2) inlier matches) of each verified pair
    images: dict  # name -> the database's pycolmap.Image
    keypoints: dict  # left-out photo's name -> its (K, 2) keypoint pixels
    check_pairs: bool  # whether a pose must hold the photo's verified pairs with the model


def pose_on_top_down(models: list[pycolmap.Reconstruction], database, images_dir, names, counts: dict,
                     settings, seed: int, check_verified_pairs: bool = True) -> list[LeafPhoto]:
    """Pose, in ``models`` (largest first, changed in place), the photos none of them registered,
    each on the top-down views of its neighbours in the first model it poses in. ``counts``: raw
    matches of each matched pair (sorted names). ``check_verified_pairs`` False measures what the
    views alone give, as for a photo with no verified pair (benchmarks/sfm_top_down.py)."""
    registered = {model.image(i).name for model in models for i in model.reg_image_ids()}
    if all(name in registered for name in names):
        return []
    db = pycolmap.Database.open(str(database))
    try:
        images = {image.name: image for image in db.read_all_images()}
        keypoints = {name: np.asarray(db.read_keypoints(images[name].image_id))[:, :2].astype(np.float64)
                     for name in names if name not in registered}
    finally:
        db.close()
    verified = verified_pair_matches(database)
    scene = _LeftOut(capture_order(names) if names_look_sequential(names) else None, counts, verified,
                     images, keypoints, check_verified_pairs)
    rng = np.random.default_rng(seed)
    leaves = []
    with ThreadPoolExecutor(max(1, settings.threads)) as pool:  # OpenCV draws and matches without the GIL
        for k, rec in enumerate(models):
            posed = registered | {leaf.image for leaf in leaves}
            left_out = [name for name in names if name not in posed]
            if k > 0 and rec.num_reg_images() + len(left_out) < settings.min_model_images:
                continue  # too small to be geolocated even with every left-out photo in it (on V2: 3 photos)
            leaves += _pose_in_model(rec, k, left_out, scene, Path(images_dir), settings, rng, pool)
    return leaves


def _pose_in_model(rec, k, left_out, scene: _LeftOut, images_dir, settings, rng, pool) -> list[LeafPhoto]:
    in_model = {rec.image(i).name for i in rec.reg_image_ids()}
    ids = {name: scene.images[name].image_id for name in in_model}
    partners = {}
    for a, b, _ in scene.verified:
        if a in in_model and b in in_model:
            partners.setdefault(ids[a], []).append(ids[b])
            partners.setdefault(ids[b], []).append(ids[a])
    views = _ModelViews(rec, images_dir, partners, rng)
    if views.up is None:
        return []
    near_of = {photo: view_neighbours(photo, scene.order, in_model, scene.counts, settings.top_down_neighbours,
                                      settings.left_out_candidates) for photo in left_out}
    frames = [frame for name in sorted(set().union(*near_of.values())) if (frame := views.frame(name))]
    if not frames:
        return []
    height = float(np.median([frame.height for frame in frames]))
    level = lambda frame: frame is not None and abs(frame.height / height - 1) <= MAX_HEIGHT_ERROR  # noqa: E731
    grid, pitches = ViewGrid.for_height(height), pitch_range([frame for frame in frames if level(frame)])
    leaves = []
    for photo, near in near_of.items():
        image = scene.images[photo]
        if image.camera_id not in rec.cameras or not rec.exists_rig(image.camera_id):
            continue  # a camera no registered photo shares has no calibration to pose with
        camera = rec.cameras[image.camera_id]
        pairs = _verified_pairs(photo, scene, ids) if scene.check_pairs else []
        neighbours = [neighbour for neighbour in pool.map(lambda name: views.neighbour(name, grid),
                                                          [name for name in near if level(views.frame(name))])
                      if pairs or neighbour.off_ground_share <= MAX_OFF_GROUND_SHARE]  # views alone: on ground
        if not neighbours:
            continue
        for neighbour in neighbours:  # FLANN builds its trees from the C library's one random
            neighbour.features.index()  # sequence: here, in order, so that a run is repeatable
        found = pose_from_views(cv2.imread(str(images_dir / photo), cv2.IMREAD_GRAYSCALE), camera, neighbours, grid,
                                pitches, height, settings.abs_pose_min_num_inliers, pool)
        if found is None or (pairs and not holds_pairs(rec, found[0], camera, scene.keypoints[photo], pairs)):
            continue
        pose, inliers, used = found
        add_leaf(rec, image.image_id, photo, image.camera_id, scene.keypoints[photo], pose,
                 Correspondences(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0, np.int64), []),
                 np.zeros(0, bool))
        leaves.append(LeafPhoto(photo, k, int(inliers.sum()), len(inliers), len(inliers),
                                [neighbour.name for neighbour, _ in used], 0, top_down=True))
    return leaves


def _verified_pairs(photo, scene: "_LeftOut", ids) -> list[tuple[int, np.ndarray]]:
    """The photo's verified pairs with the model's photos, as ``ground_resection.holds_pairs``
    takes them: (image id, matches: its keypoint, the photo's), most matches first."""
    pairs = [(ids[b], m[:, ::-1]) if a == photo else (ids[a], m) for a, b, m in scene.verified
             if (a == photo and b in ids) or (b == photo and a in ids)]
    return sorted(pairs, key=lambda pair: -len(pair[1]))
