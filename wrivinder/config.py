"""Scene registry and stage settings from the workflow's config dictionary.

Knows nothing of Snakemake: the rules call these with ``config`` and get plain values."""

from dataclasses import fields
from pathlib import Path

from .dtm.settings import DtmSettings, NetworkSettings, TrainSettings
from .errors import InputError
from .geolocate.settings import FineSettings, GeolocateSettings, MergeSettings, VerdictSettings
from .scene import LAYOUT_HELP, SceneLayout
from .sfm.settings import SfmSettings
from .splat.settings import DensifySettings, SplatSettings
from .synthetic.settings import SyntheticSettings
from .zenith.ortho import OrthoSettings
from .zenith.settings import MetricSettings, SegmentationSettings, ZenithSettings


class SceneNotFound(InputError):
    pass


def scene_entry(config: dict, name: str) -> dict:
    return config.get("scenes", {}).get(name, {})


def is_synthetic(config: dict, name: str) -> bool:
    return "synthetic" in scene_entry(config, name)


def synthetic_scene_names(config: dict) -> list[str]:
    return [name for name in config.get("scenes", {}) if is_synthetic(config, name)]


def scene_root(config: dict, name: str, registry_base: Path = Path(".")) -> Path:
    """Where scene ``name`` lives: its registry ``root`` (relative to the repository, which
    ships the registry), else the synthetic output folder or ``scenes_dir/name`` (relative to
    the working directory, like every other workflow path)."""
    entry = scene_entry(config, name)
    if "root" in entry:
        root = Path(entry["root"])
        return root if root.is_absolute() else registry_base / root
    if is_synthetic(config, name):
        return Path(config["synthetic_dir"]) / name
    return Path(config["scenes_dir"]) / name


def require_scene_on_disk(config: dict, name: str, registry_base: Path = Path(".")) -> Path:
    """Fail at once, with where we looked and what must be there, for a scene with no data."""
    root = scene_root(config, name, registry_base)
    if is_synthetic(config, name) or SceneLayout(root).images_dir.is_dir():
        return root
    entry = scene_entry(config, name)
    if entry.get("source") and "root" not in entry:
        known = (f"'{name}' is a registered {entry.get('dataset_type', '')} scene from {entry['source']} "
                 f"(MC-Sat data is not shipped). ")
    elif entry:
        known = f"'{name}' is registered in config.yaml. "
    else:
        known = f"'{name}' is not in the config.yaml scene registry, so it was looked for under scenes_dir. "
    raise SceneNotFound(root, f"scene not found: {known}Expected {root}/images/ with the photos. {LAYOUT_HELP} "
                              f"Put the data there, or point at it with "
                              f"--config scenes_dir=DIR (the scene is then DIR/{name}).")


def _pick(cls, section: dict, **extra):
    names = {f.name for f in fields(cls)}
    return cls(**{k: v for k, v in {**section, **extra}.items() if k in names})


def synthetic_settings(config: dict, name: str) -> dict:
    """The full settings of a synthetic scene (defaults, then the scene's own), as a dict."""
    merged = {**config.get("synthetic_defaults", {}), **scene_entry(config, name)["synthetic"]}
    for key in ("image_size", "arc_radii"):
        if key in merged:
            merged[key] = tuple(merged[key])
    return vars(_pick(SyntheticSettings, merged))


def sfm_settings(config: dict) -> dict:
    return vars(_pick(SfmSettings, config["sfm"], seed=config["seed"]))


def splat_settings(config: dict) -> dict:
    """Plain dict (Snakemake params) of the splat stage's settings, seed included."""
    section = dict(config["splat"])
    densify = vars(_pick(DensifySettings, section.pop("densify", {})))
    return {**vars(_pick(SplatSettings, section, seed=config["seed"])), "densify": densify}


def splat_settings_from(values: dict) -> SplatSettings:
    values = dict(values)
    densify = values.pop("densify", {})
    return _pick(SplatSettings, values, densify=_pick(DensifySettings, densify))


def _without_defaults(values: dict, cls, keys) -> dict:
    """``values`` less those of ``keys`` still at their defaults. The learned backends' keys
    enter a rule's params only when set, so results made before they existed do not rerun."""
    defaults = vars(cls())
    return {k: v for k, v in values.items() if k not in keys or v != defaults[k]}


def zenith_settings(config: dict) -> dict:
    """Plain dict of the zenith stage's settings; ``segmentation`` only when not the default."""
    section = dict(config["zenith"])
    segmentation = vars(_pick(SegmentationSettings, section.pop("segmentation", None) or {}))
    values = vars(_pick(ZenithSettings, section, seed=config["seed"],
                        camera_height_m=config["metric"]["camera_height_m"]))
    values.pop("segmentation")
    if segmentation != vars(SegmentationSettings()):
        values["segmentation"] = segmentation
    return values


