"""How much colour a render holds: the share of the matching score that chroma (CIELAB a*,
b*) may carry. A plaza of flower beds and lawn is told apart by its colours; a grey car
park of asphalt and white stripes has none, and a chroma score there matches noise."""

import cv2
import numpy as np

CHROMA_FULL = 8.0  # mean std of a*, b* over the covered pixels at which chroma gets its full share


def chroma_share(rgba: np.ndarray, full: float = CHROMA_FULL) -> float:
    """In [0, 1]: the mean std of a* and b* over the covered pixels (alpha > 127), over ``full``."""
    covered = rgba[..., 3] > 127
    if not covered.any():
        return 0.0
    lab = cv2.cvtColor(rgba[..., :3].astype(np.float32) / 255, cv2.COLOR_RGB2Lab)[covered]
    return float(np.clip(np.mean(lab[:, 1:].std(0)) / full, 0.0, 1.0))
