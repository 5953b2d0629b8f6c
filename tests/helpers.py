"""Small builders shared by several test files."""

import numpy as np
import pycolmap


def reconstruction_with_centres(centres: dict, points=()) -> pycolmap.Reconstruction:
    """A model with one registered image per name, its camera centre where given (identity
    rotation), and bare 3-D points without tracks."""
    rec = pycolmap.Reconstruction()
    cam = pycolmap.Camera.create_from_model_name(1, "SIMPLE_PINHOLE", 100.0, 64, 48)
    rec.add_camera(cam)
    rig = pycolmap.Rig(rig_id=1)
    rig.add_ref_sensor(cam.sensor_id)
    rec.add_rig(rig)
    for i, (name, c) in enumerate(centres.items(), start=1):
        frame = pycolmap.Frame()
        frame.frame_id, frame.rig_id = i, 1
        frame.rig_from_world = pycolmap.Rigid3d(pycolmap.Rotation3d(), -np.asarray(c, float))  # centre = c
        image = pycolmap.Image(name=name, camera_id=1, image_id=i, frame_id=i)
        frame.add_data_id(image.data_id)
        rec.add_frame(frame)
        rec.add_image(image)
        rec.register_frame(i)
    for p in points:
        rec.add_point3D(np.asarray(p, float), pycolmap.Track(), np.array([128, 128, 128], np.uint8))
    return rec


def planned_jobs(dry_run_output: str) -> dict:
    """The 'Job stats' table of a Snakemake dry run: rule -> count."""
    lines = dry_run_output.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split() == ["job", "count"]) + 2
    jobs = {}
    for line in lines[start:]:
        name, count = line.split()
        if name == "total":
            return jobs
        jobs[name] = int(count)
    return jobs
