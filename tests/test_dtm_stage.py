import json

import cv2
import numpy as np
import pytest
import rasterio
from dtm_helpers import paste, render_like, textured_tile
from rasterio.transform import from_origin

from wrivinder.dtm.settings import DtmSettings
from wrivinder.dtm.stage import check_gsd, run_dtm
from wrivinder.errors import InputError, StageError
from wrivinder.handoff.footprint_json import FootprintJson
from wrivinder.placement import Placement, placement_error

GSD = 0.3  # UTM metres per pixel: the working resolution, so working = satellite pixels


def _inputs(tmp_path, truth: Placement, zenith_scale: float = 0.5):
    """A GeoTIFF with the render pasted at ``truth``, the render at 2x the tile's resolution,
    and the metric stage's footprint."""
    small = render_like(11, 60, 40)
    zenith = cv2.resize(small, (120, 80), interpolation=cv2.INTER_LINEAR)
    tile = (paste(textured_tile(12, 300), small, Placement(truth.centre_px, truth.rotation_deg, 1.0, (60, 40))) * 255)
    sat = tmp_path / "satellite.tif"
    with rasterio.open(sat, "w", driver="GTiff", width=300, height=300, count=3, dtype="uint8", crs="EPSG:32633",
                       transform=from_origin(500000, 5200000, GSD, GSD)) as ds:
        ds.write(tile.astype(np.uint8).transpose(2, 0, 1))
    png = tmp_path / "zenith.png"
    cv2.imwrite(str(png), cv2.cvtColor(zenith, cv2.COLOR_RGBA2BGRA))
    footprint = tmp_path / "footprint.json"
    _footprint(zenith_scale).write(footprint, {})
    return png, footprint, sat


def _footprint(sat_per_zenith_px, on_tile=True) -> FootprintJson:
    """The metric stage's footprint of the 120 x 80 render: ``sat_per_zenith_px`` tile pixels per render pixel."""
    m = sat_per_zenith_px * GSD
    if not on_tile:
        return FootprintJson(m, (120, 80), 120 * m, 80 * m)
    return FootprintJson(m, (120, 80), 120 * m, 80 * m, 120 * sat_per_zenith_px, 80 * sat_per_zenith_px, (GSD, GSD),
                         sat_per_zenith_px)


def _run(tmp_path, png, footprint, sat, **kw):
    out = tmp_path / "out"
    settings = DtmSettings(rotations=24, scales=(0.9, 1.0, 1.1), **kw)
    report = run_dtm({"splat": png}, footprint, sat, out / "dtm_heatmap.npy", out / "dtm_heatmap.png",
                     out / "dtm.json", settings)
    return out, report


def test_stage_finds_the_render_and_writes_its_files(tmp_path):
    truth = Placement((170.0, 120.0), 105.0, 0.5, (120, 80))
    out, report = _run(tmp_path, *_inputs(tmp_path, truth))
    best = Placement.from_dict(report["best"])
    err = placement_error(best, truth, GSD)
    assert err["centre_error_m"] < 0.5 and err["rotation_error_deg"] < 3 and abs(err["scale_ratio"] - 1) < 0.03
    heat = np.load(out / "dtm_heatmap.npy")
    assert heat.shape == (3, 24, 75, 75) == tuple(report["heatmap"]["shape"])
    s, r, y, x = np.unravel_index(np.argmax(heat), heat.shape)
    assert abs(x * 4 + 2 - 170) <= 4 and abs(y * 4 + 2 - 120) <= 4 and r == 7  # 105 degrees / 15
    assert cv2.imread(str(out / "dtm_heatmap.png")).shape[1] >= 800
    saved = json.loads((out / "dtm.json").read_text())
    assert saved["version"] == 2 and saved["source"] == "splat"
    assert len(saved["peaks"]) == 5 and saved["confidence"]["margin"] > 0
    assert all(p["distance_m"] > 5 for p in saved["peaks"])


