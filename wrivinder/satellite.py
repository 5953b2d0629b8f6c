"""The satellite tile: checked from its metadata, read as 8-bit RGB with a mask of the
pixels that hold ground (alpha, nodata and internal masks honoured).

Bands are picked by their colour interpretation (a tile may store B, G, R or add NIR);
unlabelled tiles are taken as RGB in band order, with a warning when there are more than
three. 16-bit and float tiles are stretched to 8 bits from percentiles of their valid pixels."""

import logging
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rasterio
from rasterio.enums import ColorInterp, MaskFlags
from rasterio.errors import NotGeoreferencedWarning, RasterioIOError
from rasterio.windows import Window

from .errors import InputError
from .geodesy import GeoGrid
from .sampling import sample_points

log = logging.getLogger(__name__)
MIN_VALID_FRACTION = 0.05  # a tile with less ground than this cannot place anything
MASK_CHECK_BLOCKS = 400  # the valid fraction is read from at most this many of the file's blocks
TILE_HELP = "e.g. EPSG:3857 for ESRI tiles, a UTM zone for NAIP"


@dataclass(frozen=True)
class TileInfo:
    """What a tile's header says, and the share of its pixels that hold ground."""

    path: Path
    grid: GeoGrid
    bands: tuple[int, ...]  # 1-based band indexes read as R, G, B (or one grey band)
    palette: bool
    dtype: str
    valid_fraction: float
    warnings: list[str] = field(default_factory=list)

    def summary(self) -> dict:
        return {"crs": self.grid.crs.to_string(), "satellite_px": [self.grid.width, self.grid.height],
                "gsd_m": list(self.grid.ground_sampling_distance_m()), "satellite_bands": list(self.bands),
                "satellite_dtype": self.dtype, "satellite_valid_fraction": self.valid_fraction,
                "satellite_warnings": self.warnings}


@dataclass
class Satellite:
    """An RGB satellite tile, its pixel grid and which pixels hold ground."""

    rgb: np.ndarray  # (H, W, 3) uint8
    grid: GeoGrid
    path: Path
    valid: np.ndarray | None = None  # (H, W) bool; None: every pixel

    def sample(self, lon, lat) -> np.ndarray:
        """(N, 3) uint8 colours at WGS84 points, bilinear; black off the tile."""
        col, row = self.grid.lonlat_to_pixel(np.ravel(lon), np.ravel(lat))
        return sample_points(self.rgb, col - 0.5, row - 0.5)  # raster pixel centres sit at .5

    def rgba(self) -> np.ndarray:
        """RGB, with the ground mask as a 4th channel (255 = ground) where the tile has holes:
        what fine alignment warps, so that a hole never counts as matched ground."""
        if self.valid is None:
            return self.rgb
        return np.dstack([self.rgb, self.valid.astype(np.uint8) * 255])


def _pick_bands(ds, path) -> tuple[tuple[int, ...], bool, list[str]]:
    """(bands, palette, warnings): R, G, B by colour interpretation, else the first three or one."""
    interp = list(ds.colorinterp)
    colour = [ColorInterp.red, ColorInterp.green, ColorInterp.blue]
    if all(c in interp for c in colour):
        return tuple(interp.index(c) + 1 for c in colour), False, []
    data = [i + 1 for i, c in enumerate(interp) if c != ColorInterp.alpha]
    if len(data) == 1 or interp[0] == ColorInterp.palette:
        if interp[0] == ColorInterp.palette:
            return (1,), True, []
        return (1,), False, ["one grey band: no chroma to match on, the search uses intensity and gradients only"]
    if len(data) < 3:
        raise InputError(path, f"GeoTIFF has {ds.count} bands ({', '.join(c.name for c in interp)}); "
                               "expected RGB(A), more bands with red/green/blue labelled, or 1 band")
    notes = []
    if len(data) > 3:
        notes.append(f"{len(data)} unlabelled bands: bands 1-3 are taken as red, green, blue "
                     "(label them with their colour interpretation to choose others)")
    return tuple(data[:3]), False, notes


def _open(path):
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "satellite tile not found")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            return rasterio.open(path)
    except RasterioIOError as err:
        raise InputError(path, f"not a readable GeoTIFF ({err})") from err


