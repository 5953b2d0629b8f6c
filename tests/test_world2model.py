import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from wrivinder.geodesy import LocalFrame
from wrivinder.world2model import robust_similarity, world2model


def _case(n=40, outliers=6, seed=0):
    rng = np.random.default_rng(seed)
    truth = rng.uniform(-40, 40, (n, 3)) * [1, 1, 0.05]
    R = Rotation.random(random_state=seed).as_matrix()
    s, t = 0.2, np.array([3.0, -1.0, 7.0])
    model = (truth - t) @ R / s  # so that truth = s R model + t
    model[:outliers] += rng.normal(0, 30, (outliers, 3))
    return model, truth, (s, R, t)


def test_similarity_recovered_despite_outliers():
    model, truth, (s, R, t) = _case()
    sim, inliers = robust_similarity(model, truth, max_error=0.5)
    assert sim.scale == pytest.approx(s, rel=1e-9)
    np.testing.assert_allclose(sim.rotation, R, atol=1e-9)
    np.testing.assert_allclose(sim.translation, t, atol=1e-8)
    assert inliers.sum() == 34 and not inliers[:6].any()


def test_world2model_p67_in_metres_and_nan_rule():
    model, truth, _ = _case(outliers=0)
    truth_noisy = truth + np.random.default_rng(1).normal(0, 0.1, truth.shape)
    frame = LocalFrame(39.0, -85.6, 200.0)
    lat, lon, alt = frame.to_wgs84(truth_noisy)
    names = [f"im{i}.jpg" for i in range(len(model))]
    gt = pd.DataFrame({"image": names, "lat": lat, "lon": lon, "alt": alt})
    centres = dict(zip(names, model))
    result = world2model(centres, gt, images_given=len(names), max_error_m=1.0)
    assert 0.08 < result.p67_m < 0.2  # 3-D residual of 0.1 m noise per axis
    assert result.inliers == len(names)
    few = dict(list(centres.items())[:20])  # 20 of 40 registered: below 67 %
    assert np.isnan(world2model(few, gt, images_given=40, max_error_m=1.0).p67_m)


def test_one_photo_beyond_the_threshold_does_not_skew_the_fit():
    """A walk round a 74 m block with one photo 6.3 m off, under World2Model's 5 m threshold: a
    fit 1.2 % off in scale brings that photo within 5 m too, so it wins on inlier count alone
    (pycolmap's robust estimate returned it: p67 2.45 m, as on V2). The least-squares refit of
    the inliers must drop the photo and recover the walk."""
    side = np.linspace(0, 74, 38)[:-1]
    loop = np.r_[np.c_[side, 0 * side], np.c_[74 + 0 * side, side], np.c_[74 - side, 74 + 0 * side],
                 np.c_[0 * side, 74 - side]]
    rng = np.random.default_rng(0)
    truth = np.c_[loop, rng.normal(0, 0.1, len(loop))] - 37
    R, s = Rotation.random(random_state=0).as_matrix(), 0.128
    model = truth @ R / s
    measured = truth + rng.normal(0, 0.02, truth.shape)
    measured[0] += [6.0, -2.0, 0.0]
    sim, inliers = robust_similarity(model, measured, max_error=5.0)
    assert sim.scale == pytest.approx(s, rel=1e-3)
    assert not inliers[0] and inliers[1:].all()
    residuals = np.linalg.norm(sim.apply(model) - measured, axis=1)
    assert np.percentile(residuals, 67) < 0.05  # 0.02 m noise per axis
