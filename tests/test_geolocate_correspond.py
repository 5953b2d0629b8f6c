"""Zenith pixel -> satellite pixel -> CRS -> WGS84 -> local metres, against pyproj directly;
and the model <-> world correspondences built from them."""

import numpy as np
import pytest
from pyproj import CRS, Geod, Transformer
from rasterio.transform import from_origin

from wrivinder.geodesy import GeoGrid, utm_crs
from wrivinder.geolocate.correspond import (
    covered_grid,
    ground_correspondences,
    metres_per_model_unit,
    placement_frame,
    satellite_to_local,
    sfm_correspondences,
)
from wrivinder.placement import Placement
from wrivinder.zenith.frame import ZenithFrame

GEOD = Geod(ellps="WGS84")


def _reference_local(grid: GeoGrid, cols, rows, lat0, lon0):
    """The chain written out with pyproj alone: pixel -> CRS (affine by hand) -> WGS84 -> tmerc."""
    a = grid.transform
    x = a.c + a.a * np.asarray(cols) + a.b * np.asarray(rows)
    y = a.f + a.d * np.asarray(cols) + a.e * np.asarray(rows)
    lon, lat = Transformer.from_crs(grid.crs, 4326, always_xy=True).transform(x, y)
    tm = CRS.from_proj4(f"+proj=tmerc +lat_0={lat0} +lon_0={lon0} +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m")
    e, n = Transformer.from_crs(4326, tm, always_xy=True).transform(lon, lat)
    return np.column_stack([e, n]), lon, lat


GRIDS = {
    "EPSG:3857": GeoGrid(from_origin(-8560000.0, 4745000.0, 0.3, 0.3), CRS.from_epsg(3857), 600, 500),
    "UTM": GeoGrid(from_origin(600000.0, 4322000.0, 0.6, 0.6), utm_crs(39.04, -85.63), 400, 300),
}


@pytest.mark.parametrize("name", list(GRIDS))
def test_pixel_to_local_matches_pyproj(name):
    grid = GRIDS[name]
    placement = Placement((300.0, 150.0), 20.0, 0.5, (160, 160))
    frame = placement_frame(placement, grid, ground_altitude_m=12.0)
    lon_c, lat_c = grid.pixel_to_lonlat([300.0], [150.0])
    assert (frame.lat0, frame.lon0, frame.alt0) == pytest.approx((lat_c[0], lon_c[0], 12.0), abs=1e-12)
    px = np.array([[300.0, 150.0], [0.5, 0.5], [399.5, 299.5], [123.25, 77.75]])
    local = satellite_to_local(px, grid, frame)
    ref, lon, lat = _reference_local(grid, px[:, 0], px[:, 1], frame.lat0, frame.lon0)
    np.testing.assert_allclose(local[:, :2], ref, atol=1e-6)
    np.testing.assert_allclose(local[0, :2], [0, 0], atol=1e-6)
    assert np.all(local[:, 2] == 0.0)  # the ground
    # local distances are ground distances on the ellipsoid (never CRS units: 3857's are 1/cos(lat) too big)
    _, _, d = GEOD.inv(lon[1], lat[1], lon[2], lat[2])
    assert np.linalg.norm(local[2, :2] - local[1, :2]) == pytest.approx(d, rel=2e-6)
    # and a zenith pixel goes through the placement first
    z = satellite_to_local(placement.zenith_to_satellite([[80.0, 80.0]]), grid, frame)
    np.testing.assert_allclose(z, [[0.0, 0.0, 0.0]], atol=1e-6)


def test_3857_units_are_not_metres():
    grid = GRIDS["EPSG:3857"]
    frame = placement_frame(Placement((300.0, 250.0), 0.0, 0.5, (10, 10)), grid)
    local = satellite_to_local([[300.0, 250.0], [400.0, 250.0]], grid, frame)
    metres = np.linalg.norm(local[1] - local[0])
    assert metres == pytest.approx(100 * 0.3 * np.cos(np.radians(frame.lat0)), rel=3e-3)  # ~23 m, not 30 m


