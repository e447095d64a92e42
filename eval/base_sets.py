"""Which rigid base set the rotation masks should move, per sample count (vcsampler.optimize.bases).

1. Plain error under random rotations: for every Latin set of ``n`` points (both projections stratified:
   ``((i + 1/2) / n, (sigma(i) + 1/2) / n)``, all permutations ``sigma`` with ``sigma(0) = 0`` -- the
   others are translates), its MSE under uniformly random torus shifts on 256 random edges and 64
   smooth bumps, against the best Korobov lattice (a Latin set too, rotated within its cell).
   Printed as the ratio independent / set (higher is better).
2. At the counts where the lattice is degenerate (4, 6): masks optimised for the lattice and for the
   best Latin set, scored on held-out edges and bumps that every pixel shares (the shading
   dimensions' model) -- plain and blurred ratios over independent.
3. Candidates for the shading dimensions, light selection included: for every Korobov generator ``g`` (``g`` and
   ``n - g`` are mirror images, so ``g <= n/2``; ``g`` and its inverse mod ``n`` are the same lattice with the
   coordinates swapped), the Latin set of the film at 4 and 6 spp and the searched net and the reversed lattices
   (:func:`vcsampler.optimize.bases.reversed_lattice`) at powers of two up to 16, the MSE under random rotations
   on random edges, smooth bumps, axis-aligned rectangles and light selection among ``S = 2, 3, 4, 8`` lights
   (Mitsuba's emitter selection: the first coordinate picks strip ``floor(S x)`` and is rescaled, ``S x - i``; a
   random edge per strip) and smooth bumps periodic in one coordinate (:class:`PeriodicBumps`), as the ratio
   shipped shading set / candidate (higher is better; the shipped set first).  ``--masks`` adds, per candidate,
   the held-out plain and blurred ratios over independent of a mask optimised for it (:func:`optimised_blur`).
   ``--rank2`` adds the rank-2 lattices of :func:`rank2_lattices` (the square grids at 4 and 16 spp, the
   quincunx at 8, ``Z_8 x Z_2`` lattices at 16), moved like a lattice inside their cells.
4. ``--generators COUNTS``: per count, the max-min-distance generator ``g0`` against the rule's choice
   (:func:`generator_choice`) on those families and pixel-sized disks (``g0`` / choice MSE per family).

Run: ``python eval/base_sets.py [--counts 3,4,5,6,7,8] [--shading 4,6,8,16,24,32]`` (n = 8 takes a minute:
5040 permutations); ``--only-shading --shading 4,8,16 --masks`` a minute; ``--generators 3-64,128,256``
takes 6 minutes.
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


def strip_mse(sets, lights: int, edges) -> float:
    """MSE of ``sets`` (``(V, n, 2)``) on light-selection integrands among ``lights`` lights
    (:func:`vcsampler.optimize.integrands.light_selection_errors`)."""
    from vcsampler.optimize.integrands import light_selection_errors
    return float((light_selection_errors(sets, lights, edges) ** 2).mean())


class PeriodicBumps:
    """Smooth Gaussian bumps ``exp(-(d_x^2 + d_y^2) / (2 s^2))`` periodic in coordinate ``axis``: ``d`` is the
    distance on the circle along that axis, the plain difference along the other -- what a warp whose
    coordinate is an azimuth makes of a smooth integrand (Mitsuba's uniform-sphere and constant-emitter
    sampling: the first coordinate, its environment maps too up to about a texel at the seam; its sphere
    lights: the second).  Exact integrals (products of the 1D ones, error functions)."""

    def __init__(self, count: int, rng, axis: int):
        self.axis = axis
        self.c = rng.random((count, 2))
        self.s = rng.uniform(0.08, 0.3, count)
        from math import erf, pi, sqrt
        per = [s * sqrt(2 * pi) * erf(1 / (2 * sqrt(2) * s)) for s in self.s]
        lin = [s * sqrt(pi / 2) * (erf((1 - c) / (sqrt(2) * s)) + erf(c / (sqrt(2) * s)))
               for s, c in zip(self.s, self.c[:, 1 - axis])]
        self.integrals = np.array(per) * np.array(lin)

    def mse(self, sets) -> float:
        """MSE of ``sets`` (``(V, n, 2)``) over the bumps."""
        d = sets[None, ...] - self.c[:, None, None, :]
        d[..., self.axis] = (d[..., self.axis] + 0.5) % 1.0 - 0.5
        f = np.exp(-(d ** 2).sum(-1) / (2 * self.s[:, None, None] ** 2)).mean(-1)
        return float(((f - self.integrals[:, None]) ** 2).mean())


def shading_candidates(n: int):
    """The shipped shading set of count ``n`` first, then every other generator ``g <= n/2`` coprime to
    ``n``, the film's Latin set and (powers of two up to 16) the searched net and the reversed lattices
    (:func:`vcsampler.optimize.bases.reversed_lattice`)."""
    import math

    from vcsampler.optimize import bases
    from vcsampler.optimize.rotations import TrainingConfig, count_bases
    shipped = count_bases(n, TrainingConfig())[1]
    out = [shipped]
    for g in range(1, n // 2 + 1):
        if math.gcd(g, n) == 1 and shipped.name != f"lattice g={g}":
            out.append(bases.lattice_base(n, g))
    if n in bases.FILM_LATIN:
        out.append(bases.latin_base(n, bases.FILM_LATIN[n]))
    if n & (n - 1) == 0 and 2 <= n <= 16:
        out.append(bases.net_base(n))
    if n & (n - 1) == 0 and 4 <= n <= 16:  # at 2 the reversed lattice is the lattice
        out += [bases.reversed_lattice(n, g) for g in range(1, n // 2 + 1, 2)]
    return out


def rank2_lattice(n: int, b1, b2, name: str):
    """The lattice spanned by ``b1 / n, b2 / n`` (integer vectors, ``|det| = n``) mod 1 as a base set moved
    inside its cell (its ``n`` points: ``i b1 / n + j b2 / n`` over all ``i, j``)."""
    from vcsampler.optimize.bases import BaseSet
    b = np.array([b1, b2], dtype=np.int64)
    pts = {tuple(((i * b[0] + j * b[1]) % n).tolist()) for i in range(n) for j in range(n)}
    pts = np.array(sorted(pts), dtype=np.float64) / n
    if len(pts) != n:
        raise ValueError(f"{b1}, {b2} span {len(pts)} points mod 1, not {n}")
    base = BaseSet(pts, (tuple(b1), tuple(b2)), name)
    assert base.check_tiling()
    return base


def rank2_lattices(n: int) -> list:
    """Rank-2 lattices of ``n`` points (non-cyclic groups of translations) at 4, 8 and 16."""
    return {4: [rank2_lattice(4, (2, 0), (0, 2), "grid 2x2")],
            8: [rank2_lattice(8, (4, 0), (2, 2), "quincunx 8")],
            16: [rank2_lattice(16, (4, 0), (0, 4), "grid 4x4")]
            + [rank2_lattice(16, (8, 0), (2 * c, 2), f"Z8xZ2 c={c}") for c in (1, 3)]}.get(n, [])


def shading_table(counts, masks: bool = False, rank2: bool = False) -> None:
    from vcsampler.optimize import integrands
    rng = np.random.default_rng(11)
    fams = {"edges": integrands.edges(512, rng), "bumps": integrands.bumps(128, rng),
            "rectangles": integrands.rectangles(512, rng)}
    lights = {s: integrands.edges(64 * s, rng) for s in (2, 3, 4, 8)}
    shifts = rng.random((256, 2))
    periodic = {f"{'xy'[a]}-periodic bumps": PeriodicBumps(128, np.random.default_rng([11, a]), a) for a in (0, 1)}
    cols = list(fams) + [f"{s} lights" for s in lights] + list(periodic)
    if masks:
        cols += ["mask: edges plain", "edges blurred", "bumps plain", "bumps blurred"]
    print("\n## Shading candidates under random rotations (shipped / candidate MSE; light selection among S lights)\n")
    print("| n | base set | " + " | ".join(cols) + " |")
    print("|---|---|" + "---|" * len(cols))
    for n in counts:
        ref = None
        for base in shading_candidates(n) + (rank2_lattices(n) if rank2 else []):
            sets = base.sets(shifts)
            mse = [float((integrands.error_table(sets, f).astype(np.float64) ** 2).mean()) for f in fams.values()]
            mse += [strip_mse(sets, s, e) for s, e in lights.items()]
            mse += [p.mse(sets) for p in periodic.values()]
            ref = ref or mse
            cells = [f"{r / m:.2f}" for r, m in zip(ref, mse)]
            if masks:  # independent / set, not shipped / set
                cells += [f"{v:.2f}" for pair in optimised_blur(base, n) for v in pair]
            print(f"| {n} | {base.name} | " + " | ".join(cells) + " |", flush=True)


#: largest loss on any one family that :func:`generator_choice` accepts for a generator with a larger gain
TOLERANCE = 0.95


def generator_families(seed: int = 11):
    """The families of :func:`generator_choice`: edges, bumps, rectangles, pixel-sized disks, light selection
    among 2, 3, 4 and 8 lights, and bumps periodic in either coordinate -- ``{name: mse(sets)}``."""
    from vcsampler.optimize import integrands
    rng = np.random.default_rng(seed)
    fams = {"edges": integrands.edges(512, rng), "bumps": integrands.bumps(128, rng),
            "rectangles": integrands.rectangles(512, rng), "disks": integrands.disks(512, rng)}
    from functools import partial

    def family_mse(fam, sets):
        return float((integrands.error_table(sets, fam).astype(np.float64) ** 2).mean())
    out = {k: partial(family_mse, f) for k, f in fams.items()}
    for lights in (2, 3, 4, 8):
        out[f"{lights} lights"] = partial(strip_mse, lights=lights, edges=integrands.edges(64 * lights, rng))
    for a in (0, 1):
        out[f"{'xy'[a]}-periodic bumps"] = PeriodicBumps(128, np.random.default_rng([seed, a]), a).mse
    return out


def generator_choice(n: int, fams, shifts):
    """``(g0, g, ratios)``: the max-min-distance generator ``g0`` of ``n`` points, and the generator ``g``
    (``<= n/2``, coprime) with the largest geometric-mean gain over ``g0`` across ``fams`` among those whose
    error on every family is at most ``1 / TOLERANCE`` times ``g0``'s (``g0`` itself qualifies); ``ratios``:
    ``g0``'s MSE over ``g``'s per family."""
    import math

    from vcsampler.optimize import bases
    from vcsampler.points.lattice import korobov_generator
    g0 = korobov_generator(n)

    def mses(g):
        sets = bases.lattice_base(n, g).sets(shifts)
        return np.array([f(sets) for f in fams.values()])
    ref = mses(g0)
    best = (0.0, g0, np.ones(len(fams)))
    for g in range(1, n // 2 + 1):
        if math.gcd(g, n) != 1 or min(g, n - g) == min(g0, n - g0):
            continue
        r = ref / mses(g)
        gain = float(np.exp(np.mean(np.log(r))))
        if r.min() >= TOLERANCE and np.log(gain) > best[0]:
            best = (float(np.log(gain)), g, r)
    return g0, best[1], best[2]


def generator_table(counts) -> None:
    fams = generator_families()
    shifts = np.random.default_rng(12).random((256, 2))
    print("\n## Lattice generators: max-min-distance g0 against the measured choice (g0 / g MSE per family)\n")
    print("| n | g0 | g | " + " | ".join(fams) + " | geometric mean |")
    print("|---|---|---|" + "---|" * (len(fams) + 1))
    for n in counts:
        g0, g, r = generator_choice(n, fams, shifts)
        print(f"| {n} | {g0} | {g} | " + " | ".join(f"{v:.2f}" for v in r)
              + f" | {np.exp(np.mean(np.log(r))):.2f} |", flush=True)


def main(argv=None) -> int:
    from vcsampler.validation import arg_int_list
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=arg_int_list(2, 8), default="3,4,5,6,7,8",
                    help="counts of sections 1 (all permutations: n <= 8)")
    ap.add_argument("--shading", default="4,6,8,16,24,32", help="counts of section 3 ('' skips it)")
    ap.add_argument("--only-shading", action="store_true", help="print section 3 only")
    ap.add_argument("--masks", action="store_true",
                    help="section 3: also optimise a mask per candidate and score it on held-out integrands")
    ap.add_argument("--rank2", action="store_true", help="section 3: add rank-2 lattices at 4, 8 and 16 spp")
    ap.add_argument("--generators", default=None,
                    help="print section 4 only, for these counts (comma-separated; ranges a-b)")
    args = ap.parse_args(argv)
    if args.generators:
        from vcsampler.cli.optimize import parse_counts
        try:
            gens = parse_counts(args.generators, "--generators")
        except ValueError as exc:
            ap.error(str(exc))
        generator_table(gens)
        return 0
    try:
        shading = arg_int_list(2, 4096)(args.shading) if args.shading else []
    except Exception as exc:
        ap.error(f"argument --shading: {exc}")
    if args.only_shading:
        shading_table(shading, args.masks, args.rank2)
        return 0
    from vcsampler.optimize import bases, integrands
    rng = np.random.default_rng(7)
    fams = (integrands.edges(256, rng), integrands.bumps(64, rng))
    shifts = np.random.default_rng(8).random((256, 2))
    print("## Plain error under random rotations (independent / set; edges, bumps)\n")
    print("| n | lattice | best Latin set | sigma |")
    print("|---|---|---|---|")
    for n in args.counts:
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
    if shading:
        shading_table(shading, args.masks, args.rank2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
