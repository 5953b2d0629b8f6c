"""Photos the mapper left out, posed on the ground that their registered neighbours see.

A photo that looks across a road at bare asphalt often shares its ground with one registered
photo only. No second registered photo sees that ground, so the model holds no 3-D point
there, and COLMAP's mapper cannot register the photo: on V2, 12-13 of the 24 photos it leaves out
are like this (benchmarks/README.md, session 17). The registered neighbour's matched pixels,
cast onto its ground (``ground_plane``), give the 3-D points, and an absolute pose (PnP in
LO-RANSAC) from those poses the photo.

The photo joins its model as a leaf: its pose is not bundle-adjusted. With one neighbour and
points seen by the two photos only, the distance between them is free in a bundle adjustment,
which drifts along it (0.04 -> 0.5 m on V2); as a leaf, a photo posed wrong cannot bend the
model either. A leaf posed in one round can be the neighbour of a photo in the next.
"""

from dataclasses import dataclass, replace

import numpy as np
import pycolmap

from .ground_plane import ground_patch, lift_to_ground, model_up

# The pose's acceptance is COLMAP's own for a photo registered on 3-D points (abs_pose_max_error
# and abs_pose_min_inlier_ratio; the inlier count is sfm.abs_pose_min_num_inliers), and a point
# joins the photo's tracks within the mapper's filter_max_reproj_error.
MAX_ERROR_PX = 12.0
MIN_INLIER_RATIO = 0.25
MAX_TRACK_ERROR_PX = 4.0
# The pose must also hold the epipolar geometry of its pairs: 80 % of a pair's verified matches
# within COLMAP's two-view max_error (4 px) of the epipolar lines that the pose and the neighbour's
# pose draw, for the pair with the most matches and every pair with at least 30. That geometry
# comes from every match of the pair, wall or ground, not from the points cast onto the ground, so
# it catches a pose drawn from matches cast where the ground is not. On V2 each of the mapper's 126
# photos holds 0.81-1.0 of each such pair; poses moved about 1-8 m and 3-30 deg hold at most 0.15;
# IMG_0026, posed 5.7 and 12.8 m off, held 0.34 and 0.66. Pairs under 30 matches are not asked:
# photos posed right hold as little as 0.47 of them (benchmarks/README.md, session 19).
# What the check cannot see is a pose moved along its baseline, since the epipolar geometry does
# not hold the baseline's length. That is what a cast at the wrong depth does. Matches are therefore
# cast only onto the ground, whose plane the model's points fix. Cast onto the model's facade
# points instead, V2's IMG_0062 came out 3.4 m off along its baseline and passed (session 20).
MAX_EPIPOLAR_PX = 4.0
MIN_EPIPOLAR_AGREEMENT = 0.8
STRONG_PAIR_MATCHES = 30


def pose_from_ground(pixels, points, camera, min_inliers: int) -> tuple[pycolmap.Rigid3d, np.ndarray] | None:
    """Camera-from-world pose and inlier mask from 2-D-3-D correspondences, or None when
    COLMAP's own acceptance for a registration would refuse it."""
    if len(pixels) < max(min_inliers, 4):
        return None
    estimation = pycolmap.AbsolutePoseEstimationOptions()
    estimation.ransac.max_error = MAX_ERROR_PX
    refinement = pycolmap.AbsolutePoseRefinementOptions()
    refinement.refine_focal_length = False  # the camera is shared with the registered photos
    refinement.refine_extra_params = False
    found = pycolmap.estimate_and_refine_absolute_pose(np.asarray(pixels, np.float64), np.asarray(points, np.float64),
                                                       camera, estimation, refinement)
    if found is None:
        return None
    inliers = np.asarray(found["inlier_mask"], bool)
    if inliers.sum() < min_inliers or inliers.sum() < MIN_INLIER_RATIO * len(pixels):
        return None
    return found["cam_from_world"], inliers


def epipolar_agreement(cam_from_world, neighbour_from_world, camera, xy, neighbour_camera, neighbour_xy) -> float:
    """Share of the matches (pixels ``xy`` in the photo posed at ``cam_from_world``, the same
    matches' ``neighbour_xy`` in the neighbour) within MAX_EPIPOLAR_PX of the epipolar geometry
    of the two poses."""
    essential = pycolmap.essential_matrix_from_pose(cam_from_world * neighbour_from_world.inverse())
    squared = pycolmap.compute_squared_sampson_error(np.asarray(neighbour_camera.cam_from_img(neighbour_xy)),
                                                     np.asarray(camera.cam_from_img(xy)), essential)
    error_px = np.sqrt(np.asarray(squared)) * camera.mean_focal_length()
    return float(np.mean(error_px <= MAX_EPIPOLAR_PX))


