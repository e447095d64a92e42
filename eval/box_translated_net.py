"""A film net moved by translations inside its elementary boxes, against the digital shift it ships with.

The film dimension at 4 and 16 spp moves a searched (0,m,2)-net by digital shifts: the mask value
gives ``d = (u1 2^-a, u2 2^-b)`` and the points become ``q xor d`` (docs/rotations.md, "Design").  The
alternative measured here moves every point by the same translation *inside its own box*,
``q' = o(q) + ((q - o(q) + d) mod (2^-a, 2^-b))`` with ``o(q)`` the origin of the ``2^-a x 2^-b`` box of
``q``: the set stays a (0,m,2)-net (one point per box), and with ``d`` uniform on the box each point is
uniform on its box, so every sample stays uniform (the boxes tile the square).  The translation is
smoother in ``d`` than xor (one seam per point instead of a change at every bit), which might let the
masks arrange the error better.

Printed for one count (default 16): the plain MSE of each move under random values on held-out edges,
bumps and pixel-sized disks, and the blurred energy (1 px Gaussian) of a film mask annealed for each
move, as the optimiser trains mask 0, on held-out integrands that all pixels share -- with the
lattice's for scale.

    python eval/box_translated_net.py [--count 16] [--iterations 2000000]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from vcsampler.optimize import anneal, integrands  # noqa: E402
from vcsampler.optimize import rotations as R  # noqa: E402


def box_translated(base, u) -> np.ndarray:
    """``(V, n, 2)``: the net ``base`` (with ``base.box = (a, b)``) with each point translated by
    ``d = (u1 2^-a, u2 2^-b)`` inside its own box, modulo the box."""
    a, b = base.box
    size = np.array([2.0 ** -a, 2.0 ** -b])
    origin = np.floor(base.points / size) * size
    d = np.asarray(u, dtype=np.float64) * size
    return origin[None] + ((base.points - origin)[None] + d[:, None]) % size


def _grid(side: int) -> np.ndarray:
    v = np.arange(side * side)
    return (np.stack([v // side, v % side], axis=1) + 0.5) / side


def main(argv=None) -> dict:
    from vcsampler.validation import arg_int
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--count", type=arg_int(2, 4096), default=16, help="sample count whose film net is moved (4 or 16)")
    p.add_argument("--iterations", type=int, default=None,
                   help="annealing proposals per mask (default: the optimiser's)")
    args = p.parse_args(argv)
    cfg = R.TrainingConfig() if args.iterations is None else R.TrainingConfig(iterations=args.iterations)
    film, _ = R.count_bases(args.count, cfg)
    if film.box is None:
        raise SystemExit(f"--count {args.count}: the film set there is {film.name}, not a net")
    lattice = R.lattice_base(args.count)
    moves = {"digital shift (shipped)": film.sets, "box translation": lambda u: box_translated(film, u),
             "lattice": lattice.sets}
    rng = np.random.default_rng(12345)
    held = {"edges": integrands.edges(512, rng), "bumps": integrands.bumps(128, rng),
            "disks": integrands.disks(256, rng)}
    values = rng.random((512, 2))
    print(f"{args.count} spp, film net {film.name}; plain MSE under random values:")
    out = {}
    for name, sets in moves.items():
        mse = {k: float(np.mean(integrands.error_table(sets(values), f) ** 2)) for k, f in held.items()}
        out[name] = {"plain": mse}
        print(f"  {name:24s} " + "  ".join(f"{k} {v:.3e}" for k, v in mse.items()))
    fams = R._families(args.count, 0, cfg)
    kinds = np.concatenate([np.full(len(f), f.kernel) for f in fams])
    rng2 = np.random.default_rng([cfg.seed, args.count, 0, 0xC0DE])
    hfams = [integrands.edges(256, rng2), integrands.bumps(64, rng2)]
    hkinds = np.concatenate([np.full(len(f), f.kernel) for f in hfams])
    print("blurred energy of an annealed film mask on 256 held-out edges and 64 bumps shared by all pixels:")
    for name, sets_of in moves.items():
        t0 = time.perf_counter()
        sets = sets_of(_grid(cfg.side))
        table = np.concatenate([integrands.error_table(sets, f) for f in fams], axis=1)
        a0 = R.initial_assignment(cfg.side, cfg.seed)
        a, _, _, _ = anneal.swap_optimize(table, kinds, a0, cfg.side, sigma=cfg.sigma, iterations=cfg.iterations,
                                          radius=cfg.radius, tau=cfg.tau, seed=cfg.seed * 7919 + args.count * 31)
        held_table = np.concatenate([integrands.error_table(sets, f) for f in hfams], axis=1)
        out[name]["heldout"] = e = float(anneal.energy(held_table, hkinds, a.ravel(), cfg.side, cfg.sigma))
        print(f"  {name:24s} {e:.4g}  ({time.perf_counter() - t0:.1f} s)")
    return out


if __name__ == "__main__":
    main()
