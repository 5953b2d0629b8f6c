"""zenith.json, written by the zenith stage: the top-down frame and how high the cameras stand
above the ground, which the ortho, metric and geolocate stages build on."""

from dataclasses import dataclass

from ..io import write_json
from ..zenith.frame import ZenithFrame
from . import read_record

KEYS = ("zenith", "camera_heights_units", "camera_height_median_units", "ground_band_units")


@dataclass(frozen=True)
class ZenithJson:
    frame: ZenithFrame
    camera_heights_units: list[float]  # every registered camera's height above the ground plane
    camera_height_median_units: float
    ground_band_units: float  # splats and SfM points within this of the ground plane are ground

    def write(self, path, details: dict) -> dict:
        """zenith.json: these values, and the stage's ``details`` for people (vertical, segmentation, ...)."""
        values = {**details, "zenith": self.frame.as_dict(), "camera_heights_units": self.camera_heights_units,
                  "camera_height_median_units": self.camera_height_median_units,
                  "ground_band_units": self.ground_band_units}
        write_json(path, values)
        return values

    @classmethod
    def read(cls, path) -> "ZenithJson":
        values = read_record(path, "zenith", KEYS)
        return cls(ZenithFrame.from_dict(values["zenith"]), list(values["camera_heights_units"]),
                   float(values["camera_height_median_units"]), float(values["ground_band_units"]))