def holds_pairs(rec, cam_from_world, camera, xy, pairs) -> bool:
    """Whether a photo posed at ``cam_from_world`` holds the epipolar geometry of its pairs with
    registered photos: the pair with the most matches and every one of at least
    STRONG_PAIR_MATCHES (module constants). ``xy``: the photo's keypoint pixels; ``pairs``:
    (registered image id, (M, 2) matches: its keypoint, the photo's), most matches first."""
    for rank, (image_id, matches) in enumerate(pairs):
        if rank and len(matches) < STRONG_PAIR_MATCHES:
            break
        neighbour = rec.image(image_id)
        neighbour_xy = np.array([neighbour.points2D[int(a)].xy for a in matches[:, 0]])
        if epipolar_agreement(cam_from_world, neighbour.cam_from_world(), camera, xy[matches[:, 1]],
                              rec.cameras[neighbour.camera_id], neighbour_xy) < MIN_EPIPOLAR_AGREEMENT:
            return False
    return True


@dataclass
class Correspondences:
    """A left-out photo's keypoints matched to registered photos, with their 3-D points."""
    keypoints: np.ndarray  # (K,) indices into the left-out photo's keypoints
    points: np.ndarray  # (K, 3)
    point_ids: np.ndarray  # (K,) the model point already there, or -1 (cast onto the ground)
    sources: list  # (registered image id, its keypoint index) of each


def correspondences(rec, sources, patch_of) -> Correspondences:
    """Each keypoint of the left-out photo once: the model point its registered match sees,
    else that match cast onto the registered photo's ground. ``sources``: (registered image
    id, (M, 2) matches registered keypoint -> left-out keypoint), strongest first;
    ``patch_of(image_id)``: that photo's GroundPatch or None."""
    found = {}
    for image_id, matches in sources:
        image = rec.image(image_id)
        todo = [(int(a), int(b)) for a, b in matches if int(b) not in found]
        cast = []
        for a, b in todo:
            point2D = image.points2D[a]
            if point2D.has_point3D():
                found[b] = (rec.points3D[point2D.point3D_id].xyz, point2D.point3D_id, (image_id, a))
            else:
                cast.append((a, b))
        patch = patch_of(image_id)
        if not cast or patch is None:
            continue
        lifted = lift_to_ground(rec, image_id, patch, [image.points2D[a].xy for a, _ in cast])
        for (a, b), xyz in zip(cast, lifted):
            if np.isfinite(xyz).all() and b not in found:
                found[b] = (xyz, -1, (image_id, a))
    keys = sorted(found)
    return Correspondences(np.array(keys, np.int64), np.array([found[k][0] for k in keys]).reshape(-1, 3),
                           np.array([found[k][1] for k in keys], np.int64), [found[k][2] for k in keys])


def add_leaf(rec, image_id, name, camera_id, keypoints, pose, corr: Correspondences, inliers) -> None:
    """Register the photo at ``pose`` (not adjusted) with the inlier correspondences that
    reproject within MAX_TRACK_ERROR_PX as observations: of the model point there, or of a new
    point on the ground, seen by the registered photo and this one."""
    if rec.exists_image(image_id):  # in the model, but not registered
        frame = rec.frame(rec.image(image_id).frame_id)
        frame.set_cam_from_world(camera_id, pose)
        rec.register_frame(frame.frame_id)
    else:
        image = pycolmap.Image(name=name, keypoints=np.asarray(keypoints, np.float64), camera_id=camera_id,
                               image_id=image_id)
        rec.add_image_with_trivial_frame(image, pose)
    rows = np.flatnonzero(inliers)
    if not len(rows):
        return
    camera = rec.cameras[camera_id]
    in_cam = corr.points[rows] @ pose.rotation.matrix().T + pose.translation
    projected = np.asarray(camera.img_from_cam(in_cam))
    error = np.linalg.norm(projected - np.asarray(keypoints)[corr.keypoints[rows]], axis=1)
    for row in rows[(in_cam[:, 2] > 0) & (error <= MAX_TRACK_ERROR_PX)]:
        keypoint, (source_id, source_keypoint) = int(corr.keypoints[row]), corr.sources[row]
        point_id = int(corr.point_ids[row])
        if point_id < 0 and rec.image(source_id).points2D[source_keypoint].has_point3D():
            point_id = rec.image(source_id).points2D[source_keypoint].point3D_id  # cast for an earlier row
        if point_id >= 0:
            if not rec.image(image_id).points2D[keypoint].has_point3D():
                rec.add_observation(point_id, pycolmap.TrackElement(image_id, keypoint))
            continue
        track = pycolmap.Track()
        track.add_element(source_id, source_keypoint)
        track.add_element(image_id, keypoint)
        rec.add_point3D(corr.points[row], track)


