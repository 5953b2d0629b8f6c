"""Tiles as users have them: masks, band orders, 16 bits, other formats; read from the
header where a check needs no pixels."""

import numpy as np
import pytest
import rasterio
from PIL import Image
from rasterio.enums import ColorInterp
from rasterio.transform import from_origin

from wrivinder.errors import InputError
from wrivinder.satellite import inspect_satellite, load_satellite


def _tiff(path, data, crs="EPSG:32616", interp=None, **extra):
    count, height, width = data.shape
    kw = dict(driver="GTiff", width=width, height=height, count=count, dtype=data.dtype.name,
              transform=from_origin(600000, 4322000, 0.5, 0.5), **extra)
    if crs:
        kw["crs"] = crs
    with rasterio.open(path, "w", **kw) as ds:
        ds.write(data)
        if interp:
            ds.colorinterp = interp
    return path


def _plain(path, bands=3, size=64, crs="EPSG:32616"):
    return _tiff(path, np.full((bands, size, size), 100, np.uint8), crs=crs)


def test_geotiff_without_crs(tmp_path):
    with pytest.raises(InputError, match="no CRS"):
        load_satellite(_plain(tmp_path / "satellite.tif", crs=None))


def test_geotiff_with_two_unlabelled_bands(tmp_path):
    with pytest.raises(InputError, match="2 bands"):
        load_satellite(_plain(tmp_path / "satellite.tif", bands=2))


def test_unreadable_file(tmp_path):
    (tmp_path / "satellite.tif").write_text("hello")
    with pytest.raises(InputError, match="not a readable GeoTIFF"):
        load_satellite(tmp_path / "satellite.tif")


def test_png_named_tif_is_not_a_geotiff(tmp_path):
    Image.fromarray(np.zeros((64, 64, 3), np.uint8)).save(tmp_path / "satellite.tif", format="PNG")
    with pytest.raises(InputError, match="not a GeoTIFF: the file is a PNG raster"):
        inspect_satellite(tmp_path / "satellite.tif")


def test_single_band_is_replicated_with_a_warning(tmp_path):
    path = _plain(tmp_path / "satellite.tif", bands=1)
    info = inspect_satellite(path)
    assert info.bands == (1,) and "no chroma" in info.warnings[0]
    sat = load_satellite(path)
    assert sat.rgb.shape == (64, 64, 3) and sat.grid.crs.to_epsg() == 32616 and sat.valid is None


def test_alpha_marks_the_ground(tmp_path):
    data = np.full((4, 64, 64), 120, np.uint8)
    data[3] = 255
    data[3, :, :28] = 0  # 44 % transparent, as an orthophoto's unseen edge
    path = _tiff(tmp_path / "satellite.tif", data, photometric="RGB", alpha="YES",
                 interp=[ColorInterp.red, ColorInterp.green, ColorInterp.blue, ColorInterp.alpha])
    info = inspect_satellite(path)
    assert info.valid_fraction == pytest.approx(36 / 64, abs=0.01) and "44% of the tile is masked" in info.warnings[0]
    sat = load_satellite(path)
    assert sat.valid[:, :28].sum() == 0 and sat.valid[:, 28:].all()
    assert sat.rgba().shape == (64, 64, 4) and (sat.rgba()[:, :28, 3] == 0).all()


def test_nodata_marks_the_ground_and_an_empty_tile_is_refused(tmp_path):
    data = np.full((1, 64, 64), 80, np.uint8)
    data[0, :32] = 0
    sat = load_satellite(_tiff(tmp_path / "half.tif", data, nodata=0))
    assert sat.valid[:32].sum() == 0 and sat.valid[32:].all()
    with pytest.raises(InputError, match="only 0.0% of the tile holds ground"):
        inspect_satellite(_tiff(tmp_path / "empty.tif", np.zeros((1, 64, 64), np.uint8), nodata=0))


def test_bands_are_picked_by_colour_and_16_bits_are_stretched(tmp_path):
    rng = np.random.default_rng(0)
    bgrn = rng.integers(1000, 3000, (4, 64, 64)).astype(np.uint16)
    bgrn[0] += 5000  # blue the brightest, so a band mix-up shows
    bgrn[0, 0, 0] = 65535  # one hot pixel must not squash the stretch
    path = _tiff(tmp_path / "satellite.tif", bgrn,
                 interp=[ColorInterp.blue, ColorInterp.green, ColorInterp.red, ColorInterp.undefined])
    info = inspect_satellite(path)
    assert info.bands == (3, 2, 1) and info.dtype == "uint16" and info.warnings == []
    sat = load_satellite(path)
    assert sat.rgb.dtype == np.uint8
    assert sat.rgb[..., 2].mean() > 200 and sat.rgb[..., 0].mean() < 90  # blue bright, red dark
    unlabelled = _tiff(tmp_path / "unlabelled.tif", bgrn)
    assert inspect_satellite(unlabelled).bands == (1, 2, 3)
    assert "4 unlabelled bands" in inspect_satellite(unlabelled).warnings[0]


def test_a_large_tile_is_checked_from_its_header(tmp_path):
    """20000 x 20000 px (1.2 GB of RGB) is checked without reading its pixels."""
    path = tmp_path / "big.tif"
    with rasterio.open(path, "w", driver="GTiff", width=20000, height=20000, count=3, dtype="uint8",
                       crs="EPSG:32616", transform=from_origin(600000, 4322000, 0.3, 0.3), tiled=True,
                       compress="deflate", sparse_ok=True):
        pass
    import tracemalloc
    tracemalloc.start()
    info = inspect_satellite(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert (info.grid.width, info.grid.height) == (20000, 20000)
    assert peak < 50 * 2 ** 20  # bytes Python allocated: the decimated mask, not the raster


def test_sample_reads_the_pixel_under_a_lonlat(tmp_path):
    sat = load_satellite(_plain(tmp_path / "satellite.tif", size=200))
    sat.rgb[120, 30] = (200, 10, 60)
    lon, lat = sat.grid.pixel_to_lonlat([30.5, 5.5], [120.5, 5.5])  # the centres of (row 120, col 30) and (5, 5)
    np.testing.assert_array_equal(sat.sample(lon, lat), [[200, 10, 60], [100, 100, 100]])
    many = sat.sample(np.full(40000, lon[1]), np.full(40000, lat[1]))  # more points than cv2.remap takes at once
    assert many.shape == (40000, 3) and (many == 100).all()