def _check_header(ds, path) -> GeoGrid:
    if ds.driver != "GTiff":
        raise InputError(path, f"not a GeoTIFF: the file is a {ds.driver} raster ({TILE_HELP}; "
                               "gdal_translate -of GTiff converts one)")
    if ds.crs is None:
        raise InputError(path, f"GeoTIFF has no CRS: the tile must be geo-registered ({TILE_HELP})")
    if ds.transform.is_identity:
        raise InputError(path, "GeoTIFF has no geotransform (pixel-to-CRS mapping)")
    if min(ds.width, ds.height) < 32:
        raise InputError(path, f"satellite tile is only {ds.width}x{ds.height} px")
    return GeoGrid(ds.transform, ds.crs, ds.width, ds.height)


def read_tile_grid(path) -> GeoGrid:
    """The tile's pixel grid from its header (checked as the scene check does), for the stages
    that need only its CRS or ground sampling distance."""
    with _open(path) as ds:
        return _check_header(ds, Path(path))


def _valid_fraction(ds, bands) -> float:
    """The share of ground pixels: 1 from the header when no band has a mask, else from the
    first colour band's mask (alpha, nodata and internal masks all show there) on a regular
    sample of at most ``MASK_CHECK_BLOCKS`` of the file's blocks, so a large tile is not
    decompressed whole."""
    if all(MaskFlags.all_valid in ds.mask_flag_enums[b - 1] for b in bands):
        return 1.0
    block_h, block_w = ds.block_shapes[bands[0] - 1]
    rows, cols = range(0, ds.height, block_h), range(0, ds.width, block_w)
    step = max(1, int(np.ceil(np.sqrt(len(rows) * len(cols) / MASK_CHECK_BLOCKS))))
    valid = total = 0
    with rasterio.Env(GDAL_CACHEMAX=64):  # MB: the block cache would otherwise grow with the sample
        for row in rows[step // 2::step] or rows[:1]:
            for col in cols[step // 2::step] or cols[:1]:
                mask = ds.read_masks(bands[0], window=Window(col, row, min(block_w, ds.width - col),
                                                             min(block_h, ds.height - row)))
                valid, total = valid + int((mask > 0).sum()), total + mask.size
    return valid / total


def inspect_satellite(path) -> TileInfo:
    """Check a tile from its header and a sample of its mask only: a 20000 px tile is not read."""
    path = Path(path)
    with _open(path) as ds:
        grid = _check_header(ds, path)
        bands, palette, notes = _pick_bands(ds, path)
        valid_fraction = _valid_fraction(ds, bands)
        dtype = ds.dtypes[bands[0] - 1]
    if valid_fraction < MIN_VALID_FRACTION:
        raise InputError(path, f"only {valid_fraction:.1%} of the tile holds ground (the rest is alpha 0, "
                               "nodata or masked)")
    if valid_fraction < 1:
        notes.append(f"{1 - valid_fraction:.0%} of the tile is masked (alpha, nodata): not searched")
    for note in notes:
        log.warning("%s: %s", path, note)
    return TileInfo(path, grid, bands, palette, dtype, valid_fraction, notes)


def _to_uint8(bands: np.ndarray, valid: np.ndarray, path) -> np.ndarray:
    if bands.dtype == np.uint8:
        return bands
    finite = np.isfinite(bands).all(axis=0) & valid if np.issubdtype(bands.dtype, np.floating) else valid
    values = bands[:, finite]
    if values.size == 0:
        raise InputError(path, "satellite has no finite pixel values")
    values = values[:, ::max(1, values.shape[1] // 1_000_000)]  # percentiles from at most ~1 M pixels
    lo, hi = np.percentile(values, [0.5, 99.5])
    scaled = (np.nan_to_num(bands.astype(np.float32), nan=lo) - lo) / max(hi - lo, 1e-12)
    return (np.clip(scaled, 0, 1) * 255 + 0.5).astype(np.uint8)


def load_satellite(path) -> Satellite:
    """Read a checked tile as RGB (a grey or palette band expanded) and its ground mask."""
    info = inspect_satellite(path)
    with _open(info.path) as ds:
        bands = ds.read(list(info.bands))
        valid = ds.dataset_mask() > 0
        if info.palette:
            lut = np.zeros((256, 3), np.uint8)
            for index, rgba in ds.colormap(1).items():
                lut[index] = rgba[:3]
            bands = np.moveaxis(lut[bands[0]], -1, 0)
    rgb = np.moveaxis(_to_uint8(bands, valid, info.path), 0, -1)
    if rgb.shape[2] == 1:
        rgb = np.repeat(rgb, 3, axis=2)
    return Satellite(np.ascontiguousarray(rgb), info.grid, info.path, None if valid.all() else valid)
