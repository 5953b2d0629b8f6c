"""Peak memory of the placement search on a large tile: a 1 km square at 0.3 m (3334 px)
must be searched within 4 GB. The search reduces its score maps as it goes once their volume
passes ``dtm.max_score_mb``; this measures the process's peak resident size around it.

    .venv/bin/python -m benchmarks.dtm_memory [--tile-m 1000] [--gsd 0.3] [--rotations 36] [--scales 5]
    .venv/bin/python -m benchmarks.dtm_memory --rotations 6 --scales 3 --max-score-mb 256   # reduced, 18 maps

The tile and the render are synthetic textures (the figure is memory and time, not accuracy).
Appends a record to benchmarks/results/dtm_memory.jsonl with the machine.
"""

import argparse
import datetime
import json
import resource
import time
from pathlib import Path

import cv2
import numpy as np
from rasterio.crs import CRS
from rasterio.transform import from_origin

from benchmarks.common import RECORDS, append_record, machine
from wrivinder.dtm.settings import DtmSettings
from wrivinder.dtm.stage import locate
from wrivinder.geodesy import GeoGrid


def texture(size: int, seed: int) -> np.ndarray:
    """uint8 RGB noise blurred at several scales: structure at every size, no repeats."""
    rng = np.random.default_rng(seed)
    img = np.zeros((size, size, 3), np.float32)
    for sigma in (1, 4, 16):
        img += cv2.GaussianBlur(rng.normal(0, 1, (size, size, 3)).astype(np.float32), (0, 0), sigma) * sigma
    img = (img - img.min()) / (img.max() - img.min())
    return (img * 255).astype(np.uint8)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tile-m", type=float, default=1000.0)
    parser.add_argument("--gsd", type=float, default=0.3)
    parser.add_argument("--render-m", type=float, default=60.0)
    parser.add_argument("--rotations", type=int, default=36)
    parser.add_argument("--scales", type=int, default=5)
    parser.add_argument("--max-score-mb", type=int, default=DtmSettings.max_score_mb,
                        help="lower it to force the reduced search on fewer maps (its memory does not grow with them)")
    parser.add_argument("--out", type=Path, default=RECORDS / "dtm_memory.jsonl")
    args = parser.parse_args()
    n = int(round(args.tile_m / args.gsd))
    tile = texture(n, 0)
    grid = GeoGrid(from_origin(500000, 5200000, args.gsd, args.gsd), CRS.from_epsg(32633), n, n)
    side = int(round(args.render_m / (args.gsd / 2)))  # zenith pixels at half the GSD
    rgba = np.dstack([cv2.resize(tile[n // 3:n // 3 + side // 2, n // 3:n // 3 + side // 2], (side, side)),
                      np.full((side, side), 255, np.uint8)])
    settings = DtmSettings(rotations=args.rotations, scales=tuple(np.linspace(0.8, 1.2, args.scales)),
                           max_score_mb=args.max_score_mb)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20
    t0 = time.perf_counter()
    maps, peaks, info = locate(tile, grid, rgba, 0.5, args.gsd, settings)
    seconds = time.perf_counter() - t0
    peak_gib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20
    record = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "tile_px": n, "gsd_m": args.gsd,
              "render_px": side, "rotations": args.rotations, "scales": args.scales,
              "max_score_mb": args.max_score_mb, "reduced_search": bool(info.get("reduced_search")),
              "heatmap_stride_px": info["heatmap_stride_px"],
              "peak_rss_gib": peak_gib, "rss_before_search_gib": before, "seconds": seconds, "machine": machine()}
    print(json.dumps(record))
    append_record("dtm_memory.jsonl", record, args.out)


if __name__ == "__main__":
    main()
