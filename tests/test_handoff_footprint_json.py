import numpy as np
import pytest
import rasterio
from rasterio.transform import from_origin

from wrivinder.errors import InputError
from wrivinder.handoff.footprint_json import FootprintJson


def test_the_satellite_scale_is_derived_once_on_the_tile_and_read_back(tmp_path):
    tile = tmp_path / "tile.tif"
    with rasterio.open(tile, "w", driver="GTiff", width=64, height=64, count=1, dtype="uint8", crs="EPSG:32633",
                       transform=from_origin(500000, 5200000, 0.5, 0.5)) as ds:
        ds.write(np.zeros((1, 64, 64), np.uint8))
    on_tile = FootprintJson(0.1, (120, 80), 12.0, 8.0).in_tile_pixels(tile)
    # UTM pixels are 0.5 m on the map, a little less on the ground (scale factor 0.9996 and latitude)
    assert on_tile.width_px == pytest.approx(24.0, rel=1e-3)
    assert on_tile.satellite_scale() == pytest.approx(0.2, rel=1e-3)
    on_tile.write(tmp_path / "footprint.json", {"scale": {"metres_per_unit": 2.5}})
    read = FootprintJson.read(tmp_path / "footprint.json")
    assert read.satellite_px_per_zenith_px == on_tile.satellite_px_per_zenith_px and read.metres_per_unit == 2.5


def test_without_a_tile_the_scale_is_an_error_naming_the_file(tmp_path):
    FootprintJson(0.1, (120, 80), 12.0, 8.0).write(tmp_path / "footprint.json", {})
    with pytest.raises(InputError, match="footprint.json: footprint has no satellite size"):
        FootprintJson.read(tmp_path / "footprint.json").satellite_scale()
