"""Per-pixel base sets of the optimised rotation masks: which rigid point set a pixel's rotation moves.

A base set is ``n`` points ``P`` and the cell its rotations range over.  A pixel's points are
``P + s mod 1`` for a shift ``s`` of that cell, chosen by its rotation mask value ``u`` in ``[0, 1)^2``:

* a rank-1 lattice (:func:`lattice_base`, the default; Korobov generator with the largest minimum
  distance, :mod:`vcsampler.points.lattice`): ``s = (u1 B1 + u2 B2) / n`` over the lattice's
  fundamental cell -- every shift of the lattice once, and the error only at the dual lattice's
  frequencies, which is what makes it so controllable by the masks;
* a Latin set (:func:`latin_base`): points ``((i + 1/2) / n, (sigma(i) + 1/2) / n)`` -- both 1D
  projections perfectly stratified -- rotated over the whole torus, ``s = u``.

Either way, with ``u`` uniform on ``[0, 1)^2`` and the point index uniform, every sample is uniform on
the torus (the lattice's ``n`` cell translates tile it; a rotation over the whole torus moves any
point uniformly).

Which set a dimension gets (:func:`base_sets`): the lattice, except where every lattice of ``n``
points is degenerate.  For ``n = 2, 4, 6`` the only generators coprime to ``n`` are ``1`` and
``n - 1``: the lattice is a diagonal line, whose error on edges along it is that of a single point
(plain MSE on random edges 1.9-2.2x below independent's at ``n = 4, 6`` against 2.3-3.2x for the best
Latin sets, ``eval/base_sets.py``).  The film-position dimension, whose integrands change from pixel
to pixel with the image (so that the plain error counts more than the screen-space gain), gets the
best Latin set at ``n = 4`` and ``6`` instead, found by exhaustive search over the permutations
``sigma`` for the random-shift error on random edges and bumps.  The shading dimensions keep the
lattice: with the masks optimised, its blurred error on the same held-out integrands stays lower
(``eval/base_sets.py``).  (For ``n = 2`` the Latin sets are the lattice.)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..points.lattice import korobov_generator, reduced_basis

__all__ = ["BaseSet", "lattice_base", "latin_base", "base_sets", "FILM_LATIN"]

#: the best Latin permutation sigma for the film-position dimension, where the lattice is degenerate
FILM_LATIN = {4: (0, 2, 3, 1), 6: (0, 2, 4, 1, 5, 3)}


@dataclass(frozen=True)
class BaseSet:
    """``n`` rigid points and their rotation cell.

    ``points``: ``(n, 2)`` float64 in ``[0, 1)``; ``basis``: the integer reduced basis ``B1, B2`` of a
    lattice (units of ``1/n``: rotations over its fundamental cell), or ``None`` (rotations over the
    whole torus); ``name``: what it is (``"lattice g=3"``, ``"latin 0,2,3,1"``).
    """

    points: np.ndarray
    basis: tuple | None
    name: str

    @property
    def count(self) -> int:
        return int(len(self.points))

    def shifts(self, u) -> np.ndarray:
        """``(V, 2)`` shifts of the rotation values ``u`` (``(V, 2)`` in ``[0, 1)^2``)."""
        u = np.asarray(u, dtype=np.float64)
        if self.basis is None:
            return u
        return u @ (np.array(self.basis, dtype=np.float64) / self.count)

    def sets(self, u) -> np.ndarray:
        """``(V, n, 2)``: the base set moved by each rotation value of ``u``."""
        return (self.points[None, :, :] + self.shifts(u)[:, None, :]) % 1.0

    def fixed_points(self) -> np.ndarray:
        """``(n, 2)`` uint32: the points in 32-bit fixed point (``floor(x 2^32)``, exact for these rationals)."""
        n = self.count
        if self.basis is not None:  # lattice: (k / n, (k g mod n) / n)
            num = np.rint(self.points * n).astype(np.uint64)
            return ((num << np.uint64(32)) // np.uint64(n)).astype(np.uint32)
        num = np.rint(self.points * 2 * n).astype(np.uint64)  # (2i + 1) / (2n)
        return ((num << np.uint64(32)) // np.uint64(2 * n)).astype(np.uint32)


def lattice_base(n: int) -> BaseSet:
    """The Korobov rank-1 lattice of ``n`` points (``n = 1``: the origin, rotated over the whole torus)."""
    if n == 1:
        return BaseSet(np.zeros((1, 2)), None, "point")
    g = korobov_generator(n)
    k = np.arange(n)
    return BaseSet(np.stack([k / n, (k * g % n) / n], axis=1), reduced_basis(n, g), f"lattice g={g}")


def latin_base(n: int, sigma) -> BaseSet:
    """The Latin set ``((i + 1/2) / n, (sigma(i) + 1/2) / n)``, rotated over the whole torus."""
    s = np.asarray(sigma, dtype=np.int64)
    if s.shape != (n,) or not np.array_equal(np.sort(s), np.arange(n)):
        raise ValueError(f"sigma must be a permutation of 0..{n - 1}, got {tuple(s)}")
    i = np.arange(n)
    return BaseSet(np.stack([(i + 0.5) / n, (s + 0.5) / n], axis=1), None,
                   "latin " + ",".join(str(int(v)) for v in s))


def base_sets(n: int, film_latin: bool = True) -> tuple[BaseSet, BaseSet]:
    """``(film, shading)``: the base set of the film-position dimension and of the other 2D dimensions
    (``film_latin=False``: the lattice for the film dimension too)."""
    shading = lattice_base(n)
    film = latin_base(n, FILM_LATIN[n]) if film_latin and n in FILM_LATIN else shading
    return film, shading
