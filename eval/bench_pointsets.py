"""Timings of the point-set and analysis functions (run on a quiet machine).

    python eval/bench_pointsets.py [--n 52429] [--candidates 3]

Prints one line per measurement: best_candidate on 52,429 points (with its work counters),
relative_radius on 52K points, the direct periodogram and the thresholding functions.
"""
import argparse
import time

import numpy as np

import vcsampler as vc
from vcsampler.points import DEFAULT_CANDIDATES
from vcsampler.points import analysis as A


def timed(fn, repeat=1):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=52429)
    ap.add_argument("--candidates", type=float, default=DEFAULT_CANDIDATES)
    args = ap.parse_args()
    vc.best_candidate(64)  # compile / load the numba cache
    t, (pts, stats) = timed(lambda: vc.best_candidate(args.n, seed=0, candidates=args.candidates, return_stats=True))
    print(f"best_candidate n={args.n} m={args.candidates:g}: {t:.2f} s; "
          f"rho = {A.relative_radius(pts):.3f}; per point: " +
          ", ".join(f"{k} {v / args.n:.0f}" for k, v in stats.items()))
    w = vc.white_noise(52429, 0)
    t, _ = timed(lambda: A.relative_radius(w), repeat=3)
    print(f"relative_radius 52,429 points: {t:.3f} s")
    t, _ = timed(lambda: A.relative_radius(w, kind="mean"), repeat=3)
    print(f"relative_radius(kind='mean') 52,429 points: {t:.3f} s")
    p = vc.white_noise(4096, 1)
    t, _ = timed(lambda: A.periodogram(p, 256))
    print(f"periodogram direct sum, 4,096 points at 256^2: {t:.2f} s")
    m = vc.cached_mask(128, 1.5, 0)
    t, _ = timed(lambda: vc.threshold(m, 3000), repeat=5)
    print(f"threshold 128^2 mask, 3,000 points: {t * 1e3:.2f} ms")
    f = np.random.default_rng(0).random((512, 512))
    t, _ = timed(lambda: vc.adaptive_threshold(f, m, 0.5), repeat=3)
    print(f"adaptive_threshold 512^2 image, 128^2 mask: {t * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
