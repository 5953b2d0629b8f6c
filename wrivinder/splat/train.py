"""Train 3D Gaussians on the SfM model's photos, poses fixed, in the model's own frame.

Gaussians start at the sparse points; L1 + D-SSIM loss; per-parameter learning rates
scaled to the scene; adaptive density control; SH degree raised on a schedule; every
k-th photo held out for evaluation. No normalisation of the frame is applied, so the
saved splats sit exactly where ``sparse/`` puts the cameras."""

import logging
import math
import resource
import time
from dataclasses import asdict

import numba
import numpy as np
import torch
from scipy.spatial import cKDTree

from ..errors import StageError
from ..io import write_json
from ..progress import Progress
from ..sfm.model import ground_posed_images, load_reconstruction, sparse_points
from .losses import psnr, ssim, training_loss
from .ply import GaussianCloud, write_ply
from .rasterize import rasterize
from .settings import SplatSettings
from .sh import num_coeffs, rgb_to_sh0, sh_to_rgb
from .strategy import DensifyStrategy
from .views import load_views

log = logging.getLogger(__name__)


def _init_params(xyz, rgb, sh_degree):
    if len(xyz) < 10:
        raise StageError(f"the SfM model has only {len(xyz)} 3-D points; too few to start Gaussians from")
    dist, _ = cKDTree(xyz).query(xyz, k=4)
    scale = np.sqrt(np.maximum((dist[:, 1:] ** 2).mean(1), 1e-10))
    n = len(xyz)
    sh_rest = torch.zeros(n, num_coeffs(sh_degree) - 1, 3)
    quats = torch.zeros(n, 4)
    quats[:, 0] = 1
    return {"means": torch.tensor(xyz), "quats": quats,
            "log_scales": torch.log(torch.tensor(scale, dtype=torch.float32))[:, None].repeat(1, 3),
            "sh0": rgb_to_sh0(torch.tensor(rgb))[:, None, :], "shN": sh_rest}


def render_view(params, background, view, degree):
    means = params["means"]
    dirs = torch.nn.functional.normalize(means - torch.tensor(view.centre, dtype=torch.float32), dim=-1)
    colors = sh_to_rgb(torch.cat([params["sh0"], params["shN"]], 1), dirs, degree)
    return rasterize(means, params["quats"], params["log_scales"], params["logit_opacities"], colors, view.camera,
                     background=background)


def evaluate(params, background, views, degree) -> dict:
    if not views:
        return {"psnr": None, "ssim": None, "views": 0}
    with torch.no_grad():
        scores = [(psnr(rgb.clamp(0, 1), v.image), float(ssim(rgb.clamp(0, 1), v.image)))
                  for v in views for rgb in [render_view(params, background, v, degree)[0]]]
    return {"psnr": float(np.mean([s[0] for s in scores])), "ssim": float(np.mean([s[1] for s in scores])),
            "views": len(views)}


def train_splats(sparse_dir, images_dir, ply_out, report_out, settings: SplatSettings) -> dict:
    t0 = time.perf_counter()
    torch.manual_seed(settings.seed)
    torch.set_num_threads(settings.threads)
    numba.set_num_threads(min(settings.threads, numba.config.NUMBA_NUM_THREADS))  # stay within the rule's threads
    rng = np.random.default_rng(settings.seed)
    rec = load_reconstruction(sparse_dir)
    leave_out = ground_posed_images(sparse_dir)
    views = load_views(rec, images_dir, settings.downscale, settings.max_train_pixels, leave_out)
    if leave_out:
        log.info("splat: %d photo(s) posed on the ground after the mapping are not views", len(leave_out))
    held_out = views[::settings.holdout_every] if settings.holdout_every > 0 and len(views) > 2 else []
    train = [v for v in views if v not in held_out]
    xyz, rgb = sparse_points(rec)
    init = _init_params(xyz, rgb, settings.sh_degree)
    init["logit_opacities"] = torch.full((len(xyz),), math.log(settings.init_opacity / (1 - settings.init_opacity)))
    params = {k: torch.nn.Parameter(v.float().contiguous()) for k, v in init.items()}
    centres = np.array([v.centre for v in views])
    extent = float(1.1 * np.linalg.norm(centres - centres.mean(0), axis=1).max())
    background = torch.nn.Parameter(torch.full((3,), 0.5))
    k = settings.lr_scale
    rates = {"means": settings.lr_means * extent * k, "quats": settings.lr_quats * k,
             "log_scales": settings.lr_scales * k, "logit_opacities": settings.lr_opacity * k,
             "sh0": settings.lr_sh0 * k, "shN": settings.lr_sh0 * k / 20}
    optimizer = torch.optim.Adam([{"params": [params[n]], "lr": lr, "name": n} for n, lr in rates.items()]
                                 + [{"params": [background], "lr": settings.lr_background, "name": "background"}],
                                 eps=1e-15)
    means_group = next(g for g in optimizer.param_groups if g["name"] == "means")
    strategy = DensifyStrategy(settings.densify, settings.iterations, extent, len(xyz))
    degree_every = max(settings.iterations // (3 * max(settings.sh_degree, 1)), 1)
    log.info("splat: %d train / %d held-out views at %dx%d, %d initial Gaussians, extent %.3f",
             len(train), len(held_out), views[0].camera.width, views[0].camera.height, len(xyz), extent)
    order = []
    with Progress("splat training", settings.iterations, "steps") as bar:
        for step in range(1, settings.iterations + 1):
            if not order:
                order = list(rng.permutation(len(train)))
            view = train[order.pop()]
            degree = min(settings.sh_degree, step // degree_every)
            means_group["lr"] = rates["means"] * 0.01 ** (step / settings.iterations)
            rgb, alpha, depth, meta = render_view(params, background, view, degree)
            loss = training_loss(rgb, view.image, settings.lambda_dssim)
            strategy.step_pre_backward(meta)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            strategy.step_post_backward(params, optimizer, meta, step, view.camera.width, view.camera.height)
            bar.update(1, f"loss {loss.item():.4f}, {len(params['means'])} Gaussians" if step % 50 == 0 else "")
    seconds = time.perf_counter() - t0
    degree = min(settings.sh_degree, settings.iterations // degree_every)
    report = {"iterations": settings.iterations, "gaussians": len(params["means"]), "initial_gaussians": len(xyz),
              "train": evaluate(params, background, train[::max(len(train) // 10, 1)], degree),
              "held_out": evaluate(params, background, held_out, degree),
              "resolution": [views[0].camera.width, views[0].camera.height], "scene_extent": extent,
              "seconds": seconds, "peak_memory_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
              "densify": strategy.history, "settings": asdict(settings)}
    sh = torch.cat([params["sh0"], params["shN"]], 1).detach().numpy()
    write_ply(ply_out, GaussianCloud(params["means"].detach().numpy(), sh, params["logit_opacities"].detach().numpy(),
                                     params["log_scales"].detach().numpy(), params["quats"].detach().numpy()))
    write_json(report_out, report)
    log.info("splat: %d Gaussians, held-out PSNR %s dB in %.0f s", report["gaussians"], report["held_out"]["psnr"],
             seconds)
    return report
