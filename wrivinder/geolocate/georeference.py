"""The SfM model and the splats moved out of SfM's arbitrary frame into the local metric
frame the geolocation found (x east, y north, z up, metres; a transverse Mercator at the
placed render's centre, named in ``georeferenced.json`` by its PROJ string), so COLMAP,
OpenDroneMap or a 3DGS viewer can use them beside the tile."""

import pycolmap

from ..handoff.geolocate_json import GeolocateJson
from ..io import atomic_dir, atomic_path, write_json
from ..splat.ply import read_ply, write_ply
from ..splat.transform import transform_cloud


def run_georeference(sparse_dir, splat_ply, geolocate_json, sparse_out, ply_out, report_out) -> dict:
    geolocated = GeolocateJson.read(geolocate_json)
    scale, rotation, translation, frame = geolocated.model_to_local()
    rec = pycolmap.Reconstruction(str(sparse_dir))
    rec.transform(pycolmap.Sim3d(scale, pycolmap.Rotation3d(rotation), translation))
    with atomic_dir(sparse_out) as tmp:
        rec.write(str(tmp))
    cloud = transform_cloud(read_ply(splat_ply), scale, rotation, translation)
    with atomic_path(ply_out) as tmp:
        write_ply(tmp, cloud)
    report = {"version": 1, "frame": {"lat0": frame.lat0, "lon0": frame.lon0, "alt0": frame.alt0,
                                      "proj": frame.crs.to_proj4(),
                                      "axes": "x east, y north, z up (m); z = 0 on the ground plane"},
              "applied": {"scale_m_per_unit": scale, "rotation": rotation, "translation_m": translation,
                          "maps": "local = scale * rotation @ model + translation"},
              "verdict": geolocated.verdict,
              "cameras": rec.num_reg_images(), "points": rec.num_points3D(), "gaussians": len(cloud)}
    write_json(report_out, report)
    return report
