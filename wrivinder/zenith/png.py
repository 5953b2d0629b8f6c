"""The zenith renders' RGBA PNGs (alpha = coverage): written by the zenith stage, read by
the placement search and the geolocator."""

import cv2
import numpy as np

from ..errors import InputError
from ..io import atomic_path


def write_rgba_png(path, rgba: np.ndarray) -> None:
    with atomic_path(path) as tmp:  # the temporary keeps the .png suffix cv2 needs
        if not cv2.imwrite(str(tmp), cv2.cvtColor(rgba, cv2.COLOR_RGBA2BGRA)):
            raise OSError(f"could not write {path}")


def read_rgba_png(path, size: tuple[int, int] | None = None) -> np.ndarray:
    """(H, W, 4) uint8 RGBA; ``size`` (width, height), when given, must match."""
    bgra = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if bgra is None:
        raise InputError(path, "not a readable image")
    if bgra.ndim != 3 or bgra.shape[2] != 4:
        raise InputError(path, f"expected an RGBA render (alpha = coverage), got shape {bgra.shape}")
    if size is not None and bgra.shape[:2] != (size[1], size[0]):
        raise InputError(path, f"render is {bgra.shape[1]}x{bgra.shape[0]} px but zenith.json says "
                               f"{size[0]}x{size[1]}")
    return cv2.cvtColor(bgra, cv2.COLOR_BGRA2RGBA)
