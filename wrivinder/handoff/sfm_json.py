"""sfm.json, written by the sfm stage: how many photos were given and registered, and the models
it found (which are geolocated, which photo pairs link them), for the merge and the metrics."""

from dataclasses import dataclass

from . import read_record


@dataclass(frozen=True)
class SfmJson:
    images_given: int
    images_registered: int  # in the largest model
    models: list[dict]  # model index, images_registered, geolocated
    cross_model_pairs: list[dict]
    models_found: list[int]  # photos in each model the mapper found
    min_model_images: int | None
    ground_posed: frozenset  # photos posed on their neighbours' ground after the mapping
    top_down_posed: frozenset  # ... of them, those posed on top-down views of that ground (sfm/top_down.py)

    @classmethod
    def read(cls, path) -> "SfmJson":
        values = read_record(path, "sfm", ("images_given", "images_registered"))
        registered = int(values["images_registered"])
        leaves = values.get("ground_posed", [])
        models = values.get("models") or [{"model": 0, "images_registered": registered, "geolocated": True}]
        return cls(int(values["images_given"]), registered, models, values.get("cross_model_pairs", []),
                   values.get("models_found", [registered]), values.get("min_model_images"),
                   frozenset(leaf["image"] for leaf in leaves),
                   frozenset(leaf["image"] for leaf in leaves if leaf.get("top_down")))

    def geolocated_models(self) -> list[int]:
        return [m["model"] for m in self.models if m["geolocated"]]
