"""The true placement of a zenith render on its satellite tile, for scenes with ground truth.

SfM camera centres are fitted to the true camera positions (World2Model's similarity);
zenith pixels then go model -> metric frame -> WGS84 -> satellite pixels, and a 2D
similarity over a grid of them is the placement the matcher should find."""

import numpy as np
import pandas as pd

from .geodesy import GeoGrid
from .placement import Placement, fit_similarity_2d
from .world2model import world2model
from .world2model_settings import World2ModelSettings
from .zenith.frame import ZenithFrame


def zenith_to_satellite_true(pixels, frame: ZenithFrame, model_centres: dict, ground_truth: pd.DataFrame,
                             grid: GeoGrid,
                             max_error_m: float = World2ModelSettings().ransac_max_error_m) -> np.ndarray:
    """(N, 2) zenith pixels on the ground plane -> (N, 2) their true satellite pixels."""
    fit = world2model(model_centres, ground_truth, len(model_centres), max_error_m)
    local = fit.similarity.apply(frame.pixel_to_model(np.asarray(pixels, float)))
    lat, lon, _ = fit.frame.to_wgs84(local)
    col, row = grid.lonlat_to_pixel(lon, lat)
    return np.column_stack([col, row])


def true_placement(frame: ZenithFrame, model_centres: dict, ground_truth: pd.DataFrame, grid: GeoGrid,
                   max_error_m: float = World2ModelSettings().ransac_max_error_m) -> Placement:
    """The similarity zenith -> satellite pixels that the ground truth implies."""
    u, v = np.meshgrid(np.linspace(0, frame.width, 5), np.linspace(0, frame.height, 5))
    zenith_px = np.column_stack([u.ravel(), v.ravel()])
    sat_px = zenith_to_satellite_true(zenith_px, frame, model_centres, ground_truth, grid, max_error_m)
    return Placement.from_matrix(fit_similarity_2d(zenith_px, sat_px), (frame.width, frame.height))
