"""A walk that SfM must split: a copy of a scene with stretches of its photos left out.

Used to measure the geolocation of several SfM models on data we did not render (V2 with two
opposite sides of its block left out keeps two corners that share no ground):

    python -m benchmarks.make_split_walk ../shared/data/validation/V2 /tmp/scenes/V2split 20-56 95-131
    snakemake --cores 2 --config scenes_dir=/tmp/scenes -- results/V2split/metrics.json

Photos are numbered in name order from 0; ``a-b`` leaves out a..b inclusive. The source scene
is only read.
"""

import argparse
import csv
import shutil
from pathlib import Path


def dropped_indices(ranges: list[str]) -> set[int]:
    out = set()
    for text in ranges:
        first, _, last = text.partition("-")
        out |= set(range(int(first), int(last or first) + 1))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("source", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("drop", nargs="+", help="photo index ranges to leave out, e.g. 20-56")
    args = parser.parse_args()
    if args.out.exists():
        parser.error(f"{args.out} exists; give a new folder")
    names = sorted(p.name for p in (args.source / "images").iterdir() if p.is_file())
    drop = {names[i] for i in dropped_indices(args.drop) if i < len(names)}
    (args.out / "images").mkdir(parents=True)
    for name in names:
        if name not in drop:
            shutil.copy2(args.source / "images" / name, args.out / "images" / name)
    for extra in ("satellite.tif", "scene.yaml"):
        if (args.source / extra).is_file():
            shutil.copy2(args.source / extra, args.out / extra)
    truth = args.source / "cameras_gt.csv"
    if truth.is_file():
        with truth.open(newline="") as src, (args.out / "cameras_gt.csv").open("w", newline="") as dst:
            rows = csv.reader(src)
            writer = csv.writer(dst)
            writer.writerow(next(rows))
            writer.writerows(row for row in rows if row and row[0] not in drop)
    print(f"{args.out}: {len(names) - len(drop)} of {len(names)} photos ({len(drop)} left out)")


if __name__ == "__main__":
    main()
