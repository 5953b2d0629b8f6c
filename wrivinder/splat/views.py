"""Training views from an SfM model: undistorted, downscaled photos with pinhole cameras."""

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pycolmap
import torch

from ..errors import InputError
from .rasterize import Camera


@dataclass
class View:
    name: str
    image: torch.Tensor  # (H, W, 3) float32 in [0, 1]
    camera: Camera
    centre: np.ndarray  # camera centre in the model frame


def load_reconstruction(sparse_dir) -> pycolmap.Reconstruction:
    sparse_dir = Path(sparse_dir)
    if not (sparse_dir / "images.bin").is_file():
        raise InputError(sparse_dir, "no COLMAP model here (images.bin missing); run the sfm stage first")
    return pycolmap.Reconstruction(sparse_dir)


def training_size(width: int, height: int, downscale: float, max_pixels: int | None = None) -> tuple[int, int]:
    """Photo size / ``downscale``, shrunk further (same aspect) to at most ``max_pixels``."""
    factor = downscale
    if max_pixels and (width / factor) * (height / factor) > max_pixels:
        factor = (width * height / max_pixels) ** 0.5
    return max(1, int(round(width / factor))), max(1, int(round(height / factor)))


def load_views(rec: pycolmap.Reconstruction, images_dir, downscale: float, max_pixels: int | None = None) -> list[View]:
    """Every registered photo, undistorted to a pinhole camera and shrunk by ``downscale``
    (and to at most ``max_pixels``)."""
    options = pycolmap.UndistortCameraOptions()
    views = []
    for image_id in sorted(rec.reg_image_ids(), key=lambda i: rec.image(i).name):
        image = rec.image(image_id)
        path = Path(images_dir) / image.name
        bitmap = pycolmap.Bitmap.read(str(path), True)
        if bitmap is None:
            raise InputError(path, "could not read the photo the SfM model names")
        camera = rec.cameras[image.camera_id]
        if not camera.is_undistorted():
            bitmap, camera = pycolmap.undistort_image(options, bitmap, camera)
        rgb = bitmap.to_array()
        width, height = training_size(camera.width, camera.height, downscale, max_pixels)
        rgb = cv2.resize(rgb, (width, height), interpolation=cv2.INTER_AREA)
        K = np.array(camera.calibration_matrix(), np.float64)
        K[0] *= width / camera.width
        K[1] *= height / camera.height
        viewmat = np.eye(4)
        viewmat[:3] = np.asarray(image.cam_from_world().matrix())
        views.append(View(image.name, torch.from_numpy(rgb.astype(np.float32) / 255.0),
                          Camera(torch.tensor(viewmat, dtype=torch.float32), torch.tensor(K, dtype=torch.float32),
                                 width, height), np.asarray(image.projection_center())))
    return views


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
