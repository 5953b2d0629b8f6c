"""dtm.json, written by the dtm stage: each render's best placements on the tile and its
wide-scale check, which the geolocate stage verifies and judges."""

from dataclasses import dataclass

from ..errors import InputError
from ..io import write_json
from ..placement import Placement
from . import read_record


@dataclass(frozen=True)
class RenderSearch:
    peaks: list[dict]  # the best first, then the next distinct peaks (Placement fields, score, scale_factor)
    scale_check: dict | None  # the wide-scale check of the footprint's scale, if it ran


@dataclass(frozen=True)
class DtmJson:
    best: Placement  # the lead render's best placement
    renders: dict[str, RenderSearch]  # by source name (splat, ortho)
    scale_factors: list[float]  # the footprint scale factors the search covered

    @classmethod
    def from_dict(cls, values: dict, path) -> "DtmJson":
        """A file with ``sources`` (one entry per render searched), or the best and peaks of one render."""
        try:
            best = Placement.from_dict(values["best"])
            sources = values.get("sources") or {values.get("source", "splat"): values}
            renders = {name: RenderSearch([found["best"], *found.get("peaks", [])], found.get("scale_check"))
                       for name, found in sources.items()}
        except (KeyError, TypeError, ValueError) as err:
            raise InputError(path, f"no usable 'best' placement (centre_px, rotation_deg, scale, zenith_size): "
                                   f"{err}; rerun the dtm stage") from err
        factors = values.get("heatmap", {}).get("scale_factors")
        return cls(best, renders, [float(f) for f in factors] if factors is not None and len(factors) else [1.0])

    @classmethod
    def read(cls, path, zenith_size) -> "DtmJson":
        """dtm.json for a render of ``zenith_size`` (width, height): a search made for another
        render (the zenith stage reran since) is an error."""
        dtm = cls.from_dict(read_record(path, "dtm", ("best",)), path)
        if tuple(dtm.best.zenith_size) != tuple(zenith_size):
            raise InputError(path, f"placement is for a {dtm.best.zenith_size[0]}x{dtm.best.zenith_size[1]} render "
                                   f"but zenith.json's is {zenith_size[0]}x{zenith_size[1]}; rerun the dtm stage")
        return dtm

    @staticmethod
    def write(path, report: dict) -> None:
        """dtm.json: the stage's report, checked to hold what the geolocate stage reads."""
        DtmJson.from_dict(report, path)
        write_json(path, report)
