"""Peaks refined between the search grid's angles and scales, where a sharp render's match
lies (dtm/peaks.py)."""

import cv2
import numpy as np
from dtm_helpers import paste, textured_tile

from wrivinder.dtm.ncc import ncc_score_maps
from wrivinder.dtm.peaks import find_peaks, refine_between_nodes
from wrivinder.placement import Placement, placement_error

ROTATIONS = np.arange(36) * 10.0


def sharp_render(seed: int, w: int = 60, h: int = 40) -> np.ndarray:
    """A render with pixel-scale detail (like the photos' ground mosaic): its match is lost
    within a few degrees of the true angle."""
    rng = np.random.default_rng(seed)
    rgb = cv2.GaussianBlur(rng.uniform(0, 1, (h, w, 3)).astype(np.float32), (0, 0), 0.8)
    alpha = np.full((h, w), 255, np.uint8)
    return np.dstack([(np.clip(rgb, 0, 1) * 255).astype(np.uint8), alpha])


def test_peaks_are_refined_between_the_grids_angles_and_scales():
    rgba = sharp_render(5)
    truth = Placement((160.0, 150.0), 15.0, 1.05, (60, 40))  # halfway between nodes of angle and of scale
    tile = paste(textured_tile(3), rgba, truth)
    maps = ncc_score_maps(tile, rgba, 1.0, ROTATIONS, [0.9, 1.0, 1.1], "ncc_intensity")
    grid = find_peaks(maps, 1.0, 1.0, (60, 40), 3, 20.0)
    refined = refine_between_nodes(grid, maps, 1.0, 1.0, (60, 40), 3, 20.0)
    err = placement_error(refined[0].placement, truth, 1.0)
    assert err["centre_error_m"] < 1.5 and err["rotation_error_deg"] < 4.0
    assert refined[0].score > grid[0].score + 0.1 and len(refined) == 4
    assert all(np.hypot(*np.subtract(p.placement.centre_px, refined[0].placement.centre_px)) > 20 for p in refined[1:])
    maps.rescore = None  # a matcher that cannot rescore leaves the grid's peaks as they are
    assert refine_between_nodes(grid, maps, 1.0, 1.0, (60, 40), 3, 20.0) is grid
