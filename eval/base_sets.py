"""Which rigid base set the rotation masks should move, per sample count (vcsampler.optimize.bases).

1. Plain error under random rotations: for every Latin set of ``n`` points (both projections stratified:
   ``((i + 1/2) / n, (sigma(i) + 1/2) / n)``, all permutations ``sigma`` with ``sigma(0) = 0`` -- the
   others are translates), its MSE under uniformly random torus shifts on 256 random edges and 64
   smooth bumps, against the best Korobov lattice (a Latin set too, rotated within its cell).
   Printed as the ratio independent / set (higher is better).
2. At the counts where the lattice is degenerate (4, 6): masks optimised for the lattice and for the
   best Latin set, scored on held-out edges and bumps that every pixel shares (the shading
   dimensions' model) -- plain and blurred ratios over independent.

Run: ``python eval/base_sets.py [--counts 3,4,5,6,7,8]`` (n = 8 takes a minute: 5040 permutations).
"""
from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _plain(sets_fn, fams, n, shifts):
    from vcsampler.optimize import integrands
    s = sets_fn(shifts)
    return [float((integrands.error_table(s, f).astype(np.float64) ** 2).mean()) for f in fams]


def _independent(fams, n):
    from vcsampler.optimize import integrands
    s = np.random.default_rng(1).random((4096, n, 2))
    return [float((integrands.error_table(s, f).astype(np.float64) ** 2).mean()) for f in fams]


def latin_search(n: int, fams, shifts):
    """(best sigma, its (edge, bump) ratios, lattice ratios) over all Latin sets with sigma(0) = 0."""
    from vcsampler.optimize import bases
    ind = _independent(fams, n)
    best = None
    for rest in itertools.permutations(range(1, n)):
        b = bases.latin_base(n, (0,) + rest)
        e = _plain(b.sets, fams, n, shifts)
        score = np.log(ind[0] / e[0]) + 0.5 * np.log(ind[1] / e[1])
        if best is None or score > best[0]:
            best = (score, (0,) + rest, (ind[0] / e[0], ind[1] / e[1]))
    lat = bases.lattice_base(n)
    el = _plain(lat.sets, fams, n, shifts)
    return best[1], best[2], (ind[0] / el[0], ind[1] / el[1])


def optimised_blur(base, n: int, side: int = 64, seeds: int = 4):
    """Held-out (plain, blurred) ratios over independent of a mask optimised for ``base`` (shading model)."""
    from vcsampler.harness import metrics
    from vcsampler.optimize import anneal, integrands, rotations
    cfg = rotations.TrainingConfig()
    fams = rotations._families(n, 1, cfg)
    table = np.concatenate([integrands.error_table(rotations.value_sets(base, side), f) for f in fams], axis=1)
    kinds = np.concatenate([np.full(len(f), f.kernel) for f in fams])
    a = anneal.swap_optimize(table, kinds, rotations.initial_assignment(side, 1), side,
                             iterations=cfg.iterations, seed=1)[0]
    rng = np.random.default_rng(99)
    out = []
    for fam in (integrands.edges(192, rng), integrands.bumps(64, rng)):
        ours, ind = [], []
        for sd in range(seeds):
            r = np.random.default_rng(1000 + sd)
            av = np.roll(a.reshape(side, side), tuple(r.integers(0, side, 2)), (0, 1)).ravel()
            for sets, acc in ((rotations.value_sets(base, side, r.random(2))[av], ours),
                              (r.random((side * side, n, 2)), ind)):
                e = integrands.error_table(sets, fam).T.reshape(-1, side, side).astype(np.float64)
                acc.append(((e ** 2).mean(), np.mean([metrics.blurred_mse(x, 1.0) for x in e])))
        o, i = np.mean(ours, 0), np.mean(ind, 0)
        out.append((i[0] / o[0], i[1] / o[1]))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", default="3,4,5,6,7,8")
    args = ap.parse_args(argv)
    from vcsampler.optimize import bases, integrands
    rng = np.random.default_rng(7)
    fams = (integrands.edges(256, rng), integrands.bumps(64, rng))
    shifts = np.random.default_rng(8).random((256, 2))
    print("## Plain error under random rotations (independent / set; edges, bumps)\n")
    print("| n | lattice | best Latin set | sigma |")
    print("|---|---|---|---|")
    for n in (int(x) for x in args.counts.split(",")):
        sigma, lat_r, lattice = latin_search(n, fams, shifts)
        print(f"| {n} | {lattice[0]:.2f}, {lattice[1]:.2f} | {lat_r[0]:.2f}, {lat_r[1]:.2f} | "
              f"{','.join(map(str, sigma))} |", flush=True)
    print("\n## Optimised masks, held-out integrands shared by all pixels (independent / set: plain, blurred)\n")
    print("| n | base set | edges plain | edges blurred | bumps plain | bumps blurred |")
    print("|---|---|---|---|---|---|")
    for n, sigma in sorted(bases.FILM_LATIN.items()):
        for base in (bases.lattice_base(n), bases.latin_base(n, sigma)):
            (ep, eb), (bp, bb) = optimised_blur(base, n)
            print(f"| {n} | {base.name} | {ep:.2f} | {eb:.2f} | {bp:.2f} | {bb:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
