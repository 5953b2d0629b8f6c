"""Is the footprint's scale right? A check from the tile itself.

The placement search looks only in a band of scales around the metric stage's footprint
(x0.8-1.2). A wrong camera height moves the true placement out of that band, and the band's
best is then a match to the wrong place that both renders can agree on, since they share the
model's scale (V2 with 1.1 m given for 1.65 m: 147 m off, yet clear). A coarse search over a
wide range of scales sees the true match where the band cannot: its best lies outside the
band and stands clearly above the band's own best. That is the evidence a verdict needs,
and it costs a fraction of the search (coarser pixels).

Scores of different scales are compared as the best's z-score over all that scale's
placements (every rotation and centre): a smaller render matches noise better, so its raw
best rises by chance (V1, a weak scene: x0.55 beat the band by 12 % raw, but not in z)."""

import numpy as np

from .images import fill_off_ground, ground_extent, resample_tile
from .ncc import NccSearch, TooLittleGround, channel_weights

SAMPLE_EVERY = 7  # every 7th placement of a map enters the z-score's median and spread
MIN_TEMPLATE_PX = 100  # a scale whose render covers fewer working pixels of ground is not searched


def wide_scales(lo: float, hi: float, steps: int) -> np.ndarray:
    """``steps`` factors spaced evenly in log scale from ``lo`` to ``hi``."""
    return np.exp(np.linspace(np.log(lo), np.log(hi), steps))


def _searchable(extent, base_scale: float, tile_shape) -> bool:
    """Whether the render's ground (its :func:`~.images.ground_extent`), at this working
    scale, is no larger than the tile and covers at least ``MIN_TEMPLATE_PX`` working pixels."""
    width, height, pixels = extent
    return (width * base_scale <= tile_shape[1] and height * base_scale <= tile_shape[0]
            and pixels * base_scale ** 2 >= MIN_TEMPLATE_PX)


def scale_profile(sat_rgb, sat_valid, rgba, sat_per_zen: float, sat_gsd_m: float, factors, rotations_deg,
                  work_gsd_m: float, backend: str, progress=None) -> list[dict]:
    """The best placement (satellite pixels) at each scale factor, over rotations and centres,
    of a coarse NCC search; factors whose render would be larger than the tile, or too small
    to match at this resolution (at any turn), are left out."""
    work_per_sat = sat_gsd_m / work_gsd_m
    tile = resample_tile(sat_rgb, work_per_sat)
    valid = np.ones(sat_rgb.shape[:2], bool) if sat_valid is None else sat_valid
    tile_valid = resample_tile(valid.astype(np.uint8) * 255, work_per_sat) > 0.5
    tile = fill_off_ground(tile, tile_valid)
    base = sat_per_zen * work_per_sat
    extent = ground_extent(rgba)
    usable = [float(f) for f in factors if _searchable(extent, base * f, tile.shape[:2])]
    if not usable:
        return []
    search = NccSearch(tile, rgba, base, rotations_deg, usable, channel_weights(backend, rgba), tile_valid)
    profile = []
    for si, factor in enumerate(usable):
        best, where, sample = -np.inf, None, []
        for ri, rotation in enumerate(search.rotations_deg):
            if progress is not None:
                progress.update(1)
            try:
                score = search.score_map(si, ri)
            except TooLittleGround:  # a thin render, at this turn and scale, erodes to too little
                continue
            sample.append(score[score > -1][::SAMPLE_EVERY])  # -1: placements off the tile's ground
            i = int(np.argmax(score))
            if score.flat[i] > best:
                y, x = np.unravel_index(i, score.shape)
                best, where = float(score.flat[i]), (x / work_per_sat, y / work_per_sat, float(rotation))
        if where is None:
            continue
        sample = np.concatenate(sample)
        spread = float(sample.std()) if sample.size > 1 else 0.0
        z = (best - float(np.median(sample))) / spread if spread > 0 else 0.0
        profile.append({"scale_factor": factor, "score": best, "z": z, "centre_px": [where[0], where[1]],
                        "rotation_deg": where[2], "scale": sat_per_zen * factor,
                        "zenith_size": [int(rgba.shape[1]), int(rgba.shape[0])]})
    return profile


def judge_profile(profile: list[dict], band, sat_gsd_m: float) -> dict:
    """The profile's best (in z) outside the searched band of scales against the best within
    it: ``outside_to_band`` (their z ratio) well above 1 means the tile prefers another scale."""
    lo, hi = min(band) - 1e-6, max(band) + 1e-6
    inside = [p for p in profile if lo <= p["scale_factor"] <= hi]
    outside = [p for p in profile if not lo <= p["scale_factor"] <= hi]
    if not inside or not outside:
        return {"checked": False, "profile": profile}
    best_in, best_out = max(inside, key=lambda p: p["z"]), max(outside, key=lambda p: p["z"])
    ratio = best_out["z"] / best_in["z"] if best_in["z"] > 0 else float("inf")
    apart = float(np.hypot(*np.subtract(best_out["centre_px"], best_in["centre_px"]))) * sat_gsd_m
    return {"checked": True, "band_best": best_in, "outside_best": best_out, "outside_to_band": ratio,
            "apart_m": apart, "profile": profile}
