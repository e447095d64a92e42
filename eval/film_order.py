"""Which film points a shading dimension's strata pair with: the padding group and the film net's order.

The plugin pairs the strata of two dimensions of a pixel through ``k_d = perm_d(j) + c_d (mod n)``
(``vcsampler.samplers.vcsampler._stratum_index``): ``perm_d`` is Kensler's hash-based permutation,
which for ``n`` a power of two reaches only some of the ``n!`` permutations -- at ``n = 4`` 8 of 24 --,
and the pairing of two dimensions, ``k_0 = perm_0(perm_1^-1(k_1 - c_1)) + c_0``, is always one of the 8
symmetries of the cycle ``0-1-2-3`` (a rotation or reflection; checked numerically): consecutive
indices stay consecutive and the pairs ``{0, 2}``, ``{1, 3}`` stay pairs.  Which film points a
light-selection strip of the shading pair meets (``x < 1/2``: the lattice's consecutive points, the
reversed lattice's points ``{0, 2}`` or ``{1, 3}``) is therefore fixed by the film net's point order,
not random.

This script prints how many permutations the padding reaches for ``n = 2 .. 16`` and the quadrants of
the shipped 4-spp film net in index order, and writes a rotation file whose 4-spp film net lists the
same points in the order ``0, 2, 1, 3`` (the same set and masks: only the pairing changes; its pairs
``{0, 2}``, ``{1, 3}`` become diagonal).  Render with ``rotation_masks=FILE`` to compare.

    python eval/film_order.py [-o reordered.npz]
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from vcsampler.optimize import default_rotations  # noqa: E402
from vcsampler.optimize.bases import BaseSet  # noqa: E402
from vcsampler.optimize.rotations import RotationSet  # noqa: E402
from vcsampler.samplers import hashing  # noqa: E402

ORDER = (0, 2, 1, 3)


def reachable_permutations(n: int, keys: int = 200_000) -> int:
    """How many distinct permutations of ``0..n-1`` ``hashing.permute_pow2`` gives over ``keys`` keys."""
    seeds = (np.arange(keys, dtype=np.uint64) * np.uint64(2654435761) % np.uint64(2 ** 32)).astype(np.uint32)
    perms = np.stack([hashing.permute_pow2(np.full(seeds.shape, j, np.uint32), n, seeds) for j in range(n)], 1)
    return len(np.unique(perms, axis=0))


def reordered(order=ORDER) -> RotationSet:
    """The shipped set with the 4-spp film net's points in ``order``."""
    rs = default_rotations()
    m = rs.get(4)
    f = m.film
    film = BaseSet(f.points[list(order)], f.basis, f"{f.name} order {','.join(map(str, order))}", f.box)
    by = dict(rs.by_count)
    by[4] = dataclasses.replace(m, film=film).check()
    return RotationSet(rs.config, by)


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", default=None, help="write the reordered rotation file here (.npz)")
    args = p.parse_args(argv)
    counts = {n: reachable_permutations(n) for n in (2, 4, 8, 16)}
    for n, c in counts.items():
        print(f"n = {n:2d}: the padding reaches {c} of {math.factorial(n)} permutations")
    film = default_rotations().get(4).film
    quads = [tuple(int(v) for v in q) for q in (film.points >= 0.5)]
    print(f"4-spp film net {film.name}: quadrants (x >= 1/2, y >= 1/2) of points 0..3: {quads}")
    if args.output:
        print(f"wrote {reordered().save(args.output)}")
    return {"reachable": counts, "quadrants": quads}


if __name__ == "__main__":
    main()
