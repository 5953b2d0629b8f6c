"""Rasterizer speed on the CPU: forward + backward of N Gaussians at WxH, median over runs.

    .venv/bin/python -m benchmarks.rasterizer_speed            # the issue's case: 50k at 320x240, and scaling
Appends records (with the machine) to benchmarks/results/rasterizer_speed.jsonl.
"""

import argparse
import datetime
import json
import time

import numba
import torch

from benchmarks.common import append_record, machine
from wrivinder.splat.rasterize import Camera, rasterize


def scene(n, width, height, seed=0):
    """A street-like cloud in front of a pinhole camera: sizes like a trained splat's."""
    g = torch.Generator().manual_seed(seed)
    means = torch.rand(n, 3, generator=g) * torch.tensor([16.0, 6.0, 30.0]) + torch.tensor([-8.0, -3.0, 2.0])
    params = [means, torch.randn(n, 4, generator=g), torch.log(torch.rand(n, 3, generator=g) * 0.12 + 0.02),
              torch.randn(n, generator=g), torch.rand(n, 3, generator=g)]
    f = 0.9 * width
    cam = Camera(torch.eye(4), torch.tensor([[f, 0, width / 2], [0, f, height / 2], [0, 0, 1]]), width, height)
    return [p.requires_grad_(True) for p in params], cam


def time_case(n, width, height, repeats):
    params, cam = scene(n, width, height)
    fwd, bwd = [], []
    for i in range(repeats + 1):
        t0 = time.perf_counter()
        rgb, alpha, depth, meta = rasterize(*params, cam)
        t1 = time.perf_counter()
        (rgb.sum() + alpha.sum()).backward()
        t2 = time.perf_counter()
        if i:  # the first run compiles / warms caches
            fwd.append(t1 - t0)
            bwd.append(t2 - t1)
        for p in params:
            p.grad = None
    med = lambda xs: sorted(xs)[len(xs) // 2]  # noqa: E731
    return {"gaussians": n, "width": width, "height": height, "forward_s": med(fwd), "backward_s": med(bwd),
            "total_s": med([a + b for a, b in zip(fwd, bwd)]), "repeats": repeats,
            "on_screen": int(meta["valid"].sum())}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--quick", action="store_true", help="only the 50k @ 320x240 case")
    args = parser.parse_args()
    cases = [(50_000, 320, 240)]
    if not args.quick:
        cases += [(10_000, 320, 240), (100_000, 320, 240), (200_000, 320, 240), (50_000, 640, 480),
                  (50_000, 160, 120)]
    m = machine()
    for n, w, h in cases:
        rec = time_case(n, w, h, args.repeats)
        rec.update(date=datetime.datetime.now().isoformat(timespec="seconds"), cpu=m["cpu"], cores=m["cores"],
                   numba_threads=numba.get_num_threads(), torch_threads=torch.get_num_threads(),
                   command="python -m benchmarks.rasterizer_speed")
        print(json.dumps(rec))
        append_record("rasterizer_speed.jsonl", rec)


if __name__ == "__main__":
    main()
