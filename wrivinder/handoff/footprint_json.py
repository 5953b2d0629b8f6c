"""footprint.json, written by the metric stage: the zenith render's size in metres and, with a
tile, in its pixels. The satellite pixels per zenith pixel are derived here, by the metric
stage, and written: the dtm and geolocate stages read them (each recomputed them before)."""

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from ..io import write_json
from ..satellite import read_tile_grid
from . import read_record

KEYS = ("metres_per_zenith_px", "zenith_size_px", "W_m", "H_m")


@dataclass(frozen=True)
class FootprintJson:
    metres_per_zenith_px: float
    zenith_size_px: tuple[int, int]  # the render's width and height
    width_m: float
    height_m: float
    width_px: float | None = None  # on the tile, in its pixels; None without a tile
    height_px: float | None = None
    satellite_gsd_m: tuple[float, float] | None = None
    satellite_px_per_zenith_px: float | None = None
    metres_per_unit: float | None = None  # the model's scale (read back from the stage's ``scale`` details)
    path: str | None = None  # where it was read from, to name it in errors

    def in_tile_pixels(self, satellite) -> "FootprintJson":
        """The footprint on a tile: its size in that tile's pixels (and the tile's ground sampling)."""
        gsd = read_tile_grid(satellite).ground_sampling_distance_m()
        width_px, height_px = self.width_m / gsd[0], self.height_m / gsd[1]
        per_zenith_px = float(np.mean([width_px / self.zenith_size_px[0], height_px / self.zenith_size_px[1]]))
        return replace(self, width_px=width_px, height_px=height_px, satellite_gsd_m=(float(gsd[0]), float(gsd[1])),
                       satellite_px_per_zenith_px=per_zenith_px)

    def satellite_scale(self) -> float:
        """Satellite pixels per zenith pixel, or an error naming the file where there was no tile."""
        if self.satellite_px_per_zenith_px is None:
            raise InputError(self.path or "footprint.json", "footprint has no satellite size (W_px, H_px): the "
                                                            "metric stage ran without a tile")
        return self.satellite_px_per_zenith_px

    def write(self, path, details: dict) -> dict:
        values = {**details, "metres_per_zenith_px": self.metres_per_zenith_px,
                  "zenith_size_px": list(self.zenith_size_px), "W_m": self.width_m, "H_m": self.height_m}
        if self.width_px is not None:
            values.update(W_px=self.width_px, H_px=self.height_px, satellite_gsd_m=list(self.satellite_gsd_m),
                          satellite_px_per_zenith_px=self.satellite_px_per_zenith_px)
        write_json(path, values)
        return values

    @classmethod
    def read(cls, path) -> "FootprintJson":
        values = read_record(path, "metric", KEYS)
        gsd = values.get("satellite_gsd_m")
        return cls(float(values["metres_per_zenith_px"]), tuple(values["zenith_size_px"]), float(values["W_m"]),
                   float(values["H_m"]), values.get("W_px"), values.get("H_px"), tuple(gsd) if gsd else None,
                   values.get("satellite_px_per_zenith_px"), values.get("scale", {}).get("metres_per_unit"), str(path))
