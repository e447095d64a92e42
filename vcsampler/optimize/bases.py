"""Per-pixel base sets of the optimised rotation masks: which rigid point set a pixel's rotation moves.

A base set is ``n`` points ``P`` and the cell its rotations range over.  A pixel's points are ``P``
moved by its rotation mask value ``u`` in ``[0, 1)^2`` -- translated, ``P + s mod 1`` for a shift ``s``
of the cell, or for a net digitally shifted:

* a rank-1 lattice (:func:`lattice_base`, the default; Korobov generator with the largest minimum
  distance, :mod:`vcsampler.points.lattice`): ``s = (u1 B1 + u2 B2) / n`` over the lattice's
  fundamental cell -- every shift of the lattice once, and the error only at the dual lattice's
  frequencies, which is what makes it so controllable by the masks;
* a Latin set (:func:`latin_base`): points ``((i + 1/2) / n, (sigma(i) + 1/2) / n)`` -- both 1D
  projections perfectly stratified -- rotated over the whole torus, ``s = u``;
* a (0,m,2)-net of ``n = 2^m`` points (:func:`net_base`), moved not by a translation but by a *digital
  shift inside one elementary box*: with ``box = (a, b)``, ``a + b = m``, the pixel's points are
  ``q XOR d`` (bitwise, in 32-bit fixed point) with ``d = (u1 2^-a, u2 2^-b)`` -- a shift whose top
  ``a`` bits of ``x`` and top ``b`` bits of ``y`` are zero, so every point stays in its own
  ``2^-a x 2^-b`` box and moves inside it by a bijection of the box.  A digital shift keeps the net
  property (every elementary interval of area ``1/n`` still holds one point); the net is one Owen
  scramble of the Sobol' net, fixed once, whose bits below the ``m`` scrambled ones differ from point
  to point -- so the shift moves the points of a pixel *differently* inside their boxes (a
  translation moves them all alike).

Every way, with ``u`` uniform on ``[0, 1)^2`` and the point index uniform, every sample is uniform on
the torus: the lattice's ``n`` cell translates tile it; a rotation over the whole torus moves any
point uniformly; for the net, ``d`` is uniform on the box ``[0, 2^-a) x [0, 2^-b)`` of fixed-point
values, XOR with a uniform ``d`` maps point ``q`` to a uniform position of *its* box, and the net's
``n`` boxes of that shape tile the square (one point each: the (0,m,2)-net property, checked by
:meth:`BaseSet.check_tiling`).

Which set a dimension gets (:func:`base_sets`), by measurement (``eval/sampler_level.py``,
``eval/base_sets.py``, the harness study of ``docs/rotations.md``):

* the **film-position dimension** moves the searched net at the powers of two where it integrates
  fresh random edges, smooth bumps and pixel-sized disks better than the set the film would move
  otherwise, under random shifts (:func:`base_sets`): 4 and 16 spp with the default search (at 2 spp
  the net loses on bumps and disks, at 8 and from 32 spp on it loses on disks -- bright sub-pixel
  lights, highlights, out-of-focus disks: with a film net at 8 spp the held-out ``plates`` scene had
  4x the lattice's MSE).  The film's integrands are image edges of every orientation inside the
  pixel, which change from pixel to pixel, so the plain error counts most there: at 4 spp the net's
  is 1.45x below the lattice's and 1.08x below the best other sampler's (``edges 0-1`` of
  ``eval/sampler_level.py``), at 16 spp 1.2x below the lattice's;
* elsewhere the film dimension moves the lattice, or the best Latin set at 4 and 6 spp, where every lattice
  of ``n`` points is degenerate (for ``n = 2, 4, 6`` the only generators coprime to ``n`` are ``1``
  and ``n - 1``: a diagonal line, whose error on edges along it is that of a single point; found by
  exhaustive search over the permutations ``sigma`` for the random-shift error on random edges and
  bumps);
* the **other 2D dimensions** keep the lattice.  Nets would integrate random edges and smooth bumps
  better there too, but the lattice integrates axis-aligned rectangles -- what a renderer's separable
  warps (piecewise-constant 2D distributions, environment-map importance sampling) make of a region
  of their domain -- 1.2-1.4x better at 2-8 spp (``boxes 2-3`` of ``eval/sampler_level.py``), and on
  the scenes lit by an HDR environment map nets in every dimension doubled the MSE at 8 spp
  (``nets="all"``, kept as an option of the study).  Nets searched with rectangles in their score
  (still 1.1-1.3x worse than the lattice on them at 8-32 spp) were no better on the scenes: blurred
  MSE 1.47x on ``envmap`` at 8 spp and 1.29-1.33x on ``bokeh`` at 8-16, 0.92-0.93x on ``soft_shadow``
  and ``dof_motion`` at 16 (64 px, 16 seeds).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..points.lattice import korobov_generator, reduced_basis
from ..points.scramble import owen_scramble
from ..points.sobol import sobol_02

__all__ = ["BaseSet", "lattice_base", "latin_base", "reversed_lattice", "REVERSED_GENERATOR", "net_base", "base_sets",
           "check_nets", "FILM_LATIN", "NET_CANDIDATES", "NET_DIMENSIONS"]

#: Owen scrambles of the Sobol' net the search of :func:`net_base` compares
NET_CANDIDATES = 1024
#: of which the best on a first draw of integrands are re-scored on a larger one
NET_FINALISTS = 64

#: the best Latin permutation sigma for the film-position dimension, where the lattice is degenerate
FILM_LATIN = {4: (0, 2, 3, 1), 6: (0, 2, 4, 1, 5, 3)}


@dataclass(frozen=True)
class BaseSet:
    """``n`` rigid points and their rotation cell.

    ``points``: ``(n, 2)`` float64 in ``[0, 1)``; ``basis``: the integer reduced basis ``B1, B2`` of a
    lattice (units of ``1/n``: rotations over its fundamental cell), or ``None`` (rotations over the
    whole torus); ``name``: what it is (``"lattice g=3"``, ``"latin 0,2,3,1"``, ``"net 2,2 #517"``);
    ``box``: ``(a, b)`` for a net moved by digital shifts inside its ``2^-a x 2^-b`` boxes (``points``
    are then exact 32-bit fractions and ``basis`` is ``None``).
    """

    points: np.ndarray
    basis: tuple | None
    name: str
    box: tuple | None = None

    @property
    def count(self) -> int:
        return int(len(self.points))

    def shifts(self, u) -> np.ndarray:
        """``(V, 2)`` translations of the rotation values ``u`` (``(V, 2)`` in ``[0, 1)^2``); for a net, the
        digital shifts ``d`` as fractions."""
        u = np.asarray(u, dtype=np.float64)
        if self.box is not None:
            return self._digital_shifts(u).astype(np.float64) / 2.0 ** 32
        if self.basis is None:
            return u
        return u @ (np.array(self.basis, dtype=np.float64) / self.count)

    def _digital_shifts(self, u) -> np.ndarray:
        """``(V, 2)`` uint32: ``d = (floor(u1 2^32) >> a, floor(u2 2^32) >> b)``, as the plugin computes it."""
        fixed = np.floor(np.asarray(u, dtype=np.float64) * 2.0 ** 32).astype(np.uint64)
        return (fixed >> np.array(self.box, dtype=np.uint64)).astype(np.uint32)

    def sets(self, u) -> np.ndarray:
        """``(V, n, 2)``: the base set moved by each rotation value of ``u``."""
        if self.box is not None:
            moved = self.fixed_points()[None, :, :] ^ self._digital_shifts(u)[:, None, :]
            return moved.astype(np.float64) / 2.0 ** 32
        return (self.points[None, :, :] + self.shifts(u)[:, None, :]) % 1.0

    def check_tiling(self) -> bool:
        """Whether the translates of the cell the set moves in tile the torus once (what makes every sample
        uniform): for a net, one point in each ``2^-a x 2^-b`` box (digital shifts); for a set with a basis
        (a lattice, a reversed lattice), ``P + cell`` covering every point of the torus exactly once
        (:meth:`_cells_cover_once`: two layouts, any other refused); True for a set rotated over the whole
        torus."""
        if self.box is None and self.basis is None:
            return True
        if self.box is None:
            return self._cells_cover_once()
        a, b = self.box
        q = self.fixed_points().astype(np.uint64)
        cells = ((q[:, 0] >> np.uint64(32 - a)) << np.uint64(b)) | (q[:, 1] >> np.uint64(32 - b))
        return a + b == self.count.bit_length() - 1 and len(np.unique(cells)) == self.count

    def _cells_cover_once(self) -> bool:
        """Whether ``P + {(s1 B1 + s2 B2) / n : s in [0, 1)^2}`` covers every point of the torus exactly once,
        for the two layouts the sets use (any other is refused):

        * ``P`` one coset of the lattice ``L`` spanned by ``B1 / n, B2 / n``, of cell area ``1/n``
          (``|det B| = n``), with ``n`` distinct points: the cell is a fundamental domain of ``L``, whose
          ``n`` points mod ``Z^2`` are the ``n`` translates (a rank-1 lattice);
        * basis ``((1, 0), (0, n))`` -- the cell ``[0, 1/n) x [0, 1)`` -- with the points' ``x`` at one
          offset in distinct strata ``[j/n, (j+1)/n)`` (a reversed lattice)."""
        n, pts = self.count, self.points
        if tuple(map(tuple, self.basis)) == ((1, 0), (0, n)):
            nx = pts[:, 0] * n - pts[0, 0] * n  # the strata's common offset removed
            return bool(np.allclose(nx, np.rint(nx), atol=1e-9)) and len(set(np.rint(nx).astype(np.int64) % n)) == n
        b = np.array(self.basis, dtype=np.float64).T  # columns B1, B2 (units of 1/n)
        if abs(round(float(np.linalg.det(b)))) != n:
            return False
        distinct = len({tuple(v) for v in np.rint(pts * 4 * n).astype(np.int64) % (4 * n)}) == n
        ab = np.linalg.solve(b / n, (pts - pts[:1]).T)
        return bool(distinct and np.allclose(ab, np.rint(ab), atol=1e-9))

    def fixed_points(self) -> np.ndarray:
        """``(n, 2)`` uint32: the points in 32-bit fixed point (``floor(x 2^32)``, exact for these rationals)."""
        n = self.count
        if self.box is not None:  # exact 32-bit fractions
            return np.floor(self.points * 2.0 ** 32).astype(np.uint64).astype(np.uint32)
        if self.basis is not None:  # lattice: (k / n, (k g mod n) / n)
            num = np.rint(self.points * n).astype(np.uint64)
            return ((num << np.uint64(32)) // np.uint64(n)).astype(np.uint32)
        num = np.rint(self.points * 2 * n).astype(np.uint64)  # (2i + 1) / (2n)
        return ((num << np.uint64(32)) // np.uint64(2 * n)).astype(np.uint32)


def lattice_base(n: int, g: int | None = None) -> BaseSet:
    """The Korobov rank-1 lattice of ``n`` points with generator ``g`` (coprime to ``n``; default
    :func:`~vcsampler.points.lattice.korobov_generator`, the largest minimum distance; ``n = 1``: the
    origin, rotated over the whole torus)."""
    if n == 1:
        return BaseSet(np.zeros((1, 2)), None, "point")
    g = korobov_generator(n) if g is None else int(g)
    if math.gcd(g, n) != 1:
        raise ValueError(f"lattice generator g must be coprime to n = {n} (both projections stratified), got {g}")
    k = np.arange(n)
    return BaseSet(np.stack([k / n, (k * g % n) / n], axis=1), reduced_basis(n, g), f"lattice g={g}")


#: the generator of the reversed lattice the plugin may use (at 4 spp: the Latin set 0, 2, 3, 1)
REVERSED_GENERATOR = 3


def reversed_lattice(n: int, g: int = REVERSED_GENERATOR) -> BaseSet:
    """The Korobov lattice with its first coordinate's strata bit-reversed: ``(rev_m(k) / n, {k g / n})``
    for ``n = 2^m`` and odd ``g``, moved like a lattice -- ``x`` inside its stratum ``[0, 1/n)``, ``y`` by a
    full rotation (basis ``((1, 0), (0, n))``).

    A (0,m,2)-net for every odd ``g`` (``k`` with fixed low ``d`` bits -- one ``x`` interval of width
    ``2^-d`` -- has ``k g mod n`` running over every ``y`` interval of width ``2^(d-m)`` once), and the
    points in one dyadic strip of ``x`` are the same construction for ``n / 2^d`` points: light selection
    among ``2^d`` lights (Mitsuba picks the emitter with the first coordinate of the emitter pair) sees a
    net in every strip, where a rank-1 lattice puts the strip's points on a line.  Every sample is
    uniform: the ``n`` points lie one per ``x`` stratum, so ``P + [0, 1/n) x [0, 1)`` tiles the torus once
    (the lattice argument of :mod:`vcsampler.optimize.rotations` with this cell).  The error is 1-periodic
    in the ``y`` rotation but not in the ``x`` one (a shift by ``1/n`` gives another set), unlike a
    lattice's over its cell: what costs it the arrangement on environment-map integrands.
    """
    from ..points.sobol import reverse_bits32
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2 or n & (n - 1) or g % 2 == 0:
        raise ValueError(f"reversed_lattice needs a power-of-two n >= 2 and an odd g, got n={n}, g={g}")
    k = np.arange(n)
    rev = reverse_bits32(k.astype(np.uint32)) / 2.0 ** 32  # rev_m(k) / n
    return BaseSet(np.stack([rev, (k * g % n) / n], axis=1), ((1, 0), (0, int(n))), f"reversed g={g}")


def latin_base(n: int, sigma) -> BaseSet:
    """The Latin set ``((i + 1/2) / n, (sigma(i) + 1/2) / n)``, rotated over the whole torus."""
    s = np.asarray(sigma, dtype=np.int64)
    if s.shape != (n,) or not np.array_equal(np.sort(s), np.arange(n)):
        raise ValueError(f"sigma must be a permutation of 0..{n - 1}, got {tuple(s)}")
    i = np.arange(n)
    return BaseSet(np.stack([(i + 0.5) / n, (s + 0.5) / n], axis=1), None,
                   "latin " + ",".join(str(int(v)) for v in s))


def _random_shift_mse(base: BaseSet, families, shifts) -> list:
    from .integrands import error_table  # numba kernels: only when searching
    sets = base.sets(shifts)
    return [float((error_table(sets, f).astype(np.float64) ** 2).mean()) for f in families]


def _search_families(n: int, seed: int, stage: int = 1):
    """The integrands and random shifts of the net search: stage 1 screens every candidate on 256 edges
    and 64 bumps under 256 shifts; stage 2 re-scores the best on 1024 edges and 128 bumps under 512."""
    from .integrands import bumps, edges
    rng = np.random.default_rng([seed, n, 0xBA5E] if stage == 1 else [seed, n, 0x5EC0])
    e, b, s = (256, 64, 256) if stage == 1 else (1024, 128, 512)
    return (edges(e, rng), bumps(b, rng)), rng.random((s, 2))


def _score(mse) -> float:
    """Search score of ``(edge MSE, bump MSE)``: ``log MSE_edges + log MSE_bumps / 4`` (lower is better)."""
    return float(np.log(mse[0]) + 0.25 * np.log(mse[1]))


@lru_cache(maxsize=32)
def net_base(n: int, candidates: int = NET_CANDIDATES, seed: int = 0) -> BaseSet:
    """The (0,m,2)-net of ``n = 2^m`` points that a digital shift inside its boxes moves best.

    Among ``candidates`` Owen scrambles (:func:`vcsampler.points.scramble.owen_scramble`, drawn from
    ``seed``) of the first ``n`` Sobol' points, the one with the lowest error under uniformly random
    shifts ``d`` on random edges and smooth bumps (the optimiser's families,
    :mod:`vcsampler.optimize.integrands`; score ``log MSE_edges + log MSE_bumps / 4``: edges -- visibility
    -- dominate rendering error): every candidate screened on a small draw, the best
    :data:`NET_FINALISTS` re-scored on a four times larger one (a small draw alone picks by its own noise:
    the edge error of its winner at 16 spp was 12-14 % worse on 3000 held-out edges).  The minimum over fixed
    scrambles is below their average, which is the error of a scramble drawn afresh for every pixel
    (Owen's own randomisation followed by the digital shift, itself an Owen scramble): the search keeps
    what a rigid set can offer the masks.  Boxes ``a = ceil(m / 2)``, ``b = floor(m / 2)``.
    Deterministic in ``(n, candidates, seed)``.
    """
    m = int(n).bit_length() - 1
    if n < 2 or n != 1 << m:
        raise ValueError(f"a net needs a power-of-two sample count >= 2, got {n}")
    box = ((m + 1) // 2, m // 2)
    sobol = sobol_02(n)
    families, shifts = _search_families(n, seed)
    screened = []
    for r in range(int(candidates)):
        q = owen_scramble(sobol, m, np.random.default_rng([seed, n, r, 0x0BE7]))
        cand = BaseSet(q.astype(np.float64) / 2.0 ** 32, None, f"net {box[0]},{box[1]} #{r}", box)
        screened.append((_score(_random_shift_mse(cand, families, shifts)), r, cand))
    screened.sort(key=lambda t: t[:2])
    families, shifts = _search_families(n, seed, 2)
    return min(screened[:NET_FINALISTS], key=lambda t: (_score(_random_shift_mse(t[2], families, shifts)), t[1]))[2]


#: which dimensions get the searched nets (:func:`base_sets`)
NET_DIMENSIONS = ("film", "all", "none")


def check_nets(nets) -> str:
    """``nets`` if it is one of :data:`NET_DIMENSIONS`, else ValueError naming the choices."""
    if nets not in NET_DIMENSIONS:
        raise ValueError(f"nets must be one of {', '.join(map(repr, NET_DIMENSIONS))}, got {nets!r}")
    return nets


def _offer_families(n: int, seed: int):
    """Fresh integrands for the offer test of :func:`base_sets` (not those the search picked its net by):
    1024 random edges, 128 bumps and 1024 disks of radius 0.1-0.6 -- small lights, highlights and
    out-of-focus disks about the size of a pixel -- under 512 random shifts."""
    from .integrands import bumps, disks, edges
    rng = np.random.default_rng([seed, n, 0x0FFE])
    return (edges(1024, rng), bumps(128, rng), disks(1024, rng)), rng.random((512, 2))


@lru_cache(maxsize=64)
def base_sets(n: int, film_latin: bool = True, nets: str = "film", candidates: int = NET_CANDIDATES,
              seed: int = 0) -> tuple[BaseSet, BaseSet]:
    """``(film, shading)``: the base set of the film-position dimension and of the other 2D dimensions.

    The lattice, or at 4 and 6 spp with ``film_latin`` the best Latin set for the film dimension, except
    at powers of two, where the searched net (:func:`net_base`) replaces that set when it integrates
    fresh random edges, smooth bumps *and* pixel-sized disks better than it under random shifts
    (:func:`_offer_families`) -- for the film dimension (``nets="film"``, the default), for every
    dimension (``"all"``) or none (``"none"``).  With the defaults the net is offered at 4 and 16 spp:
    at 2 spp it is worse on bumps and disks, at 8 and from 32 spp on worse on disks (and from 32 on
    edges).  The disks stand for what the held-out scene ``plates`` (a sub-pixel spherical light) showed:
    there a film net at 8 spp had 4x the lattice's MSE.
    """
    check_nets(nets)
    lattice = lattice_base(n)
    film = latin_base(n, FILM_LATIN[n]) if film_latin and n in FILM_LATIN else lattice
    if nets != "none" and n >= 2 and n & (n - 1) == 0:
        net = net_base(n, candidates, seed)
        families, shifts = _offer_families(n, seed)
        mse_net = _random_shift_mse(net, families, shifts)

        def beats(other):  # lower error on every family
            return all(a < b for a, b in zip(mse_net, _random_shift_mse(other, families, shifts)))
        net_film = beats(film)
        net_shading = nets == "all" and (net_film if film is lattice else beats(lattice))
        return (net if net_film else film), (net if net_shading else lattice)
    return film, lattice
