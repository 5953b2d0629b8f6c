"""World2Model: how well SfM camera centres fit the true positions under a similarity.

A robust similarity (pycolmap's LO-RANSAC over 3-point samples, then Umeyama least squares
on its inliers until they settle) maps SfM centres into a local metric frame around the
ground truth; the score is the 67th percentile of the residuals in metres, NaN when fewer
than 67 % of the photos registered (the paper's rule)."""

from dataclasses import dataclass

import numpy as np
import pandas as pd
import pycolmap

from .geodesy import LocalFrame

MIN_REGISTERED_FRACTION = 0.67
MAX_REFITS = 10  # least-squares refits of the inliers; on V2's models they settle after 1-2


@dataclass
class Similarity:
    scale: float
    rotation: np.ndarray  # (3, 3)
    translation: np.ndarray  # (3,)

    def apply(self, points) -> np.ndarray:
        return self.scale * np.asarray(points, float) @ self.rotation.T + self.translation

    @classmethod
    def from_pycolmap(cls, sim: pycolmap.Sim3d) -> "Similarity":
        return cls(float(sim.scale), np.asarray(sim.rotation.matrix()), np.asarray(sim.translation, float))


def robust_similarity(src, tgt, max_error: float, seed: int = 0) -> tuple[Similarity, np.ndarray]:
    """tgt ~ s R src + t: LO-RANSAC finds the inliers, then a least-squares (Umeyama) fit to them
    is repeated until they settle. pycolmap's robust estimate alone ranks fits by their inlier
    count, so a skewed fit that brings one more point within the threshold wins: on V2's 126
    cameras at 5 m, one 6.2 m off, it returned a fit 2.9 % off in scale and 2.4 deg in turn (p67
    2.25 m, against 0.025 m for the other 125's own fit). Returns the similarity and the inlier mask."""
    src, tgt = np.asarray(src, float), np.asarray(tgt, float)
    if len(src) < 3:
        raise ValueError(f"a similarity needs 3 or more correspondences, got {len(src)}")
    options = pycolmap.RANSACOptions()
    options.max_error = max_error
    options.random_seed = seed
    found = pycolmap.estimate_sim3d_robust(src, tgt, options)
    if found is None:
        raise ValueError("no similarity fits the correspondences within the RANSAC threshold")
    sim = Similarity.from_pycolmap(found["tgt_from_src"] if isinstance(found, dict) else found)
    inliers = _within(sim, src, tgt, max_error)
    for _ in range(MAX_REFITS):
        refit = pycolmap.estimate_sim3d(src[inliers], tgt[inliers]) if inliers.sum() >= 3 else None
        if refit is None:
            break
        sim = Similarity.from_pycolmap(refit)
        settled = _within(sim, src, tgt, max_error)
        if np.array_equal(settled, inliers):
            break
        inliers = settled
    return sim, inliers


def _within(sim: Similarity, src, tgt, max_error: float) -> np.ndarray:
    return np.linalg.norm(sim.apply(src) - tgt, axis=1) <= max_error


@dataclass
class World2ModelResult:
    p67_m: float  # NaN when too few photos registered
    residuals_m: dict  # image -> metres
    similarity: Similarity
    inliers: int
    matched: int
    registered_fraction: float
    frame: LocalFrame  # the metric frame the similarity maps into

    def as_dict(self) -> dict:
        return {"world2model_p67_m": self.p67_m, "inliers": self.inliers, "matched": self.matched,
                "registered_fraction": self.registered_fraction, "scale_m_per_unit": self.similarity.scale,
                "residual_median_m": float(np.median(list(self.residuals_m.values())))}


def world2model(model_centres: dict, ground_truth: pd.DataFrame, images_given: int, max_error_m: float,
                seed: int = 0) -> World2ModelResult:
    """``model_centres``: image name -> SfM camera centre; ``ground_truth``: image,lat,lon,alt."""
    gt = ground_truth[ground_truth["image"].isin(model_centres)]
    if len(gt) < 3:
        raise ValueError(f"only {len(gt)} registered photos have ground truth; World2Model needs 3")
    frame = LocalFrame.centred_on(gt["lat"], gt["lon"], gt["alt"])
    tgt = frame.from_wgs84(gt["lat"], gt["lon"], gt["alt"])
    src = np.array([model_centres[name] for name in gt["image"]])
    sim, inliers = robust_similarity(src, tgt, max_error_m, seed)
    residuals = np.linalg.norm(sim.apply(src) - tgt, axis=1)
    fraction = len(model_centres) / images_given
    p67 = float(np.percentile(residuals, 67)) if fraction >= MIN_REGISTERED_FRACTION else float("nan")
    return World2ModelResult(p67, dict(zip(gt["image"], residuals.tolist())), sim, int(inliers.sum()), len(gt),
                             fraction, frame)


def camera_centres(reconstruction: pycolmap.Reconstruction) -> dict:
    """image name -> camera centre in the model frame, for every registered image."""
    return {reconstruction.image(i).name: np.asarray(reconstruction.image(i).projection_center())
            for i in reconstruction.reg_image_ids()}


def camera_rotations(reconstruction: pycolmap.Reconstruction) -> dict:
    """image name -> (3, 3) rotation from the model frame into the camera's, for every registered image."""
    return {reconstruction.image(i).name: np.asarray(reconstruction.image(i).cam_from_world().rotation.matrix())
            for i in reconstruction.reg_image_ids()}
