"""The scene layout (input, never written to) and its validation.

    <root>/images/        ground photos (.jpg/.jpeg/.png)
    <root>/satellite.tif  RGB(A) or single-band GeoTIFF with a CRS (wrivinder.satellite)
    <root>/cameras_gt.csv optional: image,lat,lon,alt
    <root>/scene.yaml     optional metadata
Each check raises InputError naming the file and the problem.
"""

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from PIL import Image, UnidentifiedImageError

from .errors import InputError
from .exif import read_gps, read_relative_altitude
from .satellite import TileInfo, inspect_satellite

log = logging.getLogger(__name__)

IMAGE_SUFFIXES = {".jpg", ".jpeg", ".png"}
GT_COLUMNS = ["image", "lat", "lon", "alt"]
LAYOUT_HELP = (
    "A scene folder holds images/ (the ground photos, .jpg/.jpeg/.png), satellite.tif "
    "(a GeoTIFF with a CRS), and optionally cameras_gt.csv (image,lat,lon,alt) and scene.yaml."
)


@dataclass(frozen=True)
class SceneLayout:
    root: Path

    @property
    def images_dir(self) -> Path:
        return self.root / "images"

    @property
    def satellite(self) -> Path:
        return self.root / "satellite.tif"

    @property
    def ground_truth(self) -> Path:
        return self.root / "cameras_gt.csv"

    @property
    def metadata(self) -> Path:
        return self.root / "scene.yaml"


def list_images(images_dir) -> list[str]:
    """Names of the photos in ``images_dir`` (sorted), without opening them."""
    images_dir = Path(images_dir)
    if not images_dir.is_dir():
        raise InputError(images_dir, f"no images folder. {LAYOUT_HELP}")
    return sorted(p.name for p in images_dir.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file())


def check_images(images_dir, min_images: int) -> list[str]:
    """Every photo decodes fully and there are at least ``min_images`` of them."""
    names = list_images(images_dir)
    if len(names) < min_images:
        raise InputError(images_dir, f"{len(names)} photos found, at least {min_images} are needed "
                                     f"(.jpg/.jpeg/.png, config sfm.min_images)")
    for name in names:
        path = Path(images_dir) / name
        try:
            with Image.open(path) as im:
                im.load()
                if min(im.size) < 16:
                    raise InputError(path, f"image is {im.size[0]}x{im.size[1]} px, too small for features")
        except (UnidentifiedImageError, OSError, SyntaxError) as err:
            raise InputError(path, f"not a readable image ({err})") from err
    return names


