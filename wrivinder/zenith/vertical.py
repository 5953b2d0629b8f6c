"""Which way is up, and which SfM points are ground (no learned model needed).

Photos are taken from about one height above the ground (a person's eyes, a drone at
constant altitude), so (1) the camera centres lie on a plane whose normal is a first
vertical, (2) the ground is a plane below every camera at about the same height, parallel
to it. Where the centres are not spread over a plane (a straight street), the cameras'
own image-up vectors give the first vertical instead; that holds only for upright photos
(it is 57 deg off on drone photos pitched 57 deg down, 16 deg on V1's photos pitched 18). The
paper's PCA rule (smallest-variance axis of ground points and camera centres, sign from
the cameras), a joint fit of the two parallel planes and (where it is the first vertical)
the centres' plane alone are computed; the one with the clearer smallest eigenvalue
(better conditioned) is used, and all are reported. On eye-level walks the joint fit wins
(V1 0.009 deg, V2 0.03 deg from the truth); over R1's sloping, built-up ground seen from a
drone the centres' plane does (0.2 deg, where the joint fit is 3.2 deg off).
The ground is the lowest distinct level below the cameras, not merely the fullest: a line
of features along the facades can hold more points. A learned segmentation
(zenith/segment.py) can restrict the ground candidates."""

from dataclasses import dataclass

import numpy as np

# the camera centres span a plane (not a line) whose thickness is this small a share of it
MAX_PLANE_RATIO = 0.01
MIN_SPREAD_RATIO = 0.01


@dataclass
class Vertical:
    up: np.ndarray  # unit vector in the model frame
    method: str  # "pca" or "joint_planes"
    conditioning: dict  # method -> smallest / middle eigenvalue (smaller = better defined)
    candidates: dict  # method -> up vector
    hint: dict  # the first vertical: which cue, its vector, and how the cues compared
    ground_offset: float  # up . x of the ground plane
    camera_heights: np.ndarray  # per camera, model units above the ground plane
    ground_mask: np.ndarray  # (N,) bool over the SfM points


def camera_up_prior(R_cam_from_world: np.ndarray) -> np.ndarray:
    """Mean image-up direction (-y of each camera) in the world; photos are mostly upright."""
    ups = -R_cam_from_world[:, 1, :]
    mean = ups.mean(0)
    return mean / np.linalg.norm(mean)


def vertical_hint(centres: np.ndarray, R_cam_from_world: np.ndarray) -> dict:
    """The first vertical: the normal of the camera centres' plane where they span one (sign
    from the photos' image-up, right for any pitch above -90 deg), else the image-up prior."""
    prior = camera_up_prior(R_cam_from_world)
    out = {"camera_up": prior, "source": "camera_up"}
    if len(centres) >= 3:
        values, vectors = np.linalg.eigh(np.cov((centres - centres.mean(0)).T))
        thickness, spread = values[0] / max(values[1], 1e-12), values[1] / max(values[2], 1e-12)
        normal = _orient(vectors[:, 0], prior)
        out.update(centres_plane=normal, centres_plane_thickness=float(thickness),
                   centres_plane_spread=float(spread),
                   angle_between_deg=float(np.degrees(np.arccos(np.clip(normal @ prior, -1, 1)))))
        if thickness < MAX_PLANE_RATIO and spread > MIN_SPREAD_RATIO:
            out["source"] = "centres_plane"
    out["up"] = out["centres_plane"] if out["source"] == "centres_plane" else prior
    return out


def _eig(scatter):
    values, vectors = np.linalg.eigh(scatter)
    return values, vectors  # ascending


def _orient(normal, up_hint):
    return normal if normal @ up_hint >= 0 else -normal


def pca_vertical(ground, centres, up_hint):
    pts = np.vstack([ground, centres])
    values, vectors = _eig(np.cov((pts - pts.mean(0)).T))
    return _orient(vectors[:, 0], up_hint), values[0] / max(values[1], 1e-12)


def joint_plane_vertical(ground, centres, up_hint):
    """Normal shared by the ground plane and the (parallel) plane of the camera centres."""
    scatter = ((ground - ground.mean(0)).T @ (ground - ground.mean(0))
               + (centres - centres.mean(0)).T @ (centres - centres.mean(0)))
    values, vectors = _eig(scatter / (len(ground) + len(centres)))
    return _orient(vectors[:, 0], up_hint), values[0] / max(values[1], 1e-12)


def _cross(u, v) -> np.ndarray:
    """np.cross of two 3-vectors, to the bit, at a twentieth of its cost (it is called per trial)."""
    return np.array([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])


