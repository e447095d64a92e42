#!/usr/bin/env python
"""Benchmark the void-and-cluster generator against a straightforward FFT-per-step implementation.

Prints, in one run, the wall-clock and CPU time of ``vcsampler.void_and_cluster`` at 128^2 and 512^2
(sigma 1.5) and 512^2 at sigma 24, against a time budget for each, next to the FFT-per-step
method (every energy image recomputed by FFT convolution at every step, as in the paper's Matlab
code and Peters' generator) on 64^2 and 128^2, with the speed-up as a ratio.  Medians of --repeat
runs after one warm-up (the numba kernels are compiled and cached on first use).

    python eval/bench_mask.py [--repeat 3] [--skip-wide]
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from vcsampler.masks import initial_pattern, is_permutation, void_and_cluster
from vcsampler.masks.generate import _toroidal_kernel


def void_and_cluster_fft(shape, sigma=1.5, seed=0, initial_density=0.1):
    """Reference: Ulichney's phases with every energy image recomputed by FFT at every step."""
    m, n = shape
    size = m * n
    kf = np.fft.rfft2(_toroidal_kernel(m, n, sigma))

    def energy(pattern):
        return np.fft.irfft2(np.fft.rfft2(pattern) * kf, s=(m, n))

    ones = initial_pattern(shape, seed, initial_density).astype(np.float64)
    for _ in range(4 * size):
        e = energy(ones)
        c = np.argmax(np.where(ones > 0, e, -np.inf))
        ones.flat[c] = 0
        e = energy(ones)
        v = np.argmin(np.where(ones > 0, np.inf, e))
        ones.flat[v] = 1
        if v == c:
            break
    start = ones.copy()
    n0 = int(start.sum())
    ranks = np.zeros(size, np.int64)
    cur = start.copy()
    for r in range(n0 - 1, -1, -1):
        e = energy(cur)
        c = np.argmax(np.where(cur > 0, e, -np.inf))
        ranks[c] = r
        cur.flat[c] = 0
    cur = start.copy()
    for r in range(n0, size):
        e = energy(cur)
        if r < size // 2:
            c = np.argmin(np.where(cur > 0, np.inf, e))
        else:
            c = np.argmax(np.where(cur > 0, -np.inf, energy(1 - cur)))
        ranks[c] = r
        cur.flat[c] = 1
    return ranks.reshape(m, n)


def timed(fn, repeat):
    walls, cpus = [], []
    out = None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus), out


def main(argv=None):
    from vcsampler.validation import arg_int
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=arg_int(1), default=3, help="runs per measurement (median)")
    ap.add_argument("--skip-wide", action="store_true", help="skip the 512^2 sigma=24 case")
    args = ap.parse_args(argv)

    void_and_cluster(16)  # warm-up: load / compile the numba kernels
    rows = []
    print(f"{'case':<28}{'wall s':>10}{'cpu s':>10}{'budget s':>10}  verdict")
    cases = [((128, 128), 1.5, 0.05, args.repeat), ((512, 512), 1.5, 1.0, args.repeat)]
    if not args.skip_wide:
        cases.append(((512, 512), 24.0, 20.0, 1))
    for shape, sigma, budget, rep in cases:
        wall, cpu, ranks = timed(lambda shape=shape, sigma=sigma: void_and_cluster(shape, sigma, 0), rep)
        assert is_permutation(ranks)
        ok = "met" if wall <= budget else "MISSED"
        print(f"{f'fast {shape[0]}x{shape[1]} sigma={sigma:g}':<28}{wall:>10.3f}{cpu:>10.3f}{budget:>10.2f}  {ok}")
        rows.append((shape, sigma, wall))
    print()
    print(f"{'reference vs fast':<28}{'fft s':>10}{'fast s':>10}{'ratio':>10}")
    for shape in ((64, 64), (128, 128)):
        fwall, _, _ = timed(lambda shape=shape: void_and_cluster_fft(shape, 1.5, 0), 1)
        wall, _, _ = timed(lambda shape=shape: void_and_cluster(shape, 1.5, 0), args.repeat)
        print(f"{f'{shape[0]}x{shape[1]} sigma=1.5':<28}{fwall:>10.3f}{wall:>10.4f}{fwall / wall:>10.0f}x")
    print("\n(the paper's Matlab took ~6 h = 21600 s for one 512x512 mask)")


if __name__ == "__main__":
    main()
