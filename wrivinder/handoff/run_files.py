"""Where a run keeps each stage's files: ``results/{scene}`` (or a model's ``results/{scene}/models/<k>``).

The rules, the stages' tests and the benchmarks name a run's files through this one list."""

from dataclasses import dataclass

RESULTS_DIR = "results"  # relative to the working directory, like every workflow path


@dataclass(frozen=True)
class RunFiles:
    root: str  # the run folder; a Snakemake pattern such as "results/{scene}" works as well

    def _at(self, name: str) -> str:
        return f"{self.root}/{name}"

    scene_json = property(lambda self: self._at("scene.json"))
    sparse = property(lambda self: self._at("sparse"))
    submodels = property(lambda self: self._at("submodels"))
    sfm_json = property(lambda self: self._at("sfm.json"))
    splat_ply = property(lambda self: self._at("splat.ply"))
    splat_json = property(lambda self: self._at("splat.json"))
    zenith_png = property(lambda self: self._at("zenith.png"))
    zenith_points_png = property(lambda self: self._at("zenith_points.png"))
    zenith_json = property(lambda self: self._at("zenith.json"))
    ortho_png = property(lambda self: self._at("zenith_ortho.png"))
    ortho_json = property(lambda self: self._at("zenith_ortho.json"))
    footprint_json = property(lambda self: self._at("footprint.json"))
    dtm_heatmap_npy = property(lambda self: self._at("dtm_heatmap.npy"))
    dtm_heatmap_png = property(lambda self: self._at("dtm_heatmap.png"))
    dtm_json = property(lambda self: self._at("dtm.json"))
    cameras_model_csv = property(lambda self: self._at("cameras_model.csv"))
    geolocate_json = property(lambda self: self._at("geolocate.json"))
    zenith_geo_tif = property(lambda self: self._at("zenith_geo.tif"))
    sparse_geo = property(lambda self: self._at("sparse_geo"))
    splat_geo_ply = property(lambda self: self._at("splat_geo.ply"))
    georeferenced_json = property(lambda self: self._at("georeferenced.json"))
    cameras_gps_csv = property(lambda self: self._at("cameras_gps.csv"))
    cameras_geojson = property(lambda self: self._at("cameras.geojson"))
    models_json = property(lambda self: self._at("models.json"))
    metrics_json = property(lambda self: self._at("metrics.json"))
    overlay_png = property(lambda self: self._at("overlay.png"))

    benchmarks_dir = property(lambda self: self._at("benchmarks"))

    def log(self, stage: str) -> str:
        return self._at(f"logs/{stage}.log")

    def benchmark(self, stage: str) -> str:
        return self._at(f"benchmarks/{stage}.tsv")

    def renders(self) -> dict:
        """The zenith renders by source name, as the dtm and geolocate stages take them."""
        return {"splat": self.zenith_png, "ortho": self.ortho_png}

    def model(self, k: int) -> "RunFiles":
        """The run folder of the scene's SfM model ``k`` beside the largest."""
        return RunFiles(self._at(f"models/{k}"))


def run_files(scene: str) -> RunFiles:
    """The files of scene ``scene``'s run (``scene`` may be a pattern, "{scene}")."""
    return RunFiles(f"{RESULTS_DIR}/{scene}")
