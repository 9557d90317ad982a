#!/usr/bin/env python3
"""pdsgen.sample next to scipy.stats.qmc.PoissonDisk on the same box, in one run.

Both sample the unit square (bounded: scipy has no periodic mode) at radius R, scipy with
fill_space() (its most complete set). Prints CPU seconds, points per second and the coverage
N * pi R^2 / 4 (0.547 is saturation in a periodic box; a bounded box's edges add a little).

  PYTHONPATH=build/src/python /usr/bin/python3 tools/bench_python.py [R ...]
"""
import math
import sys
import time

import pdsgen
from scipy.stats import qmc


def timed(function):
    start = time.process_time()
    points = function()
    return points, time.process_time() - start


def main(radii):
    print(f"pdsgen {pdsgen.__version__}")
    print("| method | R | points | CPU s | points/s | coverage |")
    print("|---|---:|---:|---:|---:|---:|")
    for radius in radii:
        rows = [
            ("pdsgen.sample (bounded)",
             lambda: pdsgen.sample(tile=(1.0, 1.0), radius=radius, boundary="bounded", seed=1)),
            ("pdsgen.sample (periodic)",
             lambda: pdsgen.sample(tile=(1.0, 1.0), radius=radius, seed=1)),
            ("scipy PoissonDisk.fill_space()",
             lambda: qmc.PoissonDisk(d=2, radius=radius, seed=1).fill_space()),
        ]
        for name, function in rows:
            points, seconds = timed(function)
            coverage = len(points) * math.pi * radius * radius / 4
            print(f"| {name} | {radius:g} | {len(points)} | {seconds:.3f} | "
                  f"{len(points) / seconds:,.0f} | {coverage:.3f} |")


if __name__ == "__main__":
    main([float(r) for r in sys.argv[1:]] or [0.02, 0.01, 0.005])
