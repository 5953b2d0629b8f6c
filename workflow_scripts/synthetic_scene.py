"""Rule synthetic_scene: settings -> a scene folder in the scene layout."""
from pathlib import Path

from wrivinder.logs import logging_to
from wrivinder.synthetic.make_scene import make_scene
from wrivinder.synthetic.settings import SyntheticSettings

with logging_to(snakemake.log[0]):
    make_scene(SyntheticSettings(**snakemake.params.settings), Path(snakemake.output.satellite).parent)
