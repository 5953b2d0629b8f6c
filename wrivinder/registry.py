"""The scene registry (scenes.yaml): which scenes there are, what they are, where their data lives.

A file of its own, apart from the stage settings: adding a scene changes no parameter, and a
user's registry (``scenes_file``) does not have to copy ours. The paper's Table 2 figures for
its MC-Sat scenes are a reference file beside it (``paper_figures``)."""

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .errors import InputError
from .scene import LAYOUT_HELP, SceneLayout
from .synthetic.settings import SyntheticSettings
from .typed_settings import build


class SceneNotFound(InputError):
    pass


def read_yaml_mapping(path: Path) -> dict:
    """A YAML file holding a mapping (empty file: empty mapping), or an InputError naming it."""
    try:
        values = yaml.safe_load(Path(path).read_text()) or {}
    except (OSError, yaml.YAMLError) as err:
        raise InputError(path, f"cannot read it: {err}") from None
    if not isinstance(values, dict):
        raise InputError(path, "expected a mapping of scene names")
    return values


@dataclass(frozen=True)
class SceneRegistry:
    entries: dict  # scene name -> its scenes.yaml entry
    scenes_dir: Path  # a scene not in the registry is looked for at scenes_dir/name
    synthetic_dir: Path  # where the synthetic_scene rule writes the registry's synthetic scenes
    base: Path = Path(".")  # entries' ``root`` paths are relative to this (the repository, which ships them)
    paper: dict = field(default_factory=dict)  # scene name -> the paper's Table 2 figures

    @classmethod
    def from_config(cls, config: dict, base: Path = Path(".")) -> "SceneRegistry":
        """The registry that ``config``'s ``scenes_file`` names and the figures its
        ``paper_figures`` holds (both relative to ``base`` unless absolute)."""
        def at(key):
            path = Path(config[key])
            return path if path.is_absolute() else base / path
        return cls(read_yaml_mapping(at("scenes_file")), Path(config["scenes_dir"]), Path(config["synthetic_dir"]),
                   base, read_yaml_mapping(at("paper_figures")))

    def entry(self, name: str) -> dict:
        return self.entries.get(name, {})

    def table_entry(self, name: str) -> dict:
        """What the results table shows of a scene: its entry, and the paper's figures where it has them."""
        return {**self.entry(name), "paper": self.paper.get(name)}

    def is_synthetic(self, name: str) -> bool:
        return "synthetic" in self.entry(name)

    def synthetic_names(self) -> list[str]:
        return [name for name in self.entries if self.is_synthetic(name)]

    def synthetic_settings(self, name: str) -> SyntheticSettings:
        return build(SyntheticSettings, self.entry(name)["synthetic"], f"{name}.synthetic")

    def root(self, name: str) -> Path:
        """Where scene ``name`` lives: its entry's ``root`` (relative to ``base``), else the
        synthetic output folder or ``scenes_dir/name`` (relative to the working directory, like
        every other workflow path)."""
        entry = self.entry(name)
        if "root" in entry:
            root = Path(entry["root"])
            return root if root.is_absolute() else self.base / root
        return (self.synthetic_dir if self.is_synthetic(name) else self.scenes_dir) / name

    def require_on_disk(self, name: str) -> Path:
        """Fail at once, with where we looked and what must be there, for a scene with no data."""
        root = self.root(name)
        if self.is_synthetic(name) or SceneLayout(root).images_dir.is_dir():
            return root
        entry = self.entry(name)
        if entry.get("source") and "root" not in entry:
            known = (f"'{name}' is a registered {entry.get('dataset_type', '')} scene from {entry['source']} "
                     f"(MC-Sat data is not shipped). ")
        elif entry:
            known = f"'{name}' is registered in the scene registry. "
        else:
            known = f"'{name}' is not in the scene registry (scenes.yaml), so it was looked for under scenes_dir. "
        raise SceneNotFound(root, f"scene not found: {known}Expected {root}/images/ with the photos. {LAYOUT_HELP} "
                                  f"Put the data there, or point at it with "
                                  f"--config scenes_dir=DIR (the scene is then DIR/{name}).")

    def with_data(self) -> list[str]:
        """The scenes a run can use, in registry order: every synthetic scene (a rule makes its
        data) and every other scene whose folder holds images/."""
        names = []
        for name in self.entries:
            try:
                self.require_on_disk(name)
            except SceneNotFound:
                continue
            names.append(name)
        return names
