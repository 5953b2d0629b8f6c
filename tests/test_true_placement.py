import numpy as np
import pandas as pd
from pyproj import Transformer
from rasterio.transform import from_origin

from wrivinder.geodesy import GeoGrid, LocalFrame, utm_crs
from wrivinder.placement import wrap_degrees
from wrivinder.true_placement import true_placement
from wrivinder.zenith.frame import ZenithFrame


def test_true_placement_follows_the_model_to_world_similarity():
    """A made-up model whose frame is the world's turned 30 degrees (counter-clockwise seen
    from above), scaled x2: the placement must map zenith pixels where the chain says."""
    lat0, lon0 = 47.37, 8.54
    world = LocalFrame(lat0, lon0, 400.0)
    t = np.radians(30)
    R = np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])
    model_to_local = lambda p: 2.0 * np.asarray(p) @ R.T + [5.0, -3.0, 0.0]  # noqa: E731
    rng = np.random.default_rng(0)
    model_cams = np.c_[rng.uniform(-10, 10, (12, 2)), np.full(12, 0.8)]
    lat, lon, alt = world.to_wgs84(model_to_local(model_cams))
    names = [f"img{i}.jpg" for i in range(12)]
    gt = pd.DataFrame({"image": names, "lat": lat, "lon": lon, "alt": alt})
    crs = utm_crs(lat0, lon0)
    x0, y0 = Transformer.from_crs("EPSG:4326", crs, always_xy=True).transform(lon0, lat0)
    grid = GeoGrid(from_origin(x0 - 100, y0 + 100, 0.5, 0.5), crs, 400, 400)
    frame = ZenithFrame(np.eye(3), np.zeros(3), 0.1, 200, 100)
    placement = true_placement(frame, dict(zip(names, model_cams)), gt, grid)
    pix = rng.uniform(0, 100, (20, 2))
    lat_p, lon_p, _ = world.to_wgs84(model_to_local(frame.pixel_to_model(pix)))
    col, row = grid.lonlat_to_pixel(lon_p, lat_p)
    np.testing.assert_allclose(placement.zenith_to_satellite(pix), np.c_[col, row], atol=0.02)
    assert abs(placement.scale - 0.1 * 2.0 / 0.5) < 1e-3
    # the world's +x turned 30 degrees towards north = counter-clockwise on the north-up tile
    assert abs(wrap_degrees(placement.rotation_deg + 30.0)) < 1.0
