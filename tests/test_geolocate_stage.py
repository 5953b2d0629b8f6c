"""The geolocate stage end to end on hand-made data: a UTM tile, a model frame tied to the
world by a known similarity, a zenith 'render' cut from the tile through it, SfM points and
splats on the ground, and a DTM placement a few pixels and degrees off."""

import cv2
import numpy as np
import pandas as pd
import pytest
import rasterio
from helpers import reconstruction_with_centres
from rasterio.transform import from_origin
from scipy.spatial.transform import Rotation

from wrivinder.errors import InputError
from wrivinder.geodesy import GeoGrid, LocalFrame, geodesic_distance_m, utm_crs
from wrivinder.geolocate.settings import FineSettings, GeolocateSettings
from wrivinder.geolocate.stage import run_geolocate
from wrivinder.handoff.footprint_json import FootprintJson
from wrivinder.handoff.zenith_json import ZenithJson
from wrivinder.io import read_json, write_json
from wrivinder.placement import Placement, fit_similarity_2d
from wrivinder.splat.ply import GaussianCloud, write_ply
from wrivinder.zenith.frame import ZenithFrame

LAT, LON = 47.3769, 8.5417
GSD = 0.5
SIZE = 240
GROUND_ALT = 400.0


def _texture(seed=1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = np.full((SIZE, SIZE, 3), (0.55, 0.53, 0.5), np.float32)
    palette = [(0.35, 0.55, 0.25), (0.6, 0.45, 0.4), (0.75, 0.7, 0.6), (0.3, 0.3, 0.33), (0.45, 0.5, 0.6)]
    for _ in range(35):
        x, y = rng.integers(0, SIZE, 2)
        w, h = rng.integers(8, 50, 2)
        cv2.rectangle(img, (int(x), int(y)), (int(x + w), int(y + h)), palette[rng.integers(len(palette))], -1)
    noise = cv2.GaussianBlur(rng.normal(0, 1, (SIZE, SIZE)).astype(np.float32), (0, 0), 3)
    img *= (1 + 0.15 * noise / noise.std())[..., None]
    return (np.clip(img, 0, 1) * 255).astype(np.uint8)


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    d = tmp_path_factory.mktemp("geolocate")
    rng = np.random.default_rng(0)
    crs = utm_crs(LAT, LON)
    from pyproj import Transformer
    e, n = Transformer.from_crs(4326, crs, always_xy=True).transform(LON, LAT)
    transform = from_origin(e - SIZE * GSD / 2, n + SIZE * GSD / 2, GSD, GSD)
    tile = _texture()
    with rasterio.open(d / "satellite.tif", "w", driver="GTiff", width=SIZE, height=SIZE, count=3, dtype="uint8",
                       crs=crs, transform=transform) as ds:
        ds.write(np.moveaxis(tile, -1, 0))
    grid = GeoGrid(transform, crs, SIZE, SIZE)
    world = LocalFrame(LAT, LON, GROUND_ALT)

    # the truth: local = s R model + t, model up = R^T z
    s, R, t = 1.8, Rotation.random(random_state=5).as_matrix(), np.array([2.0, -3.0, 0.0])
    to_model = lambda local: (np.asarray(local, float) - t) @ R / s  # noqa: E731
    a = np.radians(35.0)
    x_axis = R.T @ [np.cos(a), np.sin(a), 0.0]
    up = R.T @ [0.0, 0.0, 1.0]
    zen = ZenithFrame(np.stack([x_axis, np.cross(up, x_axis), up]), to_model([1.0, 2.0, 0.0]), 0.25 / s, 120, 120)

    def zenith_to_sat(px):
        lat, lon, _ = world.to_wgs84(s * zen.pixel_to_model(px) @ R.T + t)
        return np.column_stack(grid.lonlat_to_pixel(lon, lat))

    # the render: the tile seen through the truth, softened and recoloured, on a covered disc
    cols, rows = np.meshgrid(np.arange(120) + 0.5, np.arange(120) + 0.5)
    sat_px = zenith_to_sat(np.column_stack([cols.ravel(), rows.ravel()]))
    rgb = cv2.remap(tile.astype(np.float32) / 255, (sat_px[:, 0] - 0.5).reshape(120, 120).astype(np.float32),
                    (sat_px[:, 1] - 0.5).reshape(120, 120).astype(np.float32), cv2.INTER_LINEAR)
    rgb = np.clip(cv2.GaussianBlur(rgb, (0, 0), 1.5) * [0.9, 1.05, 0.95], 0, 1)
    alpha = ((cols - 60) ** 2 + (rows - 60) ** 2 < 52 ** 2).astype(np.float32)
    rgba = (np.dstack([rgb, alpha]) * 255).astype(np.uint8)
    cv2.imwrite(str(d / "zenith.png"), cv2.cvtColor(rgba, cv2.COLOR_RGBA2BGRA))

    grid_px = np.column_stack([g.ravel() for g in np.meshgrid(np.linspace(0, 120, 5), np.linspace(0, 120, 5))])
    truth = Placement.from_matrix(fit_similarity_2d(grid_px, zenith_to_sat(grid_px)), (120, 120))
    band = 0.35 * 1.6 / s
    ZenithJson(zen, [1.6 / s] * 8, 1.6 / s, band).write(d / "zenith.json", {})
    FootprintJson(0.25, (120, 120), 30.0, 30.0).write(d / "footprint.json", {"scale": {"metres_per_unit": s}})

    # cameras 1.6 m up on a ring; SfM ground points (and some wall points out of the band); splats on the ground
    ang = np.linspace(0, 2 * np.pi, 9)[:-1]
    cams_local = np.column_stack([1 + 8 * np.cos(ang), 2 + 8 * np.sin(ang), np.full(8, 1.6)])
    centres = {f"IMG_{i:02d}.jpg": to_model(c) for i, c in enumerate(cams_local)}
    ground_px = rng.uniform(15, 105, (300, 2))
    ground = zen.pixel_to_model(np.column_stack([ground_px, rng.normal(0, 0.01, 300) / s]))
    walls = zen.pixel_to_model(np.column_stack([rng.uniform(15, 105, (40, 2)), np.full(40, 3.0 / s)]))
    rec = reconstruction_with_centres(centres, np.vstack([ground, walls]))
    (d / "sparse").mkdir()
    rec.write(str(d / "sparse"))
    splats = zen.pixel_to_model(np.column_stack([rng.uniform(5, 115, (3000, 2)), rng.normal(0, 0.02, 3000) / s]))
    n = len(splats)
    write_ply(d / "splat.ply", GaussianCloud(splats.astype(np.float32), np.zeros((n, 1, 3), np.float32),
                                             np.zeros(n, np.float32), np.full((n, 3), -4.0, np.float32),
                                             np.tile(np.array([1, 0, 0, 0], np.float32), (n, 1))))
    cams_truth = pd.DataFrame({"image": list(centres), **dict(zip(("lat", "lon", "alt"), world.to_wgs84(cams_local)))})
    return d, truth, cams_truth


def _dtm(d, placement, name="dtm.json"):
    write_json(d / name, {"best": {**placement.as_dict(), "score": 0.5}, "peaks": []})
    return d / name


def _run(d, dtm, backend, out):
    out.mkdir(exist_ok=True)
    settings = GeolocateSettings(fine=FineSettings(backend=backend), ground_altitude_m=GROUND_ALT)
    report = run_geolocate(dtm, {"splat": d / "zenith.png"}, d / "zenith.json", d / "footprint.json", d / "sparse",
                           d / "splat.ply", d / "satellite.tif", out / "cameras_model.csv",
                           out / "geolocate.json", settings)
    return report, pd.read_csv(out / "cameras_model.csv")


def _errors(pred, truth):
    m = pred.merge(truth, on="image", suffixes=("", "_gt"))
    assert len(m) == len(truth)
    return geodesic_distance_m(m.lat, m.lon, m.lat_gt, m.lon_gt), (m.alt - m.alt_gt).to_numpy()


def test_exact_placement_gives_the_exact_cameras(scene, tmp_path):
    d, truth, cams = scene
    report, pred = _run(d, _dtm(d, truth), "none", tmp_path)
    horizontal, vertical = _errors(pred, cams)
    assert horizontal.max() < 0.02 and np.abs(vertical).max() < 0.02
    assert report["similarity"]["scale_m_per_unit"] == pytest.approx(1.8, rel=1e-3)
    assert report["similarity"]["up_error_deg"] < 0.1
    assert report["correspondences"]["sfm"] > 200  # the ground points found their splats, the walls did not
    assert report["correspondences"]["sfm"] <= 300


def test_fine_alignment_recovers_the_cameras_from_an_offset_dtm(scene, tmp_path):
    d, truth, cams = scene
    dtm = Placement((truth.centre_px[0] + 2.5, truth.centre_px[1] - 1.5), truth.rotation_deg + 2.5,
                    truth.scale * 1.02, truth.zenith_size)
    _, coarse = _run(d, _dtm(d, dtm), "none", tmp_path / "none")
    report, fine = _run(d, _dtm(d, dtm), "dense", tmp_path / "dense")
    before, _ = _errors(coarse, cams)
    after, vertical = _errors(fine, cams)
    assert before.mean() > 1.0
    assert after.mean() < 0.2 and after.max() < 0.3
    assert np.abs(vertical).max() < 0.1  # alt = 1.6 m above the ground + ground_altitude_m
    fa = report["fine_alignment"]
    assert fa["accepted"] and fa["backend"] == "dense" and fa["score_after"]["score"] > fa["score_before"]["score"]
    saved = read_json(tmp_path / "dense" / "geolocate.json")
    assert saved["version"] == 2 and saved["placement_dtm"]["centre_px"] == pytest.approx(list(dtm.centre_px))
    assert Placement.from_dict(saved["placement"]) != dtm
    assert {"lat0", "lon0", "alt0"} <= set(saved["similarity"]["local_frame"])
    assert saved["correspondences"]["inliers"] > 0.9 * saved["correspondences"]["total"]
    assert saved["residuals"]["inliers"]["median_m"] < 0.1


def test_bad_inputs_name_the_file(scene, tmp_path):
    d, truth, _ = scene
    wrong = Placement(truth.centre_px, truth.rotation_deg, truth.scale, (100, 100))
    with pytest.raises(InputError, match="rerun the dtm stage"):
        _run(d, _dtm(d, wrong, "wrong.json"), "none", tmp_path)
    write_json(d / "empty.json", {"peaks": []})
    with pytest.raises(InputError, match="best"):
        _run(d, d / "empty.json", "none", tmp_path)
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_settings_come_from_config(config):
    from wrivinder.config import workflow_settings
    settings = workflow_settings(config).geolocate
    assert settings.seed == config["seed"] and settings.fine.backend == config["geolocate"]["fine"]["backend"]
    assert settings.ransac_max_error_m == config["geolocate"]["ransac_max_error_m"]
    assert isinstance(settings.fine, FineSettings)
    assert workflow_settings({"seed": 3}).geolocate == GeolocateSettings(seed=3)  # defaults


def test_the_placed_render_lies_on_the_tile_as_a_geotiff(scene, tmp_path):
    """zenith_geo.tif, opened as QGIS would (rasterio): the tile's CRS and pixel grid, an alpha
    band, and its colours on the tile's own pixels: no shift against the tile (the render was
    cut from it through the true placement)."""
    d, truth, _ = scene
    settings = GeolocateSettings(fine=FineSettings(backend="none"), ground_altitude_m=GROUND_ALT)
    report = run_geolocate(_dtm(d, truth), {"splat": d / "zenith.png"}, d / "zenith.json", d / "footprint.json",
                           d / "sparse", d / "splat.ply", d / "satellite.tif", tmp_path / "cameras_model.csv",
                           tmp_path / "geolocate.json", settings, zenith_geo_tif=tmp_path / "zenith_geo.tif")
    with rasterio.open(d / "satellite.tif") as tile, rasterio.open(tmp_path / "zenith_geo.tif") as geo:
        assert geo.crs == tile.crs and geo.res == tile.res and geo.count == 4
        col_off, row_off = ~tile.transform @ (geo.transform.c, geo.transform.f)
        assert col_off == pytest.approx(round(col_off), abs=1e-6) and row_off == pytest.approx(round(row_off), abs=1e-6)
        window = rasterio.windows.Window(round(col_off), round(row_off), geo.width, geo.height)
        under = np.moveaxis(tile.read(window=window), 0, -1).astype(np.float32).mean(2)
        placed = np.moveaxis(geo.read(), 0, -1)
        assert geo.colorinterp[3] == rasterio.enums.ColorInterp.alpha
    covered = placed[..., 3] > 250
    assert covered.sum() > 1500 and report["zenith_geo"]["render"] == "splat"  # the disc: ~2100 tile px
    grey = placed[..., :3].astype(np.float32).mean(2)
    shift, _ = cv2.phaseCorrelate(np.where(covered, grey - grey[covered].mean(), 0).astype(np.float64),
                                  np.where(covered, under - under[covered].mean(), 0).astype(np.float64))
    assert np.hypot(*shift) * GSD < 0.1  # metres between the placed render and the tile under it (0.02 measured)
    assert np.corrcoef(grey[covered], under[covered])[0, 1] > 0.8
