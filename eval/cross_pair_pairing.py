"""How the samples of two 2D dimensions of one pixel should be paired: random padding or a lattice pairing.

The ``vcsampler`` plugin pairs the points of different dimensions of a pixel at random (a Kensler
permutation per dimension and pixel, plus a uniform cyclic offset: padding, Kollig and Keller 2002).
For a rank-1 lattice ``P(k) = (k/n, {k g/n})`` in both dimensions the alternative keeps the lattice
structure across them: sample ``j`` takes point ``k_A = j`` in pair A and ``k_B = (m j + c) mod n`` in pair
B, so the four coordinates form a shifted rank-1 lattice of generating vector ``(1, g, m, m g)`` and
every cross projection ``(x_A, x_B)`` is a lattice too (each sample stays exactly uniform: the shifts
are).  This script measures the plain MSE of products ``f(x_A) g(x_B)`` of two random edges (half-planes
through a random point, clipped to a box of side 0.7 on the torus) under independent uniform shifts of
both pairs, for random padding and for every multiplier ``m`` coprime to ``n``, on the lattice that the
shipped rotation set moves in the shading dimensions.  Printed: random / lattice pairing (higher:
the lattice pairing is better).  A chain of pairs ``A, B, C`` pairs ``A`` with ``C`` by ``m^2``, ``A`` with
``D`` by ``m^3``: the multipliers' powers matter as much as ``m``, so each count's line ends with the best
multiplier's worst ratio over ``m, m^2, m^3`` (pairs one to three dimensions apart).

Run: ``python eval/cross_pair_pairing.py [--counts 8,16,32] [--edges 80] [--shifts 600] [--seed 1]``
(ten seconds).
"""
from __future__ import annotations

import argparse
import math

import numpy as np


def _edges(count, rng):
    theta = rng.uniform(0, 2 * np.pi, count)
    return np.stack([np.cos(theta), np.sin(theta)], 1), rng.uniform(0, 1, (count, 2))


def _values(x, normals, points):
    """``(F, N)`` values of the F clipped edges at the ``(N, 2)`` torus points ``x``."""
    d = (x[None, :, :] - points[:, None, :] + 0.5) % 1.0 - 0.5
    return ((np.einsum("fnk,fk->fn", d, normals) > 0) & (np.abs(d).max(-1) < 0.35)).astype(float)


def pairing_errors(points, multipliers, edges=80, shifts=150, seed=1):
    """MSE per pairing (``"random"`` and each multiplier) of products of two random clipped edges."""
    rng = np.random.default_rng(seed)
    n = len(points)
    na, pa = _edges(edges, rng)
    nb, pb = _edges(edges, rng)
    q = rng.uniform(0, 1, (100_000, 2))
    ref = _values(q, na, pa).mean(1) * _values(q, nb, pb).mean(1)
    names = ["random"] + [f"m = {m}" for m in multipliers]
    err = dict.fromkeys(names, 0.0)
    for _ in range(shifts):
        sa, sb = rng.uniform(0, 1, 2), rng.uniform(0, 1, 2)
        fa = _values((points + sa) % 1, na, pa)
        for name in names:
            if name == "random":
                perm = rng.permutation(n)
            else:
                perm = (np.arange(n) * int(name[4:]) + rng.integers(n)) % n
            fb = _values((points[perm] + sb) % 1, nb, pb)
            err[name] += float(np.mean(((fa * fb).mean(1) - ref) ** 2))
    return {k: v / shifts for k, v in err.items()}


def main(argv=None) -> int:
    from vcsampler.validation import arg_int, arg_int_list
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=arg_int_list(2, 4096), default="8,16,32")
    ap.add_argument("--edges", type=arg_int(1), default=80)
    ap.add_argument("--shifts", type=arg_int(1), default=600)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    from vcsampler.optimize.rotations import default_rotations
    rset = default_rotations()
    print("random padding / lattice pairing, plain MSE of products of two clipped edges (higher: lattice "
          "pairing better)")
    for n in args.counts:
        shading = rset.get(n).shading
        mults = [m for m in range(1, n) if math.gcd(m, n) == 1]
        e = pairing_errors(np.asarray(shading.points), mults, args.edges, args.shifts, args.seed)
        ratio = {int(k[4:]): e["random"] / v for k, v in e.items() if k != "random"}
        row = " ".join(f"{m}:{r:.2f}" for m, r in ratio.items())
        chain = {m: min(ratio[pow(m, a, n)] for a in (1, 2, 3)) for m in mults}
        best = max(chain, key=chain.get)
        print(f"n = {n} ({shading.name}): m:ratio {row}; the worst of m, m^2, m^3 at its best: "
              f"{chain[best]:.2f} (m = {best})", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
