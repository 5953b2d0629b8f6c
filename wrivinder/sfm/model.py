"""The SfM model as later stages read it: the COLMAP model the sfm stage wrote (``sparse/``),
its points, camera poses and which photo sees which point.

One reader for every stage and benchmark, so a missing model is the same clear error everywhere."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pycolmap

from ..errors import InputError

# Beside the COLMAP files: the photos posed after the mapping on their neighbours' ground
# (sfm/ground_resection.py), a name a line. They have a position, but their poses were not
# adjusted with the others, so the stages that build the scene from the photos (the splats, the
# ground mosaic) leave them out: on V2, training the splats on them too took the other photos'
# cameras from 0.057 to 0.101 m mean (benchmarks/README.md, session 17).
GROUND_POSED_FILE = "ground_posed.txt"


def write_ground_posed(model_dir, names) -> None:
    (Path(model_dir) / GROUND_POSED_FILE).write_text("".join(f"{name}\n" for name in sorted(names)))


def ground_posed_images(model_dir) -> frozenset:
    path = Path(model_dir) / GROUND_POSED_FILE
    return frozenset(path.read_text().split()) if path.is_file() else frozenset()


def view_image_ids(rec: pycolmap.Reconstruction, leave_out=frozenset()) -> list[int]:
    """The registered photos (ids, by name) to build the scene from: all but ``leave_out`` (names)."""
    by_name = sorted(rec.reg_image_ids(), key=lambda i: rec.image(i).name)
    return [i for i in by_name if rec.image(i).name not in leave_out]


def load_reconstruction(sparse_dir) -> pycolmap.Reconstruction:
    sparse_dir = Path(sparse_dir)
    if not (sparse_dir / "images.bin").is_file():
        raise InputError(sparse_dir, "no COLMAP model here (images.bin missing); run the sfm stage first")
    return pycolmap.Reconstruction(sparse_dir)


def sparse_points(rec: pycolmap.Reconstruction) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) positions and (N, 3) colours in [0, 1] of the model's 3-D points."""
    pts = rec.points3D
    xyz = np.array([p.xyz for p in pts.values()], np.float32).reshape(-1, 3)
    rgb = np.array([p.color for p in pts.values()], np.float32).reshape(-1, 3) / 255.0
    return xyz, rgb


def camera_poses(rec: pycolmap.Reconstruction) -> tuple[np.ndarray, np.ndarray]:
    """(M, 3, 3) camera-from-world rotations and (M, 3) centres of the registered images, by image id."""
    ids = sorted(rec.reg_image_ids())
    R = np.array([rec.image(i).cam_from_world().rotation.matrix() for i in ids]).reshape(-1, 3, 3)
    centres = np.array([rec.image(i).projection_center() for i in ids]).reshape(-1, 3)
    return R, centres


@dataclass
class Observations:
    """Where one registered photo sees the model's 3-D points."""
    name: str
    width: int  # the camera's image size, the frame of ``xy``
    height: int
    cam_from_world: np.ndarray  # (3, 4)
    point_index: np.ndarray  # (K,) rows of sparse_points()
    xy: np.ndarray  # (K, 2) COLMAP pixel coordinates (pixel centres at +0.5) in the photo as taken

    def values_in(self, raster: np.ndarray) -> np.ndarray:
        """The value of a per-pixel map of this photo (any resolution) under each observation."""
        h, w = raster.shape[:2]
        cols = np.clip((self.xy[:, 0] * w / self.width).astype(np.int64), 0, w - 1)
        rows = np.clip((self.xy[:, 1] * h / self.height).astype(np.int64), 0, h - 1)
        return raster[rows, cols]


def image_observations(rec: pycolmap.Reconstruction) -> list[Observations]:
    """The tracks of the model by photo (registered photos, by image id), indexed like sparse_points()."""
    row = {pid: i for i, pid in enumerate(rec.points3D.keys())}  # same order as sparse_points()
    out = []
    for image_id in sorted(rec.reg_image_ids()):
        image = rec.image(image_id)
        camera = rec.cameras[image.camera_id]
        points2D = image.points2D
        idxs = image.get_observation_point2D_idxs()
        index = np.array([row[points2D[k].point3D_id] for k in idxs], np.int64)
        xy = np.array([points2D[k].xy for k in idxs], np.float64).reshape(-1, 2)
        out.append(Observations(image.name, int(camera.width), int(camera.height),
                                np.asarray(image.cam_from_world().matrix(), np.float64), index, xy))
    return out
