"""sparse_geo/ and splat_geo.ply, opened as a user would (pycolmap, the PLY reader): the
cameras and splats where the truth puts them in the named local frame."""

import numpy as np
import pycolmap
import pytest
from test_geolocate_stage import GROUND_ALT, _dtm, scene  # noqa: F401  (the fixture)

from wrivinder.errors import InputError
from wrivinder.geodesy import LocalFrame
from wrivinder.geolocate.georeference import run_georeference
from wrivinder.geolocate.settings import FineSettings, GeolocateSettings
from wrivinder.geolocate.stage import run_geolocate
from wrivinder.io import read_json, write_json
from wrivinder.splat.ply import read_ply


def test_model_and_splats_land_in_the_local_metric_frame(scene, tmp_path):  # noqa: F811
    d, truth, cams = scene
    settings = GeolocateSettings(fine=FineSettings(backend="none"), ground_altitude_m=GROUND_ALT)
    run_geolocate(_dtm(d, truth), {"splat": d / "zenith.png"}, d / "zenith.json", d / "footprint.json",
                  d / "sparse", d / "splat.ply", d / "satellite.tif", tmp_path / "cameras_model.csv",
                  tmp_path / "geolocate.json", settings)
    report = run_georeference(d / "sparse", d / "splat.ply", tmp_path / "geolocate.json", tmp_path / "sparse_geo",
                              tmp_path / "splat_geo.ply", tmp_path / "georeferenced.json")
    frame = report["frame"]
    local = LocalFrame(frame["lat0"], frame["lon0"], frame["alt0"])
    assert "+proj=tmerc" in frame["proj"] and read_json(tmp_path / "georeferenced.json")["cameras"] == 8
    rec = pycolmap.Reconstruction(str(tmp_path / "sparse_geo"))
    centres = {rec.image(i).name: rec.image(i).projection_center() for i in rec.reg_image_ids()}
    truth_local = local.from_wgs84(cams.lat, cams.lon, cams.alt)
    for name, expected in zip(cams.image, truth_local):
        np.testing.assert_allclose(centres[name], expected, atol=0.03)  # metres
    splats = read_ply(tmp_path / "splat_geo.ply")
    assert np.abs(splats.means[:, 2]).max() < 0.2  # the splats lie on the ground, z = 0
    assert np.ptp(splats.means[:, 0]) > 20  # metres now, not model units


def test_a_geolocate_json_without_a_similarity_is_named(scene, tmp_path):  # noqa: F811
    d, _, _ = scene
    write_json(tmp_path / "geolocate.json", {"verdict": "placed", "confidence": 1.0})
    with pytest.raises(InputError, match="geolocate.json: no usable model"):
        run_georeference(d / "sparse", d / "splat.ply", tmp_path / "geolocate.json", tmp_path / "s",
                         tmp_path / "p.ply", tmp_path / "g.json")
    assert not (tmp_path / "s").exists() and not (tmp_path / "p.ply").exists()