def test_prior_region_limits_the_search(tmp_path):
    truth = Placement((170.0, 120.0), 105.0, 0.5, (120, 80))
    png, footprint, sat = _inputs(tmp_path, truth)
    with rasterio.open(sat) as ds:
        x, y = ds.xy(220, 60)  # a prior away from the true place: the best must come from inside it
    from pyproj import Transformer
    lon, lat = Transformer.from_crs("EPSG:32633", "EPSG:4326", always_xy=True).transform(x, y)
    _, report = _run(tmp_path, png, footprint, sat, prior={"lat": lat, "lon": lon, "radius_m": 10.0})
    centre = np.array(report["best"]["centre_px"])
    assert np.hypot(*(centre - [60.5, 220.5])) * GSD <= 10.5
    with pytest.raises(ValueError, match="does not overlap"):
        _run(tmp_path, png, footprint, sat, prior={"lat": lat + 1.0, "lon": lon, "radius_m": 10.0})


def test_bad_inputs_are_named_and_leave_nothing(tmp_path):
    truth = Placement((170.0, 120.0), 105.0, 0.5, (120, 80))
    png, footprint, sat = _inputs(tmp_path, truth)
    _footprint(0.5, on_tile=False).write(footprint, {})
    with pytest.raises(InputError, match="footprint.json.*no satellite size"):
        _run(tmp_path, png, footprint, sat)
    cv2.imwrite(str(png), np.zeros((20, 20, 3), np.uint8))
    with pytest.raises(InputError, match="zenith.png.*RGBA"):
        _run(tmp_path, png, footprint, sat)
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_two_renders_are_both_searched_and_their_agreement_reported(tmp_path):
    truth = Placement((170.0, 120.0), 105.0, 0.5, (120, 80))
    png, footprint, sat = _inputs(tmp_path, truth)
    mirrored = tmp_path / "zenith_ortho.png"  # a render that does not fit the tile where the other does
    cv2.imwrite(str(mirrored), cv2.flip(cv2.imread(str(png), cv2.IMREAD_UNCHANGED), -1)[::-1])
    out = tmp_path / "out"
    report = run_dtm({"splat": png, "ortho": mirrored}, footprint, sat, out / "h.npy", out / "h.png", out / "d.json",
                     DtmSettings(rotations=24, scales=(0.9, 1.0, 1.1)))
    assert set(report["sources"]) == {"splat", "ortho"} and report["source"] == "splat"
    err = placement_error(Placement.from_dict(report["sources"]["splat"]["best"]), truth, GSD)
    assert err["centre_error_m"] < 0.5
    (agree,) = report["agreement"]
    assert agree["distance_m"] > 5 or agree["rotation_deg"] > 10  # the mirrored render lands elsewhere


def test_a_render_larger_than_the_tile_is_refused_naming_the_tile(tmp_path):
    truth = Placement((170.0, 120.0), 105.0, 0.5, (120, 80))
    png, footprint, sat = _inputs(tmp_path, truth)
    _footprint(4.0).write(footprint, {})  # 480 x 320 px on a 300 px tile
    out = tmp_path / "out"
    with pytest.raises(StageError, match="does not cover the scene") as err:
        run_dtm({"splat": png}, footprint, sat, out / "h.npy", out / "h.png", out / "d.json", DtmSettings())
    assert str(sat) in str(err.value)
    assert not out.exists() or not list(out.iterdir())


def test_a_search_too_large_for_memory_is_reduced_with_the_same_answer(tmp_path):
    truth = Placement((170.0, 120.0), 105.0, 0.5, (120, 80))
    inputs = _inputs(tmp_path, truth)
    _, whole = _run(tmp_path / "whole", *inputs)
    _, reduced = _run(tmp_path / "reduced", *inputs, max_score_mb=1)  # 24 x 3 maps of 301^2 floats: 25 MB
    assert reduced["sources"]["splat"].get("reduced_search") and not whole["sources"]["splat"].get("reduced_search")
    for key in ("centre_px", "rotation_deg", "scale"):
        assert np.allclose(reduced["best"][key], whole["best"][key], atol=1e-4)


def test_the_scale_check_coarsens_its_pixel_only_for_a_render_wider_than_its_budget():
    rgba = np.zeros((100, 300, 4), np.uint8)
    rgba[10:60, 20:220, 3] = 255  # 200 x 50 zenith px of ground
    settings = DtmSettings(scale_check_gsd_m=0.6, scale_check_max_px=200)
    assert check_gsd(rgba, 0.25, settings) == 0.6  # 50 m: 83 px at 0.6 m
    assert check_gsd(rgba, 1.5, settings) == pytest.approx(1.5)  # 300 m: 200 px at 1.5 m
