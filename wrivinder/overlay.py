"""overlay.png: the satellite tile around the scene with the true cameras (green), the
predicted cameras (red), a line from each true camera to its prediction (yellow), the placed
zenith render's outline (cyan), a legend and a scale bar.

Satellite pixel coordinates are continuous raster coordinates ((0, 0) = top-left corner of
the top-left pixel, see ``wrivinder.placement``); array index i covers [i, i + 1)."""

import logging
import math
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from .evaluation import load_predictions, load_scene_ground_truth
from .geodesy import geodesic_distance_m
from .handoff.geolocate_json import GeolocateJson
from .io import atomic_path
from .satellite import Satellite, load_satellite

log = logging.getLogger(__name__)

# BGR
GREEN = (40, 200, 40)
RED = (30, 30, 255)
YELLOW = (0, 230, 255)
CYAN = (255, 255, 0)
WHITE = (255, 255, 255)
BLACK = (0, 0, 0)
OFF_TILE = (70, 70, 70)
SHIFT = 4  # cv2 drawing with 1/16-pixel precision


def _to_px(satellite: Satellite, table: pd.DataFrame | None) -> np.ndarray:
    if table is None or table.empty:
        return np.zeros((0, 2))
    col, row = satellite.grid.lonlat_to_pixel(table["lon"].to_numpy(), table["lat"].to_numpy())
    return np.column_stack([col, row])


