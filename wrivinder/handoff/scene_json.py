"""scene.json, written by the scene check: what the scene says of itself that later stages use
(the cameras' height above the ground, from scene.yaml or the photos' XMP)."""

from pathlib import Path

from . import read_record


def camera_height(path) -> tuple[float, str] | None:
    """(metres, where it comes from) when the scene gives the camera height; None when it does
    not, or when there is no scene.json (a stage run on its own)."""
    if not path or not Path(path).is_file():
        return None
    said = read_record(path, "scene check").get("camera_height")
    return (float(said["camera_height_m"]), said["source"]) if said else None
