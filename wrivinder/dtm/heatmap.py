"""What is kept on disk of the search and its picture: the heatmap, max-pooled onto a coarse
satellite-pixel grid (dtm_heatmap.npy), and dtm_heatmap.png, the tile with the best score
over rotations and scales laid over it, the best placement's outline and the next peaks
numbered."""

import cv2
import numpy as np

from .scores import ScoreMaps

MIN_SIDE = 800


class Pooler:
    """Max-pools score maps of one grid onto a coarse satellite-pixel grid: cell (y, x)
    holds the best score of the centres inside satellite pixels [x*stride, (x+1)*stride) x
    [y*stride, (y+1)*stride); cells no candidate centre falls in stay -inf."""

    def __init__(self, map_shape, map_stride: float, work_per_sat: float, sat_shape, stride_px: int):
        H, W = map_shape
        self.out_shape = (-(-sat_shape[0] // stride_px), -(-sat_shape[1] // stride_px))
        out_h, out_w = self.out_shape
        cell_x = np.minimum((np.arange(W) * map_stride / work_per_sat // stride_px).astype(int), out_w - 1)
        cell_y = np.minimum((np.arange(H) * map_stride / work_per_sat // stride_px).astype(int), out_h - 1)
        starts_x, starts_y = np.searchsorted(cell_x, np.arange(out_w)), np.searchsorted(cell_y, np.arange(out_h))
        self.keep_x, self.keep_y = np.flatnonzero(starts_x < W), np.flatnonzero(starts_y < H)
        self.starts_x, self.starts_y = starts_x[self.keep_x], starts_y[self.keep_y]

    def __call__(self, scores: np.ndarray) -> np.ndarray:
        """(..., H, W) -> (..., h, w) float32."""
        out = np.full(scores.shape[:-2] + self.out_shape, -np.inf, np.float32)
        cols = np.maximum.reduceat(scores, self.starts_x, axis=-1)
        both = np.maximum.reduceat(cols, self.starts_y, axis=-2)
        out[..., self.keep_y[:, None], self.keep_x[None, :]] = both
        return out


def pooled_heatmap(maps, work_per_sat: float, sat_shape, stride_px: int) -> np.ndarray:
    """(S, R, ceil(H/stride), ceil(W/stride)) float32 heatmap of ``maps`` (kept whole, or
    the one a reduced search pooled as it ran)."""
    if isinstance(maps, ScoreMaps):
        return Pooler(maps.shape[2:], maps.stride, work_per_sat, sat_shape, stride_px)(maps.scores)
    return maps.heat


def heatmap_picture(sat_rgb: np.ndarray, heat: np.ndarray, peaks) -> np.ndarray:
    """``heat``: (h, w) best score per pooled cell; returns BGR uint8."""
    zoom = max(1.0, MIN_SIDE / max(sat_rgb.shape[:2]))
    size = (round(sat_rgb.shape[1] * zoom), round(sat_rgb.shape[0] * zoom))
    base = cv2.resize(cv2.cvtColor(sat_rgb, cv2.COLOR_RGB2BGR), size, interpolation=cv2.INTER_LINEAR)
    finite = np.isfinite(heat)
    lo, hi = (np.percentile(heat[finite], 50), heat[finite].max()) if finite.any() else (0.0, 1.0)
    norm = np.clip((np.where(finite, heat, lo) - lo) / max(hi - lo, 1e-6), 0, 1)
    norm = cv2.resize(norm.astype(np.float32), size, interpolation=cv2.INTER_NEAREST)
    colour = cv2.applyColorMap((norm * 255).astype(np.uint8), cv2.COLORMAP_INFERNO)
    weight = (0.15 + 0.6 * norm)[..., None]
    out = (base * (1 - weight) + colour * weight).astype(np.uint8)
    for rank, peak in reversed(list(enumerate(peaks))):
        corners = np.round(peak.placement.outline() * zoom).astype(np.int32)
        colour_box = (80, 255, 80) if rank == 0 else (255, 200, 60)
        cv2.polylines(out, [corners], True, colour_box, 2 if rank == 0 else 1, cv2.LINE_AA)
        cx, cy = (np.asarray(peak.placement.centre_px) * zoom).astype(int)
        cv2.putText(out, str(rank + 1), (int(cx) + 4, int(cy) - 4), cv2.FONT_HERSHEY_SIMPLEX, 0.5, colour_box, 1,
                    cv2.LINE_AA)
    cv2.putText(out, f"best {peaks[0].score:.3f}  rot {peaks[0].placement.rotation_deg:.1f} deg", (10, 24),
                cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 2, cv2.LINE_AA)
    return out
