import numpy as np
import pytest
from pyproj import CRS, Transformer
from rasterio.transform import from_origin

from wrivinder.geodesy import GeoGrid, LocalFrame, geodesic_distance_m, haversine_m, utm_crs


def test_pixel_to_lonlat_in_3857_matches_pyproj():
    grid = GeoGrid(from_origin(-8560000.0, 4745000.0, 0.4, 0.4), CRS.from_epsg(3857), 500, 500)
    lon, lat = grid.pixel_to_lonlat([0.5, 250.0], [0.5, 400.25])
    x = -8560000.0 + np.array([0.5, 250.0]) * 0.4
    y = 4745000.0 - np.array([0.5, 400.25]) * 0.4
    lon_ref, lat_ref = Transformer.from_crs(3857, 4326, always_xy=True).transform(x, y)
    np.testing.assert_allclose(lon, lon_ref, atol=1e-10)
    np.testing.assert_allclose(lat, lat_ref, atol=1e-10)
    back = grid.lonlat_to_pixel(lon, lat)
    np.testing.assert_allclose(back, [[0.5, 250.0], [0.5, 400.25]], atol=1e-6)


def test_pixel_to_lonlat_in_utm_matches_pyproj():
    crs = utm_crs(39.04, -85.63)
    assert crs.to_epsg() == 32616
    grid = GeoGrid(from_origin(600000.0, 4322000.0, 0.6, 0.6), crs, 400, 300)
    lon, lat = grid.pixel_to_lonlat([10.0, 399.5], [20.0, 0.5])
    lon_ref, lat_ref = Transformer.from_crs(crs, 4326, always_xy=True).transform(
        600000.0 + np.array([10.0, 399.5]) * 0.6, 4322000.0 - np.array([20.0, 0.5]) * 0.6)
    np.testing.assert_allclose([lon, lat], [lon_ref, lat_ref], atol=1e-10)


def test_3857_units_are_not_ground_metres():
    # at 60 deg latitude one EPSG:3857 unit is about half a ground metre: cos(lat) on the
    # sphere, corrected by the ellipsoid's radii of curvature (3857 puts geodetic lat/lon on
    # a sphere, so east-west and north-south pixel sizes differ on the ground)
    x, y = Transformer.from_crs(4326, 3857, always_xy=True).transform(10.0, 60.0)
    grid = GeoGrid(from_origin(x - 100, y + 100, 1.0, 1.0), CRS.from_epsg(3857), 200, 200)
    gx, gy = grid.ground_sampling_distance_m()
    e2 = 0.00669437999014
    w = 1 - e2 * np.sin(np.radians(60.0)) ** 2
    east = np.cos(np.radians(60.0)) / np.sqrt(w)  # prime-vertical radius / a
    north = np.cos(np.radians(60.0)) * (1 - e2) / w ** 1.5  # meridional radius / a
    assert gx == pytest.approx(east, rel=1e-5) and gy == pytest.approx(north, rel=1e-5)


def test_utm_gsd_is_close_to_pixel_size():
    crs = utm_crs(42.03, -93.65)
    x, y = Transformer.from_crs(4326, crs, always_xy=True).transform(-93.65, 42.03)
    gx, gy = GeoGrid(from_origin(x, y, 0.4, 0.4), crs, 100, 100).ground_sampling_distance_m()
    assert gx == pytest.approx(0.4, rel=1e-3) and gy == pytest.approx(0.4, rel=1e-3)


def test_haversine_and_ellipsoid_distances_agree_at_metre_scale():
    lat, lon = 55.698, 13.195
    d_geod = geodesic_distance_m(lat, lon, lat + 1e-4, lon + 1e-4)
    d_hav = haversine_m(lat, lon, lat + 1e-4, lon + 1e-4)
    assert d_geod == pytest.approx(d_hav, rel=5e-3)
    assert geodesic_distance_m(0.0, 0.0, 0.0, 1.0) == pytest.approx(111319.49, abs=0.01)  # equator degree
    assert float(geodesic_distance_m(lat, lon, lat, lon)) == 0.0


def test_local_frame_round_trip_and_metric():
    frame = LocalFrame(39.16, -76.9, 60.0)
    xyz = np.array([[0.0, 0.0, 0.0], [100.0, -50.0, 2.0], [-250.0, 300.0, -1.0]])
    lat, lon, alt = frame.to_wgs84(xyz)
    np.testing.assert_allclose(frame.from_wgs84(lat, lon, alt), xyz, atol=1e-6)
    d = geodesic_distance_m(lat[0], lon[0], lat[1], lon[1])
    assert d == pytest.approx(np.hypot(100, 50), abs=1e-3)
