"""Training views from an SfM model: undistorted, downscaled photos with pinhole cameras."""

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pycolmap
import torch

from ..errors import InputError
from ..sfm.model import view_image_ids
from .rasterize import Camera


@dataclass
class View:
    name: str
    image: torch.Tensor  # (H, W, 3) float32 in [0, 1]
    camera: Camera
    centre: np.ndarray  # camera centre in the model frame


def training_size(width: int, height: int, downscale: float, max_pixels: int | None = None) -> tuple[int, int]:
    """Photo size / ``downscale``, shrunk further (same aspect) to at most ``max_pixels``."""
    factor = downscale
    if max_pixels and (width / factor) * (height / factor) > max_pixels:
        factor = (width * height / max_pixels) ** 0.5
    return max(1, int(round(width / factor))), max(1, int(round(height / factor)))


def load_views(rec: pycolmap.Reconstruction, images_dir, downscale: float, max_pixels: int | None = None,
               leave_out=frozenset()) -> list[View]:
    """Every registered photo but ``leave_out`` (names), undistorted to a pinhole camera and
    shrunk by ``downscale`` (and to at most ``max_pixels``)."""
    options = pycolmap.UndistortCameraOptions()
    views = []
    for image_id in view_image_ids(rec, leave_out):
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
