"""Coordinates with their CRS: satellite pixels, WGS84 and a local metric frame.

All projections go through pyproj/rasterio. EPSG:3857 units are not ground metres
(they are ground metres x 1/cos(lat)), so ground distances and sampling distances are
measured on the ellipsoid with ``pyproj.Geod``.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pyproj import CRS, Geod, Transformer
from rasterio.transform import Affine

WGS84 = CRS.from_epsg(4326)
GEOD = Geod(ellps="WGS84")
EARTH_MEAN_RADIUS_M = 6_371_008.8


def geodesic_distance_m(lat1, lon1, lat2, lon2) -> np.ndarray:
    """Distance on the WGS84 ellipsoid in metres (the metrics' 'haversine' error)."""
    shape = np.broadcast(np.asarray(lat1), np.asarray(lon1), np.asarray(lat2), np.asarray(lon2)).shape
    b = [np.broadcast_to(np.asarray(a, float), shape).ravel() for a in (lon1, lat1, lon2, lat2)]
    _, _, dist = GEOD.inv(*b)
    return np.asarray(dist).reshape(shape)


def haversine_m(lat1, lon1, lat2, lon2) -> np.ndarray:
    """Great-circle distance on the mean-radius sphere; a cross-check for the ellipsoid one."""
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dp, dl = p2 - p1, np.radians(np.asarray(lon2) - np.asarray(lon1))
    a = np.sin(dp / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dl / 2) ** 2
    return 2 * EARTH_MEAN_RADIUS_M * np.arcsin(np.sqrt(a))


def utm_crs(lat: float, lon: float) -> CRS:
    """The WGS84 UTM zone CRS that holds (lat, lon)."""
    zone = int((lon + 180) // 6) % 60 + 1
    return CRS.from_epsg((32600 if lat >= 0 else 32700) + zone)


@dataclass(frozen=True)
class LocalFrame:
    """A metric frame centred on a scene: x east, y north, z up (metres above alt0).

    Built as a transverse Mercator with unit scale at the origin, so within a few
    hundred metres distances and angles are those of the ground to better than 1e-8.
    """

    lat0: float
    lon0: float
    alt0: float = 0.0

    @cached_property
    def crs(self) -> CRS:
        return CRS.from_proj4(
            f"+proj=tmerc +lat_0={self.lat0} +lon_0={self.lon0} +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
        )

    @cached_property
    def _from_wgs84(self) -> Transformer:
        return Transformer.from_crs(WGS84, self.crs, always_xy=True)

    @cached_property
    def _to_wgs84(self) -> Transformer:
        return Transformer.from_crs(self.crs, WGS84, always_xy=True)

    @classmethod
    def centred_on(cls, lat, lon, alt) -> "LocalFrame":
        return cls(float(np.mean(lat)), float(np.mean(lon)), float(np.mean(alt)))

    def from_wgs84(self, lat, lon, alt) -> np.ndarray:
        """(N,) lat/lon/alt -> (N, 3) local xyz."""
        x, y = self._from_wgs84.transform(np.asarray(lon, float), np.asarray(lat, float))
        return np.column_stack([x, y, np.asarray(alt, float) - self.alt0])

    def to_wgs84(self, xyz) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(N, 3) local xyz -> lat, lon, alt arrays."""
        xyz = np.atleast_2d(np.asarray(xyz, float))
        lon, lat = self._to_wgs84.transform(xyz[:, 0], xyz[:, 1])
        return np.asarray(lat), np.asarray(lon), xyz[:, 2] + self.alt0


@dataclass(frozen=True)
class GeoGrid:
    """A raster's pixel grid in its CRS (rasterio affine: pixel corner convention)."""

    transform: Affine
    crs: CRS
    width: int
    height: int

    def pixel_to_crs(self, cols, rows) -> tuple[np.ndarray, np.ndarray]:
        """Continuous pixel coordinates (col, row; 0.5 = centre of the first pixel) -> CRS x, y."""
        x, y = self.transform @ (np.asarray(cols, float), np.asarray(rows, float))
        return np.asarray(x), np.asarray(y)

    def crs_to_pixel(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        c, r = ~self.transform @ (np.asarray(x, float), np.asarray(y, float))
        return np.asarray(c), np.asarray(r)

    def pixel_to_lonlat(self, cols, rows) -> tuple[np.ndarray, np.ndarray]:
        x, y = self.pixel_to_crs(cols, rows)
        lon, lat = Transformer.from_crs(self.crs, WGS84, always_xy=True).transform(x, y)
        return np.asarray(lon), np.asarray(lat)

    def lonlat_to_pixel(self, lon, lat) -> tuple[np.ndarray, np.ndarray]:
        x, y = Transformer.from_crs(WGS84, self.crs, always_xy=True).transform(
            np.asarray(lon, float), np.asarray(lat, float))
        return self.crs_to_pixel(x, y)

    def ground_sampling_distance_m(self, col=None, row=None) -> tuple[float, float]:
        """Ground metres per pixel along columns and rows at a pixel (default: tile centre)."""
        col = self.width / 2 if col is None else col
        row = self.height / 2 if row is None else row
        lon, lat = self.pixel_to_lonlat([col, col + 1, col], [row, row, row + 1])
        gx = geodesic_distance_m(lat[0], lon[0], lat[1], lon[1])
        gy = geodesic_distance_m(lat[0], lon[0], lat[2], lon[2])
        return float(gx), float(gy)

    def bounds_lonlat_contains(self, lon, lat, margin_px: float = 0.0) -> np.ndarray:
        c, r = self.lonlat_to_pixel(lon, lat)
        return (c >= margin_px) & (r >= margin_px) & (c <= self.width - margin_px) & (r <= self.height - margin_px)
