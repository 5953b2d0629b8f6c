"""EXIF the pipeline reads (focal length, camera make/model, GPS; DJI's XMP height) and writes
(synthetic photos)."""

import re
from dataclasses import dataclass
from pathlib import Path

from PIL import Image
from PIL.TiffImagePlugin import IFDRational

EXIF_IFD = 0x8769
GPS_IFD = 0x8825
TAG_MAKE, TAG_MODEL = 0x010F, 0x0110
TAG_ORIENTATION = 0x0112
TRANSPOSED_ORIENTATIONS = {5, 6, 7, 8}  # EXIF orientations that display the stored pixels turned by 90 degrees
TAG_FOCAL_LENGTH = 0x920A
TAG_FOCAL_35MM = 0xA405
TAG_FOCAL_PLANE_XRES, TAG_FOCAL_PLANE_YRES, TAG_FOCAL_PLANE_UNIT = 0xA20E, 0xA20F, 0xA210
UNIT_TO_MM = {2: 25.4, 3: 10.0, 4: 1.0, 5: 0.001}  # EXIF FocalPlaneResolutionUnit codes
FULL_FRAME_WIDTH_MM = 36.0


@dataclass(frozen=True)
class PhotoInfo:
    """What a photo's header says about its camera."""

    width: int
    height: int
    make: str
    model: str
    focal_px: float | None  # None when EXIF does not give it
    focal_source: str


def _float(value):
    try:
        return float(value)
    except (TypeError, ValueError, ZeroDivisionError):
        return None


def read_orientation(path) -> int:
    """EXIF Orientation (1 = stored upright, 6 = a phone held upright: turn 90 degrees clockwise)."""
    with Image.open(path) as im:
        value = im.getexif().get(TAG_ORIENTATION, 1)
    return int(value) if value in range(1, 9) else 1


def read_photo_info(path) -> PhotoInfo:
    """Focal length in pixels from EXIF, preferring the exact FocalLength/FocalPlaneResolution
    pair over the integer 35 mm equivalent. The size is the photo as displayed (EXIF
    orientation applied), as every stage reads it."""
    with Image.open(path) as im:
        width, height = im.size
        exif = im.getexif()
    if exif.get(TAG_ORIENTATION) in TRANSPOSED_ORIENTATIONS:
        width, height = height, width
    sub = exif.get_ifd(EXIF_IFD)
    make = str(exif.get(TAG_MAKE, "")).strip("\x00 ")
    model = str(exif.get(TAG_MODEL, "")).strip("\x00 ")
    focal_mm = _float(sub.get(TAG_FOCAL_LENGTH))
    xres = _float(sub.get(TAG_FOCAL_PLANE_XRES))
    unit_mm = UNIT_TO_MM.get(int(sub.get(TAG_FOCAL_PLANE_UNIT, 2)))
    if focal_mm and xres and unit_mm:
        # FocalPlaneXResolution is pixels per unit at the image's own resolution.
        return PhotoInfo(width, height, make, model, focal_mm * xres / unit_mm, "exif_focal_plane")
    f35 = _float(sub.get(TAG_FOCAL_35MM))
    if f35:
        return PhotoInfo(width, height, make, model, f35 / FULL_FRAME_WIDTH_MM * max(width, height), "exif_35mm")
    return PhotoInfo(width, height, make, model, None, "none")


def _dms_to_deg(dms, ref) -> float:
    deg = float(dms[0]) + float(dms[1]) / 60 + float(dms[2]) / 3600
    return -deg if str(ref).upper() in ("S", "W") else deg


def read_gps(path) -> tuple[float, float, float] | None:
    """(lat, lon, alt) from EXIF GPS, or None when the photo has no fix."""
    with Image.open(path) as im:
        gps = im.getexif().get_ifd(GPS_IFD)
    if 2 not in gps or 4 not in gps:
        return None
    lat = _dms_to_deg(gps[2], gps.get(1, "N"))
    lon = _dms_to_deg(gps[4], gps.get(3, "E"))
    alt = float(gps.get(6, 0.0)) * (-1 if gps.get(5, 0) in (1, b"\x01") else 1)
    return lat, lon, alt


def camera_exif(focal_px: float, width: int, height: int, make: str, model: str,
                sensor_width_mm: float = 6.4) -> Image.Exif:
    """EXIF for a synthetic photo whose focal length in pixels is exactly ``focal_px``."""
    px_per_cm = width / (sensor_width_mm / 10.0)
    exif = Image.Exif()
    exif[TAG_MAKE] = make
    exif[TAG_MODEL] = model
    sub = exif.get_ifd(EXIF_IFD)
    sub[TAG_FOCAL_LENGTH] = IFDRational(round(focal_px * sensor_width_mm / width * 1e6), 1_000_000)
    sub[TAG_FOCAL_PLANE_XRES] = IFDRational(round(px_per_cm * 1000), 1000)
    sub[TAG_FOCAL_PLANE_YRES] = IFDRational(round(px_per_cm * 1000), 1000)
    sub[TAG_FOCAL_PLANE_UNIT] = 3
    sub[TAG_FOCAL_35MM] = int(round(focal_px / max(width, height) * FULL_FRAME_WIDTH_MM))
    return exif


def save_jpeg(path: Path, rgb, exif: Image.Exif, quality: int = 92) -> None:
    Image.fromarray(rgb).save(path, format="JPEG", quality=quality, exif=exif)


XMP_HEAD_BYTES = 256 * 1024  # XMP sits in an APP1 segment near the file's start
_RELATIVE_ALTITUDE = re.compile(rb"drone-dji:RelativeAltitude(?:=\"|>)\s*([+-]?[0-9]+(?:\.[0-9]+)?)")


def read_relative_altitude(path) -> float | None:
    """DJI's XMP ``drone-dji:RelativeAltitude`` (metres above the take-off point), when present."""
    with open(path, "rb") as f:
        found = _RELATIVE_ALTITUDE.search(f.read(XMP_HEAD_BYTES))
    return float(found.group(1)) if found else None
