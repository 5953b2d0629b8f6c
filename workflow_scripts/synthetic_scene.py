"""Rule synthetic_scene: settings -> a scene folder in the scene layout."""
from pathlib import Path

from wrivinder.logs import logging_to
from wrivinder.synthetic.make_scene import make_scene
from wrivinder.synthetic.settings import SyntheticSettings
from wrivinder.typed_settings import build

with logging_to(snakemake.log[0]):
    make_scene(build(SyntheticSettings, snakemake.params.settings, "synthetic"),
               Path(snakemake.output.satellite).parent)