def read_camera_table(path, extra=()) -> pd.DataFrame:
    """A CSV of image,lat,lon,alt rows (ground truth or predictions), columns checked, names as
    text; the ``extra`` columns are kept where the file has them."""
    path = Path(path)
    try:
        table = pd.read_csv(path)
    except (FileNotFoundError, pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        raise InputError(path, f"not a readable CSV ({err})") from err
    missing = [c for c in GT_COLUMNS if c not in table.columns]
    if missing:
        raise InputError(path, f"missing column(s) {missing}; expected header {','.join(GT_COLUMNS)}")
    table = table[GT_COLUMNS + [c for c in extra if c in table.columns]].copy()
    table["image"] = table["image"].astype(str)
    return table


def load_ground_truth(path, image_names) -> pd.DataFrame:
    """image,lat,lon,alt rows; every image named must be one of the scene's photos."""
    path = Path(path)
    table = read_camera_table(path)
    for col in ("lat", "lon", "alt"):
        values = pd.to_numeric(table[col], errors="coerce")
        bad = table.loc[values.isna() | ~np.isfinite(values), "image"].tolist()
        if bad:
            raise InputError(path, f"column {col} is not a finite number for {bad[:5]}")
        table[col] = values.astype(float)
    for col, limit in (("lat", 90.0), ("lon", 180.0)):
        out = table.loc[table[col].abs() > limit, "image"].tolist()
        if out:
            raise InputError(path, f"{col} outside [-{limit:g}, {limit:g}] degrees for {out[:5]}")
    dup = table.loc[table["image"].duplicated(), "image"].tolist()
    if dup:
        raise InputError(path, f"image(s) listed more than once: {dup[:5]}")
    unknown = sorted(set(table["image"]) - set(image_names))
    if unknown:
        raise InputError(path, f"{len(unknown)} row(s) name no photo in images/: {unknown[:5]}")
    return table.reset_index(drop=True)


def check_coverage(tile: TileInfo, ground_truth: pd.DataFrame) -> None:
    """Ground-truth cameras must fall on the tile, else no placement can be right."""
    inside = tile.grid.bounds_lonlat_contains(ground_truth["lon"].to_numpy(), ground_truth["lat"].to_numpy())
    if not inside.all():
        outside = ground_truth.loc[~inside, "image"].tolist()
        raise InputError(tile.path, f"tile does not cover the scene: {len(outside)} of {len(inside)} "
                                         f"ground-truth cameras lie outside it (e.g. {outside[:3]})")


def load_metadata(path) -> dict:
    path = Path(path)
    if not path.is_file():
        return {}
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as err:
        raise InputError(path, f"not valid YAML ({err})") from err
    if not isinstance(data, dict):
        raise InputError(path, "expected a mapping of metadata keys")
    return data


def scene_camera_height(metadata: dict, metadata_path, images_dir, names) -> dict | None:
    """How high the cameras were above the ground, when the scene says: scene.yaml's
    ``camera_height_m``, else the median of the photos' DJI XMP ``RelativeAltitude``."""
    if "camera_height_m" in metadata:
        value = metadata["camera_height_m"]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise InputError(metadata_path, f"camera_height_m must be a positive number of metres, got {value!r}")
        return {"camera_height_m": float(value), "source": "scene.yaml camera_height_m"}
    heights = [h for h in (read_relative_altitude(Path(images_dir) / n) for n in names) if h is not None and h > 0]
    if not heights:
        return None
    return {"camera_height_m": float(np.median(heights)),
            "source": f"XMP drone-dji:RelativeAltitude (median of {len(heights)} of {len(names)} photos)"}


def validate_scene(root, min_images: int, need_satellite: bool = True) -> dict:
    """Check the whole scene folder; return a summary (counts, CRS, GSD)."""
    layout = SceneLayout(Path(root))
    names = check_images(layout.images_dir, min_images)
    metadata = load_metadata(layout.metadata)
    summary = {"root": str(layout.root), "images": len(names), "metadata": metadata,
               "camera_height": scene_camera_height(metadata, layout.metadata, layout.images_dir, names)}
    gt = load_ground_truth(layout.ground_truth, names) if layout.ground_truth.is_file() else None
    summary["ground_truth_rows"] = 0 if gt is None else len(gt)
    summary["satellite"] = layout.satellite.exists()
    if need_satellite or summary["satellite"]:
        if not layout.satellite.is_file():
            raise InputError(layout.satellite, f"satellite tile not found. {LAYOUT_HELP}")
        tile = inspect_satellite(layout.satellite)
        summary.update(tile.summary())
        if gt is not None:
            check_coverage(tile, gt)
        summary["photo_gps_off_tile"] = photos_gps_off_tile(tile, layout.images_dir, names)
    return summary


def photos_gps_off_tile(tile: TileInfo, images_dir, names) -> list[str]:
    """Photos whose EXIF GPS lies off the tile: a warning only, as the pipeline never uses
    that GPS (a tile of the wrong place is the likely cause)."""
    fixes = {name: read_gps(Path(images_dir) / name) for name in names}
    fixes = {name: fix for name, fix in fixes.items() if fix is not None}
    if not fixes:
        return []
    lat, lon = (np.array([fix[i] for fix in fixes.values()]) for i in (0, 1))
    off = [name for name, inside in zip(fixes, tile.grid.bounds_lonlat_contains(lon, lat)) if not inside]
    if off:
        log.warning("%s: %d of %d photos with EXIF GPS were taken off this tile (e.g. %s); is it the right "
                    "tile? (the GPS is not used)", tile.path, len(off), len(fixes), ", ".join(off[:3]))
    return off