def zenith_settings_from(values: dict) -> ZenithSettings:
    values = dict(values)
    segmentation = dict(values.pop("segmentation", None) or {})
    if segmentation.get("ground_classes") is not None:
        segmentation["ground_classes"] = tuple(segmentation["ground_classes"])
    return _pick(ZenithSettings, values, segmentation=_pick(SegmentationSettings, segmentation))


def ortho_settings(config: dict) -> dict:
    return vars(_pick(OrthoSettings, config.get("ortho", {})))


def ortho_settings_from(values: dict) -> OrthoSettings:
    return _pick(OrthoSettings, values)


def segmentation_needs_photos(config: dict) -> bool:
    """The learned ground segmentation runs (backend learned with weights): the zenith rule reads the photos."""
    seg = config.get("zenith", {}).get("segmentation") or {}
    return seg.get("backend") == "learned" and bool(seg.get("weights"))


MONO_DEPTH_KEYS = ("depth_weights", "depth_downscale", "depth_inlier_threshold", "depth_ransac_iterations",
                   "depth_min_pairs", "seed")


def metric_settings(config: dict) -> dict:
    """Plain dict of the metric stage's settings. ``backend: mono_depth`` without
    ``metric.depth_weights`` is an error here, when the workflow is read."""
    section = config["metric"]
    if section.get("backend") == "mono_depth":
        if not section.get("depth_weights"):
            raise ValueError("config metric.backend is mono_depth but metric.depth_weights is not set: give the "
                             "local folder of a metric-depth transformers checkpoint (nothing is downloaded), "
                             "or use backend camera_height")
        return vars(_pick(MetricSettings, section, seed=config["seed"]))
    return _without_defaults(vars(_pick(MetricSettings, section)), MetricSettings, MONO_DEPTH_KEYS)


def mono_depth_enabled(config: dict) -> bool:
    """The metric rule reads the SfM model and photos only for ``backend: mono_depth``."""
    return config.get("metric", {}).get("backend") == "mono_depth"


def scenes_with_data(config: dict, registry_base: Path = Path(".")) -> list[str]:
    """The registry's scenes that a run can use, in registry order: every synthetic scene (a
    rule makes its data) and every other scene whose folder holds images/."""
    names = []
    for name in config.get("scenes", {}):
        try:
            require_scene_on_disk(config, name, registry_base)
        except SceneNotFound:
            continue
        names.append(name)
    return names


def dtm_settings(config: dict) -> dict:
    """Plain dict of the dtm stage's settings (network and training as nested dicts)."""
    section = dict(config["dtm"])
    network = vars(_pick(NetworkSettings, section.pop("network", {})))
    train = vars(_pick(TrainSettings, section.pop("train", {})))
    for key in ("scales", "sources", "scale_check_range"):
        if key in section:
            section[key] = tuple(section[key])
    return {**vars(_pick(DtmSettings, section, seed=config["seed"])), "network": network, "train": train}


def dtm_settings_from(values: dict) -> DtmSettings:
    values = dict(values)
    network, train = values.pop("network", {}), values.pop("train", {})
    return _pick(DtmSettings, values, network=_pick(NetworkSettings, network), train=_pick(TrainSettings, train))


def geolocate_settings(config: dict) -> dict:
    """Plain dict of the geolocate stage's settings (fine alignment as a nested dict), seed included."""
    section = dict(config.get("geolocate", {}))
    fine = vars(_pick(FineSettings, section.pop("fine", {})))
    verdict = vars(_pick(VerdictSettings, section.pop("verdict", {})))
    return {**vars(_pick(GeolocateSettings, section, seed=config["seed"])), "fine": fine, "verdict": verdict}


def merge_settings(config: dict) -> dict:
    """The merge of a scene's geolocated SfM models: geolocate.merge, and the verdict's bar."""
    section = config.get("geolocate", {})
    min_confidence = vars(_pick(VerdictSettings, section.get("verdict", {})))["min_confidence"]
    return vars(_pick(MergeSettings, section.get("merge", {}), min_confidence=min_confidence))


def geolocate_settings_from(values: dict) -> GeolocateSettings:
    values = dict(values)
    return _pick(GeolocateSettings, values, fine=_pick(FineSettings, values.pop("fine", {})),
                 verdict=_pick(VerdictSettings, values.pop("verdict", {})))