def test_covered_grid_is_regular_inside_the_coverage_and_thinned_deterministically():
    alpha = np.zeros((40, 60), np.float32)
    alpha[8:24, 12:44] = 1.0
    px = covered_grid(alpha, 0.5, 4.0, 10_000)
    assert len(px) == 4 * 8  # 16 rows / 4, 32 columns / 4
    assert px[:, 0].min() == 14.0 and px[:, 1].min() == 10.0  # continuous centres of 4-px cells
    a = covered_grid(alpha, 0.5, 2.0, 50, seed=3)
    b = covered_grid(alpha, 0.5, 2.0, 50, seed=3)
    assert len(a) == 50 and np.array_equal(a, b)


def _zenith(up=(0.0, -1.0, 0.2)):
    up = np.asarray(up) / np.linalg.norm(up)
    x = np.cross(up, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(up, x)
    return ZenithFrame(np.stack([x, y, up]), np.array([0.5, -1.0, 2.0]), 0.05, 100, 80)


def test_ground_correspondences_lie_on_the_ground_plane():
    zen = _zenith()
    grid = GRIDS["UTM"]
    placement = Placement((200.0, 150.0), -30.0, 0.4, (100, 80))
    frame = placement_frame(placement, grid)
    alpha = np.ones((80, 100), np.float32)
    corr = ground_correspondences(zen, placement, alpha, grid, frame, 0.5, 5.0, 1000)
    assert len(corr) == 20 * 16 and set(corr.kind) == {"ground"}
    back = zen.model_to_pixel(corr.model)
    np.testing.assert_allclose(back[:, :2], corr.zenith_px, atol=1e-9)
    np.testing.assert_allclose(back[:, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(corr.local[:, 2], 0.0)
    # the local spacing of neighbouring grid points is 5 zenith px x placement scale x GSD
    step = np.linalg.norm(corr.local[1] - corr.local[0])
    assert step == pytest.approx(5 * 0.4 * 0.6 / 0.9997, rel=2e-4)  # UTM units = ground metres x k, k ~ 0.9997 here
    assert metres_per_model_unit(placement, grid, zen) == pytest.approx(0.4 * 0.6 / 0.05, rel=2e-3)


def test_sfm_points_take_their_nearest_rendered_splat():
    zen = _zenith()
    grid = GRIDS["UTM"]
    placement = Placement((200.0, 150.0), 10.0, 0.4, (100, 80))
    frame = placement_frame(placement, grid)
    alpha = np.ones((80, 100), np.float32)
    alpha[:, 60:] = 0.0  # right part not covered
    splat_px = np.array([[20.5, 30.5, 0.1], [40.5, 10.5, -0.05], [70.5, 40.5, 0.0], [30.5, 60.5, 2.0]])
    splats = zen.pixel_to_model(splat_px)  # the last one is far above the ground band
    near = splats + [0.02, 0.0, 0.0]  # 0.4 zenith px away
    far = zen.pixel_to_model([[50.5, 50.5, 0.0]])  # no splat near it
    high = zen.pixel_to_model([[20.5, 30.5, 1.0]])  # outside the ground band
    points = np.vstack([near, far, high])
    corr = sfm_correspondences(points, splats, zen, placement, alpha, grid, frame, band_units=0.3, threshold=0.5,
                               nearest_px=2.0, max_points=100)
    # kept: the first two (the third's splat is on an uncovered pixel, the fourth's is not rendered)
    assert len(corr) == 2 and set(corr.kind) == {"sfm"}
    np.testing.assert_allclose(corr.model, near[:2])
    np.testing.assert_allclose(corr.zenith_px, splat_px[:2, :2])
    expected_xy = satellite_to_local(placement.zenith_to_satellite(splat_px[:2, :2]), grid, frame)[:, :2]
    np.testing.assert_allclose(corr.local[:, :2], expected_xy, atol=1e-9)
    mpu = metres_per_model_unit(placement, grid, zen)
    np.testing.assert_allclose(corr.local[:, 2], splat_px[:2, 2] * mpu, rtol=1e-9)
    empty = sfm_correspondences(np.zeros((0, 3)), splats, zen, placement, alpha, grid, frame, 0.3, 0.5, 2.0, 10)
    assert len(empty) == 0
