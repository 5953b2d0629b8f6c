"""Photos stored sideways with an EXIF orientation, with and without turning them upright
before SfM (issue 15).

    .venv/bin/python -m benchmarks.exif_orientation

Renders the 12-photo test scene (synth_tiny), stores every third photo as a phone stores a
portrait shot (pixels turned 90 degrees, EXIF Orientation 6), and runs SfM twice: as the
pipeline does (upright copies for COLMAP) and as before session 8 (the photos given to
COLMAP as stored, their stored size for the camera prior).
Records the registered photos, camera groups, World2Model, and whether the SfM cameras
match the photos as every later stage reads them (OpenCV applies the tag). Appends to
benchmarks/results/exif_orientation.jsonl.
"""

import contextlib
import dataclasses
import datetime
import json
import tempfile
from pathlib import Path
from unittest import mock

import cv2
import numpy as np
import pandas as pd
import pycolmap
from PIL import Image

from benchmarks.common import append_record, machine, registry
from wrivinder.exif import (
    TAG_ORIENTATION,
    TRANSPOSED_ORIENTATIONS,
    read_orientation,
    read_photo_info,
)
from wrivinder.handoff.run_files import RunFiles
from wrivinder.sfm import features as sfm_features
from wrivinder.sfm import reconstruct as sfm_reconstruct
from wrivinder.sfm.settings import SfmSettings
from wrivinder.synthetic.make_scene import make_scene
from wrivinder.world2model import camera_centres, world2model


def store_sideways(path: Path) -> None:
    with Image.open(path) as im:
        exif, pixels = im.getexif(), np.asarray(im.convert("RGB"))
        exif.get_ifd(0x8769)
    exif[TAG_ORIENTATION] = 6
    Image.fromarray(np.ascontiguousarray(np.rot90(pixels, 1))).save(path, quality=95, exif=exif)


def stored_size_info(path):
    """read_photo_info as it was: the size of the stored pixels, the orientation ignored."""
    info = read_photo_info(path)
    if read_orientation(path) in TRANSPOSED_ORIENTATIONS:
        return dataclasses.replace(info, width=info.height, height=info.width)
    return info


def run(images: Path, out: Path, truth: pd.DataFrame, turn_upright: bool) -> dict:
    settings = SfmSettings(threads=1)
    files = RunFiles(str(out))  # the sfm stage's outputs, as in a run folder
    with contextlib.ExitStack() as stack:
        if not turn_upright:
            stack.enter_context(mock.patch.object(sfm_reconstruct, "upright_folder",
                                                  lambda d, names, work: (Path(d), [])))
            stack.enter_context(mock.patch.object(sfm_features, "read_photo_info", stored_size_info))
        report = sfm_reconstruct.run_sfm(images, files.sparse, files.sfm_json, settings)
    rec = pycolmap.Reconstruction(files.sparse)
    sizes_agree = sum((rec.cameras[rec.image(i).camera_id].width, rec.cameras[rec.image(i).camera_id].height)
                      == cv2.imread(str(images / rec.image(i).name)).shape[1::-1] for i in rec.reg_image_ids())
    fit = world2model(camera_centres(rec), truth, len(truth), max_error_m=1.0)
    return {"registered": report["images_registered"], "camera_groups": len(report["cameras"]),
            "world2model_p67_m": round(fit.p67_m, 4), "cameras_matching_the_photos_as_read": int(sizes_agree)}


def main():
    with tempfile.TemporaryDirectory() as tmp:
        scene = Path(tmp) / "synth_tiny"
        make_scene(registry().synthetic_settings("synth_tiny"), scene)
        truth = pd.read_csv(scene / "cameras_gt.csv")
        upright = run(scene / "images", Path(tmp) / "upright0", truth, True)
        names = sorted(p.name for p in (scene / "images").iterdir())
        for name in names[::3]:
            store_sideways(scene / "images" / name)
        record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "machine": machine(),
                  "scene": "synth_tiny", "photos": len(names), "stored_sideways": len(names[::3]),
                  "all_upright": upright,
                  "sideways_turned_upright": run(scene / "images", Path(tmp) / "turned", truth, True),
                  "sideways_as_stored": run(scene / "images", Path(tmp) / "stored", truth, False)}
    append_record("exif_orientation.jsonl", record)
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
