"""dtm_heatmap.png: the tile with the best score over rotations and scales laid over it,
the best placement's outline and the next peaks numbered."""

import cv2
import numpy as np

MIN_SIDE = 800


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
