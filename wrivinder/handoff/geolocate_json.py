"""geolocate.json (one SfM model, the geolocate stage) and models.json (the scene, the merge of its
models): the verdict, its confidence, the placed render and, for one model, the model -> local
similarity that georeference applies."""

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geodesy import LocalFrame
from ..placement import Placement
from . import read_record


@dataclass(frozen=True)
class GeolocateJson:
    verdict: str  # placed | ambiguous
    confidence: float
    source: str | None  # the render the placement used
    placement: Placement | None  # zenith -> satellite pixels
    coverage: dict | None  # models.json: photos written and placed of those given
    similarity: dict | None  # geolocate.json: the model -> local metric similarity
    path: str

    @classmethod
    def read(cls, path, stage: str = "geolocate") -> "GeolocateJson":
        values = read_record(path, stage, ("verdict", "confidence"))
        placement = values.get("placement")
        return cls(values["verdict"], float(values["confidence"]), values.get("source"),
                   Placement.from_dict(placement) if placement else None, values.get("coverage"),
                   values.get("similarity"), str(path))

    def model_to_local(self) -> tuple[float, np.ndarray, np.ndarray, LocalFrame]:
        """(scale, rotation, translation, frame) of the model -> local similarity."""
        try:
            sim = self.similarity
            frame = sim["local_frame"]
            return (float(sim["scale_m_per_unit"]), np.asarray(sim["rotation"], float),
                    np.asarray(sim["translation_m"], float),
                    LocalFrame(float(frame["lat0"]), float(frame["lon0"]), float(frame["alt0"])))
        except (KeyError, TypeError, ValueError) as err:
            raise InputError(self.path, f"no usable model -> world similarity ({err}); rerun geolocate") from err

    def as_dict(self) -> dict:
        """What other files repeat of it (cameras.geojson, models.json's per-model entries)."""
        return {"verdict": self.verdict, "confidence": self.confidence, "source": self.source,
                "placement": None if self.placement is None else self.placement.as_dict()}
