"""What every matcher returns: a score per candidate centre, rotation and scale."""

from dataclasses import dataclass

import numpy as np


@dataclass
class ScoreMaps:
    """``scores[s, r, y, x]`` rates the render centred at working-resolution continuous
    pixel (x * stride, y * stride), turned by ``rotations_deg[r]``, scaled by
    ``scale_factors[s]``; -inf where no placement is possible."""

    scores: np.ndarray  # (S, R, H, W) float32
    stride: float  # working pixels per grid cell
    rotations_deg: np.ndarray  # (R,)
    scale_factors: np.ndarray  # (S,)

    def centre_of(self, x, y) -> np.ndarray:
        return np.array([x * self.stride, y * self.stride], float)
