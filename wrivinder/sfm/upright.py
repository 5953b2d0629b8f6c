"""Photos as they are displayed, for COLMAP.

A phone held upright stores its pixels sideways and says so in EXIF Orientation. OpenCV,
which every later stage reads photos with, applies that tag; COLMAP does not. So SfM gets
upright copies of the photos whose tag turns or flips them, and the model's cameras, the
splats and the zenith all see one and the same image."""

import logging
import os
from pathlib import Path

from PIL import Image, ImageOps

from ..exif import EXIF_IFD, GPS_IFD, TAG_ORIENTATION, read_orientation

log = logging.getLogger(__name__)
JPEG_QUALITY = 97  # re-encoded copies: SIFT on them matches the originals' features


def upright_folder(images_dir, names, work_dir) -> tuple[Path, list[str]]:
    """The folder SfM reads: ``images_dir`` itself when no photo carries a turning EXIF
    orientation, else ``work_dir`` holding upright copies of those and links to the rest.
    Returns the folder and the names of the photos turned."""
    images_dir, work_dir = Path(images_dir), Path(work_dir)
    turned = [name for name in names if read_orientation(images_dir / name) != 1]
    if not turned:
        return images_dir, []
    work_dir.mkdir(parents=True, exist_ok=True)
    for name in names:
        source, target = (images_dir / name).resolve(), work_dir / name
        if name in turned:
            write_upright(source, target)
        else:
            os.symlink(source, target)
    log.info("%d of %d photos turned upright from their EXIF orientation before SfM", len(turned), len(names))
    return work_dir, turned


def write_upright(source: Path, target: Path) -> None:
    """``source`` with its EXIF orientation applied to the pixels and the tag reset to 1; the
    rest of its EXIF (make, model, focal length) kept for the camera priors."""
    with Image.open(source) as im:
        exif = im.getexif()
        for ifd in (EXIF_IFD, GPS_IFD):
            exif.get_ifd(ifd)  # loaded, so that they are written back with the copy
        upright = ImageOps.exif_transpose(im)
    exif[TAG_ORIENTATION] = 1
    options = {"quality": JPEG_QUALITY} if target.suffix.lower() in (".jpg", ".jpeg") else {}
    upright.save(target, exif=exif, **options)
