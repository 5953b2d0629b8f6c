"""The files stages hand each other, each with one reader and one writer.

A stage reads another stage's output only through these records, so the keys a file must hold
are named once, a file from an older version fails with what to rerun, and a value derived from
a file is computed by the stage that owns it and written there (``footprint.json``'s satellite
pixels per zenith pixel), not recomputed by each reader."""

from pathlib import Path

from ..errors import InputError
from ..io import read_json


def read_record(path, stage: str, keys: tuple[str, ...] = ()) -> dict:
    """The JSON a stage wrote, with ``keys`` present, or an InputError saying which stage to rerun."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, f"not found; run the {stage} stage first")
    try:
        values = read_json(path)
    except ValueError as err:
        raise InputError(path, f"not readable JSON ({err}); rerun the {stage} stage") from err
    missing = [k for k in keys if k not in values]
    if missing:
        raise InputError(path, f"has no {', '.join(missing)} (written by an older version?); rerun the {stage} stage")
    return values