def crop_box(points: np.ndarray, tile_size: tuple[int, int], margin_frac: float = 0.15, min_margin_px: float = 12,
             max_beyond_frac: float = 0.25) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1) integer satellite-pixel box around ``points`` with a margin; it may reach
    ``max_beyond_frac`` of the tile past its edges (drawn grey there), no further."""
    w, h = tile_size
    points = points[np.isfinite(points).all(axis=1)] if len(points) else points
    if len(points) == 0:
        return 0, 0, w, h
    lo, hi = points.min(axis=0), points.max(axis=0)
    margin = max(min_margin_px, margin_frac * float(max(hi - lo)))
    limit_lo = -max_beyond_frac * np.array([w, h])
    limit_hi = np.array([w, h]) * (1 + max_beyond_frac)
    lo = np.clip(np.floor(lo - margin), limit_lo, limit_hi)
    hi = np.clip(np.ceil(hi + margin), limit_lo, limit_hi)
    if (hi - lo).min() < 2:  # everything far off the tile: show the tile
        return 0, 0, w, h
    return int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])


def _crop(rgb: np.ndarray, box) -> np.ndarray:
    x0, y0, x1, y1 = box
    h, w = rgb.shape[:2]
    out = np.empty((y1 - y0, x1 - x0, 3), np.uint8)
    out[:] = OFF_TILE[::-1]
    sx0, sy0, sx1, sy1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
    if sx1 > sx0 and sy1 > sy0:
        out[sy0 - y0:sy1 - y0, sx0 - x0:sx1 - x0] = rgb[sy0:sy1, sx0:sx1]
    return out


def _nice_length(target_m: float) -> float:
    if not target_m > 0:
        return 1.0
    exp = math.floor(math.log10(target_m))
    for mult in (5, 2, 1):
        if mult * 10 ** exp <= target_m:
            return mult * 10.0 ** exp
    return 10.0 ** exp


def _text(img, text, org, scale, thickness=1, color=WHITE):
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, BLACK, thickness + 2, cv2.LINE_AA)
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, color, thickness, cv2.LINE_AA)


def draw_overlay(satellite: Satellite, predicted: pd.DataFrame | None, truth: pd.DataFrame | None = None,
                 outline_px: np.ndarray | None = None, title: str = "", min_size: int = 900,
                 max_size: int = 2400) -> tuple[np.ndarray, dict]:
    """The overlay as a BGR uint8 image, and what it shows (crop box, scale, counts, errors)."""
    pred_px, gt_px = _to_px(satellite, predicted), _to_px(satellite, truth)
    outline = np.zeros((0, 2)) if outline_px is None else np.asarray(outline_px, float).reshape(-1, 2)
    box = crop_box(np.vstack([pred_px, gt_px, outline]), (satellite.grid.width, satellite.grid.height))
    x0, y0, x1, y1 = box
    side = max(x1 - x0, y1 - y0)
    f = min(max_size / side, max(1.0, min_size / side))
    crop = _crop(satellite.rgb, box)
    size = (max(1, round((x1 - x0) * f)), max(1, round((y1 - y0) * f)))
    interp = cv2.INTER_CUBIC if f > 1 else cv2.INTER_AREA
    img = cv2.cvtColor(cv2.resize(crop, size, interpolation=interp), cv2.COLOR_RGB2BGR)
    img = cv2.convertScaleAbs(img, alpha=0.85)  # a little darker, so the marks stand out

    def to_img(px):  # continuous satellite px -> fixed-point array coordinates for cv2
        px = np.atleast_2d(px)
        return np.round(((px - [x0, y0]) * f - 0.5) * (1 << SHIFT)).astype(np.int64)

    radius = max(3, round(0.0045 * max(size)))
    lw = max(1, round(radius / 3))
    if len(outline):
        cv2.polylines(img, [to_img(outline).astype(np.int32)], True, CYAN, lw + 1, cv2.LINE_AA, SHIFT)

    errors = []
    if predicted is not None and truth is not None and len(pred_px) and len(gt_px):
        gt_index = {name: i for i, name in enumerate(truth["image"])}
        for i, name in enumerate(predicted["image"]):
            j = gt_index.get(name)
            if j is None or not (np.isfinite(pred_px[i]).all() and np.isfinite(gt_px[j]).all()):
                continue
            a, b = to_img(gt_px[j])[0], to_img(pred_px[i])[0]
            cv2.line(img, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), YELLOW, lw, cv2.LINE_AA, SHIFT)
            errors.append(float(geodesic_distance_m(truth["lat"].iloc[j], truth["lon"].iloc[j],
                                                    predicted["lat"].iloc[i], predicted["lon"].iloc[i])))
    for pts, colour in ((gt_px, GREEN), (pred_px, RED)):
        for p in to_img(pts[np.isfinite(pts).all(axis=1)]) if len(pts) else []:
            cv2.circle(img, (int(p[0]), int(p[1])), radius << SHIFT, colour, -1, cv2.LINE_AA, SHIFT)
            cv2.circle(img, (int(p[0]), int(p[1])), radius << SHIFT, BLACK, 1, cv2.LINE_AA, SHIFT)

    # legend
    scale = max(0.45, max(size) / 1800)
    step = int(28 * scale / 0.6)
    lines = [(title, None)] if title else []
    if truth is not None:
        lines.append((f"ground truth ({len(truth)})", GREEN))
    if predicted is not None:
        lines.append((f"predicted ({len(predicted)})", RED))
    if errors:
        lines.append((f"error: mean {np.mean(errors):.2f} m, p67 {np.percentile(errors, 67):.2f} m", YELLOW))
    if len(outline):
        lines.append(("placed zenith render", CYAN))
    width = int(max((cv2.getTextSize(t, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)[0][0] for t, _ in lines), default=0))
    if lines:
        panel = img[4:8 + step * len(lines), 4:int(24 + step + width)]
        panel[:] = (panel * 0.4).astype(np.uint8)
    for k, (text, colour) in enumerate(lines):
        y = 4 + step * (k + 1) - step // 4
        x = 10
        if colour is not None:
            cv2.circle(img, (x + step // 3, y - step // 4), max(3, step // 4), colour, -1, cv2.LINE_AA)
            x += int(0.9 * step)
        _text(img, text, (x, y), scale)

    # scale bar (ground metres at the crop's centre)
    gx, gy = satellite.grid.ground_sampling_distance_m((x0 + x1) / 2, (y0 + y1) / 2)
    m_per_px = (gx + gy) / 2 / f
    bar_m = _nice_length(0.2 * size[0] * m_per_px)
    bar_px = int(round(bar_m / m_per_px))
    bx, by = 14, size[1] - 18
    cv2.rectangle(img, (bx - 2, by - 2), (bx + bar_px + 2, by + max(4, step // 5) + 2), BLACK, -1)
    cv2.rectangle(img, (bx, by), (bx + bar_px, by + max(4, step // 5)), WHITE, -1)
    _text(img, f"{bar_m:g} m", (bx, by - 8), scale)

    info = {"crop_box_px": list(box), "upscale": f, "size": list(size), "metres_per_pixel": m_per_px,
            "predicted": 0 if predicted is None else len(predicted), "ground_truth": 0 if truth is None else len(truth),
            "pairs": len(errors), "mean_error_m": float(np.mean(errors)) if errors else None, "scale_bar_m": bar_m}
    return img, info


def placement_outline(geolocate_json) -> np.ndarray | None:
    """The placed render's corners in satellite pixels, from the ``placement`` of geolocate.json
    (or models.json, which carries the largest model's)."""
    if geolocate_json is None or not Path(geolocate_json).is_file():
        return None
    placement = GeolocateJson.read(geolocate_json, "merge_models").placement
    if placement is None:
        log.warning("%s has no placement; the overlay has no render outline", geolocate_json)
        return None
    return placement.outline()


def write_png(path, img: np.ndarray) -> None:
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), img):
            raise OSError(f"cv2 could not write {path}")


def run_overlay(satellite_path, cameras_gps, out_png, geolocate_json=None, scene_root=None, ground_truth_csv=None,
                title: str = "") -> dict:
    satellite = load_satellite(satellite_path)
    predicted = load_predictions(cameras_gps)
    truth = None
    if scene_root is not None or ground_truth_csv is not None:
        truth, source = load_scene_ground_truth(scene_root, ground_truth_csv)
        log.info("ground truth: %s", source)
    img, info = draw_overlay(satellite, predicted, truth, placement_outline(geolocate_json), title=title)
    write_png(out_png, img)
    log.info("overlay %dx%d px of satellite box %s (x%.2f): %d predicted, %d true, %d pairs",
             info["size"][0], info["size"][1], info["crop_box_px"], info["upscale"], info["predicted"],
             info["ground_truth"], info["pairs"])
    return info
