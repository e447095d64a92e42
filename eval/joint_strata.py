"""Are two dimensions of one sample independent?  Stratum pairs of Mitsuba's samplers and of ours.

For a sampler to be unbiased on every integrand, each sample must be uniform over the whole sample
space, not only coordinate by coordinate: two dimensions ``d`` and ``d + k`` of one sample must be
independent.  Printed per sampler and sample count ``n`` (4096 pixels of a 64x64 film, seeds 0..3,
``next_1d`` requests only):

* ``n P(same stratum) d, d+k``: how often the two coordinates fall in the same of ``n`` equal strata
  of ``[0, 1)``, times ``n``; independence gives 1.  Mitsuba's ``stratified`` shuffles the strata of
  dimension ``d`` with a Kensler permutation seeded with ``seed + d`` (``multijitter`` with that seed
  times a constant), and permutations of nearby seeds are related.
* ``corr frac(n u)``: the correlation of the positions inside the strata, ``frac(n u_d)`` and
  ``frac(n u_{d+1})``; independence gives 0.  Mitsuba's ``ldsampler`` scrambles every dimension of a
  pixel with the same key, so all its 1D coordinates of a sample share their digits past the first
  ``log2 n``: correlation 1.
* ``equal d, d+1``: how often the two coordinates are the *same* float; independence gives ~0
  (``ldsampler``: whenever its two shuffles give the sample the same point, about ``1 / n``).

The harness's bias check (``vcsampler eval``, report section "Bias check"; docs/harness.md) shows
what such a dependence does to a scene.  Run: ``python eval/joint_strata.py [--spp 4,16]``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

SAMPLERS = ("independent", "stratified", "multijitter", "ldsampler", "zsobol", "vcsampler")
SIZE, SEEDS, DIMS = 64, 4, 4


def draws(name: str, spp: int) -> np.ndarray:
    """(SEEDS, lanes, DIMS) ``next_1d`` values of ``name`` at ``spp`` on a SIZE x SIZE film."""
    from vcsampler.check.draw import load_sampler
    smp = load_sampler({"type": name}, spp, SIZE, SIZE)
    lanes = SIZE * SIZE * int(smp.sample_count())
    out = []
    for seed in range(SEEDS):
        smp.seed(seed, lanes)
        out.append(np.stack([np.array(smp.next_1d()) for _ in range(DIMS)], axis=1))
    return np.stack(out)


def main(argv=None) -> int:
    from vcsampler.validation import arg_int_list
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spp", type=arg_int_list(2, 4096), default="4,16", help="comma-separated sample counts")
    args = ap.parse_args(argv)
    import mitsuba as mi

    import vcsampler
    vcsampler.variant()
    mi.set_log_level(mi.LogLevel.Error)
    print(f"{SIZE}x{SIZE} pixels, seeds 0..{SEEDS - 1}, 1D requests 0..{DIMS - 1}")
    print("| sampler | spp | n P(same stratum) d, d+1 | d, d+2 | d, d+3 | corr frac(n u_d), frac(n u_d+1) "
          "| equal d, d+1 |")
    print("|---|---|---|---|---|---|---|")
    for n in args.spp:
        for name in SAMPLERS:
            u = draws(name, n)
            if u.shape[1] != SIZE * SIZE * n:
                print(f"| {name} | {n} | - | - | - | (renders {u.shape[1] // (SIZE * SIZE)} spp) | - |")
                continue
            s = np.minimum((u * n).astype(np.int64), n - 1)
            same = [n * np.mean(s[..., :DIMS - k] == s[..., k:]) for k in (1, 2, 3)]
            f = (u * n) % 1.0
            corr = np.corrcoef(f[..., :-1].ravel(), f[..., 1:].ravel())[0, 1]
            equal = np.mean(u[..., :-1] == u[..., 1:])
            print(f"| {name} | {n} | " + " | ".join(f"{x:.3f}" for x in same) + f" | {corr:+.3f} | {equal:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