@dataclass(frozen=True)
class LeafPhoto:
    """A photo posed on the ground, for the sfm report."""
    image: str
    model: int
    inliers: int
    correspondences: int
    cast_on_ground: int  # of the correspondences, how many are matches cast onto the ground
    neighbours: list[str]
    round: int
    redetected: bool = False  # posed on its features extracted again, denser (sfm/left_out_features.py)
    top_down: bool = False  # posed on top-down views of its neighbours' ground (sfm/top_down.py)

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def pose_left_out(models: list[pycolmap.Reconstruction], database, min_matches: int, min_inliers: int,
                  max_rounds: int, seed: int, posed_before=()) -> list[LeafPhoto]:
    """Pose, in ``models`` (largest first, changed in place), the photos that none of them
    registered, round after round until no more; each photo joins the first model it poses in.
    ``posed_before``: names of photos in the models that were posed so before."""
    rng = np.random.default_rng(seed)
    db = pycolmap.Database.open(str(database))
    try:
        images = {image.image_id: image for image in db.read_all_images()}
        pair_ids, geometries = db.read_two_view_geometries()
        pairs = [(*pycolmap.pair_id_to_image_pair(p), np.asarray(g.inlier_matches))
                 for p, g in zip(pair_ids, geometries) if len(g.inlier_matches) >= min_matches]
        posed, leaf_names = [], set(posed_before)
        for round_index in range(max_rounds):
            found = []
            for k, model in enumerate(models):
                registered = set().union(*(set(m.reg_image_ids()) for m in models))
                found += _pose_round(model, k, pairs, images, registered, db, min_inliers, round_index, rng,
                                     leaf_names | {leaf.image for leaf in posed + found})
            posed += found
            if not found:
                break
    finally:
        db.close()
    return posed


def _pose_round(rec, model_index, pairs, images, registered_anywhere, db, min_inliers, round_index, rng, leaf_names):
    in_model = set(rec.reg_image_ids())
    partners, sources = {}, {}
    for a, b, matches in pairs:
        if a in in_model and b in in_model:
            partners.setdefault(a, []).append(b)
            partners.setdefault(b, []).append(a)
        elif (a in in_model) != (b in in_model):
            left, matches = (b, matches) if a in in_model else (a, matches[:, ::-1])
            if left not in registered_anywhere:
                sources.setdefault(left, []).append((a if a in in_model else b, matches))
    if not sources:
        return []
    up = model_up(rec, rng)
    if up is None:
        return []
    patches = {}

    def patch_of(image_id):
        if image_id not in patches:
            patch = ground_patch(rec, image_id, partners.get(image_id, []), up, rng)
            if patch is not None and rec.image(image_id).name in leaf_names:
                patch = replace(patch, cast_unmapped=False)
            patches[image_id] = patch
        return patches[image_id]

    leaves = []
    for left, found in sorted(sources.items()):
        image = images[left]
        if image.camera_id not in rec.cameras or not rec.exists_rig(image.camera_id):
            continue  # a camera no registered photo shares has no calibration to pose with
        found.sort(key=lambda source: -len(source[1]))
        corr = correspondences(rec, found, patch_of)
        keypoints = np.asarray(db.read_keypoints(left))[:, :2].astype(np.float64)
        pose = pose_from_ground(keypoints[corr.keypoints], corr.points, rec.cameras[image.camera_id], min_inliers)
        if pose is None:
            continue
        cam_from_world, inliers = pose
        if not holds_pairs(rec, cam_from_world, rec.cameras[image.camera_id], keypoints, found):
            continue
        add_leaf(rec, left, image.name, image.camera_id, keypoints, cam_from_world, corr, inliers)
        leaves.append(LeafPhoto(image.name, model_index, int(inliers.sum()), len(corr.keypoints),
                                int((corr.point_ids < 0).sum()),
                                [images[i].name for i, _ in found], round_index))
    return leaves