def ransac_plane(points, normal_hint, threshold, rng, iterations=300, max_tilt_deg=30.0, below=None):
    """Plane with the most inliers among ``points`` whose normal is within ``max_tilt_deg`` of the
    hint (and, given ``below``, a point the plane must lie under)."""
    best, best_count = None, -1
    cos_max = np.cos(np.radians(max_tilt_deg))
    for _ in range(iterations):
        sample = points[rng.choice(len(points), 3, replace=False)]
        n = _cross(sample[1] - sample[0], sample[2] - sample[0])
        norm = np.linalg.norm(n)
        if norm < 1e-12:
            continue
        n = _orient(n / norm, normal_hint)
        if n @ normal_hint < cos_max or (below is not None and n @ (below - sample[0]) <= 0):
            continue
        count = int(np.sum(np.abs((points - sample[0]) @ n) < threshold))
        if count > best_count:
            best, best_count = (n, float(n @ sample[0])), count
    return best


def _lowest_supported_level(points, up, offset, band, depth, min_share=0.25, max_valley=0.6):
    """The ground offset: the lowest distinct level below the best plane, down to ``depth``
    below it, that holds ``min_share`` of that plane's points (within +-``band``) and is
    parted from it by a valley of at most ``max_valley`` of its own support.

    A horizontal line of features (a dark plinth along every facade, window sills) can
    hold more SfM points than the ground, which the photos see at grazing angles; but
    nothing the cameras see stands below the ground. The valley keeps the lower shoulder
    of one noisy ground plane from counting as a second level."""
    h = np.sort(points @ up - offset)
    levels = np.arange(-depth, band / 2, band / 2)
    support = np.searchsorted(h, levels + band) - np.searchsorted(h, levels - band)
    best = support[-1]
    for i in range(1, len(levels) - 1):
        is_peak = support[i] >= support[i - 1] and support[i] >= support[i + 1]
        parted = support[i + 1:].min() <= max_valley * support[i]
        if is_peak and parted and support[i] >= min_share * best:
            return offset + float(np.median(h[np.abs(h - levels[i]) < band]))
    return offset


def find_vertical(points, centres, R_cam_from_world, rng, inlier_frac=0.08, refine=3, semantic=None) -> Vertical:
    """Ground plane and vertical from SfM points and camera poses (model units throughout).

    ``semantic``: optional (N,) bool, points a segmentation model labels ground. The plane
    is then searched and refined among those points only, and the ground is their
    intersection with the plane band (a mislabelled point off the plane, or an unlabelled
    one on it, is not ground). Without it, every point is a candidate (geometric ground)."""
    semantic = None if semantic is None else np.asarray(semantic, bool)
    first = vertical_hint(centres, R_cam_from_world)
    hint = first["up"]
    # ground candidates: points below the cameras, within a generous band
    spread = np.median(np.linalg.norm(centres - np.median(centres, 0), axis=1)) + 1e-9
    heights = (points - centres.mean(0)) @ hint
    candidates = (heights < 0) & (heights > -3 * spread)
    if semantic is not None:
        candidates &= np.asarray(semantic, bool)
    below = points[candidates]
    if len(below) < 10:
        which = "labelled ground " if semantic is not None else ""
        raise ValueError(f"only {len(below)} {which}SfM points lie below the cameras; no ground plane to find")
    # the camera height is about 1/10 of the camera spread in typical captures; refine below
    cam_height = max(float(np.median(-heights[heights < 0])), 1e-6)
    plane = ransac_plane(below, hint, inlier_frac * cam_height, rng)
    if plane is None:
        raise ValueError("no near-horizontal plane found below the cameras")
    up, offset = plane
    offset = _lowest_supported_level(below, up, offset, inlier_frac * cam_height, cam_height)
    for _ in range(refine):
        cam_height = float(np.median(centres @ up - offset))
        mask = np.abs(points @ up - offset) < inlier_frac * cam_height
        if semantic is not None:
            mask &= semantic
            if mask.sum() < 3:
                raise ValueError(f"only {mask.sum()} labelled ground SfM points lie on the ground plane")
        ground = points[mask]
        cands = {}
        cond = {}
        cands["pca"], cond["pca"] = pca_vertical(ground, centres, up)
        cands["joint_planes"], cond["joint_planes"] = joint_plane_vertical(ground, centres, up)
        if first["source"] == "centres_plane":  # a flight at one height: its plane alone may be the flattest
            cands["centres_plane"], cond["centres_plane"] = _orient(first["centres_plane"], up), \
                first["centres_plane_thickness"]
        method = min(cond, key=cond.get)
        up = cands[method]
        offset = float(np.median(ground @ up))
    heights = centres @ up - offset
    mask = np.abs(points @ up - offset) < inlier_frac * float(np.median(heights))
    if semantic is not None:
        mask &= semantic
    return Vertical(up, method, cond, cands, first, offset, heights, mask)
