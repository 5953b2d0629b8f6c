"""SIFT extraction with one pycolmap camera per group of photos that share intrinsics.

Photos from the same make/model at the same size and EXIF focal share a camera (its
focal refined once for all of them); a photo without EXIF focal gets its own camera
with COLMAP's default prior."""

from collections import defaultdict
from pathlib import Path

import pycolmap

from ..exif import read_photo_info


def camera_groups(images_dir, names) -> dict[tuple, list[str]]:
    """Key (make, model, width, height, focal_px or name) -> photos sharing that camera."""
    groups = defaultdict(list)
    for name in names:
        info = read_photo_info(Path(images_dir) / name)
        if info.focal_px is None:
            key = (info.make, info.model, info.width, info.height, None, name)
        else:
            key = (info.make, info.model, info.width, info.height, round(info.focal_px, 2), None)
        groups[key].append(name)
    return dict(groups)


def extraction_options(max_image_size: int, max_num_features: int, threads: int, affine_shape: bool,
                       peak_threshold: float | None = None) -> pycolmap.FeatureExtractionOptions:
    """SIFT on the CPU as the stage runs it; ``peak_threshold`` None keeps COLMAP's."""
    extraction = pycolmap.FeatureExtractionOptions()
    extraction.max_image_size = max_image_size
    extraction.num_threads = threads
    extraction.sift.max_num_features = max_num_features
    extraction.sift.estimate_affine_shape = affine_shape
    if peak_threshold is not None:
        extraction.sift.peak_threshold = peak_threshold
    return extraction


def extract(database, images_dir, names, camera_model: str, max_image_size: int, max_num_features: int,
            threads: int, affine_shape: bool) -> list[dict]:
    """Extract features into ``database``; return the cameras used (for sfm.json).

    ``affine_shape`` fits each keypoint's affine frame before its descriptor is taken, so
    ground seen at a slant from two headings still matches (COLMAP's estimate_affine_shape)."""
    cameras = []
    for (make, model, width, height, focal, _), group in camera_groups(images_dir, names).items():
        reader = pycolmap.ImageReaderOptions()
        reader.camera_model = camera_model
        if focal is not None:
            extra = ",0" if camera_model in ("SIMPLE_RADIAL", "RADIAL") else ""
            extra += ",0" if camera_model == "RADIAL" else ""
            reader.camera_params = f"{focal},{width / 2},{height / 2}{extra}"
        extraction = extraction_options(max_image_size, max_num_features, threads, affine_shape)
        mode = pycolmap.CameraMode.SINGLE if focal is not None else pycolmap.CameraMode.PER_IMAGE
        pycolmap.extract_features(database, images_dir, image_names=group, camera_mode=mode,
                                  reader_options=reader, extraction_options=extraction,
                                  device=pycolmap.Device.cpu)
        cameras.append({"make": make, "model": model, "size": [width, height], "focal_prior_px": focal,
                        "focal_source": "exif" if focal is not None else "default", "images": len(group)})
    return cameras
