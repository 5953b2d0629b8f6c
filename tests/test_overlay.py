"""overlay.png: predicted cameras are drawn red where they are, true ones green, the placed
render's outline cyan; it works without ground truth and is written atomically."""

import cv2
import numpy as np
import pandas as pd
import pytest
import rasterio
from pyproj import Transformer
from rasterio.transform import Affine

from wrivinder.geodesy import WGS84, GeoGrid, LocalFrame, utm_crs
from wrivinder.io import write_json
from wrivinder.overlay import crop_box, draw_overlay, run_overlay
from wrivinder.placement import Placement
from wrivinder.satellite import Satellite

LAT0, LON0 = 47.3769, 8.5417
GSD, SIZE = 0.5, 200


def _grid() -> GeoGrid:
    crs = utm_crs(LAT0, LON0)
    x, y = Transformer.from_crs(WGS84, crs, always_xy=True).transform(LON0, LAT0)
    return GeoGrid(Affine(GSD, 0, x - SIZE * GSD / 2, 0, -GSD, y + SIZE * GSD / 2), crs, SIZE, SIZE)


def _satellite(path="sat.tif") -> Satellite:
    rgb = np.random.default_rng(0).integers(90, 150, (SIZE, SIZE, 3), dtype=np.uint8)
    return Satellite(rgb, _grid(), path)


def _cameras(east_shift=0.0, n=10) -> pd.DataFrame:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    xyz = np.column_stack([15 * np.cos(t) + east_shift, 15 * np.sin(t), np.zeros(n)])
    lat, lon, alt = LocalFrame(LAT0, LON0, 400.0).to_wgs84(xyz)
    return pd.DataFrame({"image": [f"im{i}.png" for i in range(n)], "lat": lat, "lon": lon, "alt": alt})


def _image_px(sat, table, info):
    col, row = sat.grid.lonlat_to_pixel(table["lon"].to_numpy(), table["lat"].to_numpy())
    x0, y0 = info["crop_box_px"][:2]
    f = info["upscale"]
    return np.round((col - x0) * f - 0.5).astype(int), np.round((row - y0) * f - 0.5).astype(int)


def _is(img, cols, rows, channel_hi, channels_lo):
    px = img[rows, cols].astype(int)
    return (px[:, channel_hi] > 170) & (px[:, channels_lo] < 100).all(axis=1)


PLACEMENT = Placement(centre_px=(100.0, 100.0), rotation_deg=20.0, scale=1.0, zenith_size=(70, 70))


def test_cameras_and_outline_are_drawn_where_they_are():
    sat, truth, pred = _satellite(), _cameras(), _cameras(east_shift=4.0)
    img, info = draw_overlay(sat, pred, truth, PLACEMENT.outline(), title="test")
    assert img.dtype == np.uint8 and img.ndim == 3 and max(img.shape[:2]) >= 900  # upscaled small crop
    cols, rows = _image_px(sat, pred, info)
    assert _is(img, cols, rows, 2, [0, 1]).all()  # BGR: red
    cols, rows = _image_px(sat, truth, info)
    assert _is(img, cols, rows, 1, [0, 2]).all()  # green
    cyan = (img[..., 0] > 200) & (img[..., 1] > 200) & (img[..., 2] < 80)
    assert cyan.sum() > 200
    assert info["pairs"] == 10 and info["mean_error_m"] == pytest.approx(4.0, abs=0.01)
    # the crop holds every camera and the outline, inside the tile plus margin
    x0, y0, x1, y1 = info["crop_box_px"]
    corners = PLACEMENT.outline()
    assert x0 <= corners[:, 0].min() and x1 >= corners[:, 0].max() and y0 <= corners[:, 1].min()


def test_predictions_only_without_ground_truth():
    sat, pred = _satellite(), _cameras()
    img, info = draw_overlay(sat, pred, None, None)
    cols, rows = _image_px(sat, pred, info)
    assert _is(img, cols, rows, 2, [0, 1]).all()
    green = (img[..., 1] > 170) & (img[..., 0] < 100) & (img[..., 2] < 100)
    assert green.sum() == 0 and info["pairs"] == 0


def test_crop_box_margin_and_off_tile_limit():
    assert crop_box(np.zeros((0, 2)), (200, 100)) == (0, 0, 200, 100)
    x0, y0, x1, y1 = crop_box(np.array([[50.0, 50.0], [70.0, 60.0]]), (200, 100))
    assert (x0, y0, x1, y1) == (38, 38, 82, 72)  # 12 px minimum margin
    assert crop_box(np.array([[-1e6, 50.0], [1e6, 60.0]]), (200, 100))[::2] == (-50, 250)


def test_run_overlay_writes_the_png_from_the_stage_files(tmp_path):
    grid = _grid()
    sat_path = tmp_path / "scene" / "satellite.tif"
    (tmp_path / "scene" / "images").mkdir(parents=True)
    truth, pred = _cameras(), _cameras(east_shift=-3.0)
    for name in truth["image"]:
        cv2.imwrite(str(tmp_path / "scene" / "images" / name), np.zeros((20, 20, 3), np.uint8))
    truth.to_csv(tmp_path / "scene" / "cameras_gt.csv", index=False)
    rgb = _satellite().rgb
    with rasterio.open(sat_path, "w", driver="GTiff", width=SIZE, height=SIZE, count=3, dtype="uint8",
                       crs=grid.crs, transform=grid.transform) as ds:
        ds.write(np.moveaxis(rgb, -1, 0))
    pred.to_csv(tmp_path / "cameras_gps.csv", index=False)
    write_json(tmp_path / "geolocate.json", {"placement": PLACEMENT.as_dict(), "verdict": "placed", "confidence": 1.0})
    out = tmp_path / "res" / "overlay.png"
    info = run_overlay(sat_path, tmp_path / "cameras_gps.csv", out, geolocate_json=tmp_path / "geolocate.json",
                       scene_root=tmp_path / "scene", ground_truth_csv=tmp_path / "scene" / "cameras_gt.csv",
                       title="scene")
    img = cv2.imread(str(out))
    assert img is not None and img.shape[:2] == tuple(info["size"][::-1])
    assert info["pairs"] == 10 and info["mean_error_m"] == pytest.approx(3.0, abs=0.01)
    assert [p.name for p in out.parent.iterdir()] == ["overlay.png"]  # no temporary left behind
