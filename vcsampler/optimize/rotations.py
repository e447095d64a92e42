"""Optimised rotation masks: per-pixel shifts of a rigid base set whose integration error is blue noise on screen.

What a mask is
--------------
The ``vcsampler`` plugin gives pixel ``p`` of a 2D dimension a rigid base set of ``n`` points
(:mod:`vcsampler.optimize.bases`) moved by its rotation value ``u(p) = (u1, u2)`` in ``[0, 1)^2``:

* a rank-1 lattice ``L_n`` (:mod:`vcsampler.points.lattice`), Cranley-Patterson-rotated by a shift
  inside one lattice cell, ``s(p) = (u1 B1 + u2 B2) / n`` with ``B1, B2`` the lattice's reduced basis;
* at powers of two where it measures better, a (0,m,2)-net ``Q`` moved by the digital shift
  ``d(p) = (u1 2^-a, u2 2^-b)`` (xor in 32-bit fixed point) inside its ``2^-a x 2^-b`` boxes;
* a Latin set rotated over the whole torus, ``s(p) = u`` (the film dimension at 6 spp);
* the reversed lattice ``(rev(k)/n, {k g/n})`` (:func:`~vcsampler.optimize.bases.reversed_lattice`),
  moved like a lattice with the basis ``B1 = (1, 0), B2 = (0, n)``: ``x`` inside its stratum by
  ``u1 / n``, ``y`` by a full rotation ``u2`` -- masks of their own (``cfg.reversed_counts``) for the
  dimensions after the film's, which the plugin's ``shading_set`` uses in scenes without image-sampling
  emitters.

A rotation mask of side ``M`` is a permutation ``a`` of the ``M^2`` cells of the grid
``{((i + 1/2) / M, (j + 1/2) / M)}`` of ``(u1, u2)`` values over an ``M x M`` torus of pixels (value
``v`` is cell ``(i, j) = (v // M, v mod M)``).  The sampler reads it tiled over the screen under a
random toroidal offset and adds a uniform jitter inside the value's grid cell.

Why every sample stays exactly uniform (unbiasedness)
-----------------------------------------------------
Let the offset ``o`` be uniform on the ``M^2`` positions and the jitter ``xi`` uniform on ``[0, 1)^2``,
independent.  (The plugin's offset is :func:`~vcsampler.samplers.hashing.offset_index` of the pass's
offset counter, a bijection of the counter modulo ``M^2`` for every dimension key: a counter uniform
modulo ``M^2`` -- a uniformly random ``seed`` property, or ``M^2`` consecutive values of any one input,
see :func:`~vcsampler.samplers.hashing.offset_state` -- gives an exactly uniform offset, so each value
of the mask is drawn exactly as often.  The jitter is a hash of the dimension's key, not of the
counter: uniform and independent of the offset as far as the hash is a random function.)  For a
fixed pixel ``p`` the value ``a(p + o)`` is then uniform on ``0 .. M^2 - 1`` because
``a`` is a *permutation* (every value sits on exactly one position), so ``(u1, u2) = ((i, j) + xi) / M``
is uniform on ``[0, 1)^2``.  Sample ``j`` of the pixel is base point ``k`` of a stratum index that is
uniform on ``0 .. n-1`` and independent of ``u`` (a cyclic offset hashed from the dimension and
pixel), moved by ``u``:

* lattice: ``s(p)`` is uniform on the lattice's fundamental cell (the parallelogram spanned by
  ``B1 / n, B2 / n``, area ``1 / n``; the map ``u -> s`` is linear with constant Jacobian), and the
  ``n`` translates of the cell by the lattice points tile the torus;
* reversed lattice: the same with the cell ``[0, 1/n) x [0, 1)``, whose translates by the points tile
  the torus because the points lie one in each stratum ``[j/n, (j+1)/n)`` of ``x`` (checked with the
  lattices' tiling by :meth:`~vcsampler.optimize.bases.BaseSet.check_tiling`);
* net: ``d(p)`` is uniform on the fixed-point values of the box ``[0, 2^-a) x [0, 2^-b)``; xor with it
  is a bijection of the box containing ``q_k`` (it leaves the top ``a`` and ``b`` bits alone), so
  ``q_k xor d`` is uniform on that box, and the net's points lie one in each of the ``n`` boxes of
  that shape, which tile the square (:meth:`~vcsampler.optimize.bases.BaseSet.check_tiling`);
* Latin set rotated over the torus: any point plus a uniform shift is uniform.

So every sample is uniform on ``[0, 1)^2`` and every estimate is unbiased, whatever the permutation.
The optimiser only ever *swaps* values (:mod:`.anneal`), so every mask it produces is a permutation;
:meth:`RotationMasks.check` verifies it, and every base set's tiling, on every load.

What the optimisation does
--------------------------
Because the pixel's point set depends only on its value, the error of any integrand ``f`` is a table
``T[v, f]`` over the values (:func:`vcsampler.optimize.integrands.error_table`).  The masks are
optimised, starting from the void-and-cluster rank mask (the paper's stochastic dither array: the
initial assignment is its ranks, see :func:`initial_assignment`), for the expected squared error
after a Gaussian screen-space filter of ``sigma`` pixels over a training family (Heitz et al. 2019;
the filter-adapted loss of Donnelly et al. 2024, "FAST"): random edges and smooth bumps in every
mask; in mask 0, read by the film-position dimension, also the horizontal and vertical image edges,
which every pixel of a row (column) sees alike and which are scored along the row (column); in
masks ``1 .. K-1``, which serve the other 2D dimensions (lens, time, the BSDF and emitter pairs of each
bounce), also light selections (:func:`vcsampler.optimize.integrands.staircases`: functions of the first
coordinate alone, constant on ``S`` strips -- the emitter selection of a scene whose lights are points,
spots or suns, where only which light a sample picks counts).  Each mask is trained on its own draw of
integrands.  Sample counts are optimised separately:
the base set and hence the error table depend on ``n``.

The 1D dimensions can get 1D masks the same way (``masks_1d``, :func:`strata_sets`): a permutation of
the ``M^2`` levels ``u = (v + jitter) / M^2`` that rotate the stratified set ``(k + u) / n`` inside its
strata, started from the void-and-cluster rank mask itself and trained on 1D steps at stratified
levels and smooth waves (:func:`vcsampler.optimize.integrands.steps_1d`,
:func:`~vcsampler.optimize.integrands.waves_1d`).  Uniformity follows as for the rank mask: a
permutation under a uniform offset gives a uniform level.  The shipped set has none: on held-out 1D
steps -- the discrete choices of Russian roulette, lobe and light selection -- the rank mask, blue at
every threshold by construction, keeps a 7-15 % lower blurred error than the optimised 1D masks (6-8 %
even when they train on steps alone), which win by 1.2-2.6x on smooth 1D integrands only
(``eval/one_d_masks.py``; ``docs/rotations.md``).
"""
from __future__ import annotations

import json
import time
import zipfile
from contextlib import ExitStack
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..interrupt import Pool
from ..io import atomic_write
from ..validation import check_seed
from . import anneal, integrands
from .bases import NET_CANDIDATES, BaseSet, base_sets, check_nets, lattice_base, reversed_lattice

__all__ = ["TrainingConfig", "RotationMasks", "RotationSet", "DEFAULT_COUNTS", "value_sets", "lattice_sets",
           "initial_assignment", "optimize_count", "optimize_rotations", "default_rotations",
           "load_rotations", "RotationFileError"]

FORMAT_VERSION = 4
#: older formats still read (format 2: no nets; 3: no reversed lattices)
READABLE_FORMATS = (2, 3, 4)
#: sample counts of the shipped set: every count up to 64 (any count works with the lattice) and the
#: powers of two up to 256
DEFAULT_COUNTS = tuple(range(1, 65)) + (128, 256)
MAX_COUNT = 4096
DATA_FILE = "rotations.npz"


#: the largest training seed (the annealer derives 64-bit seeds from it) and energy filter width (pixels)
MAX_SEED, MAX_SIGMA = (1 << 32) - 1, 8.0


class RotationFileError(ValueError):
    """A rotation-mask file that is truncated, foreign, of another version, or holds a non-permutation."""


@dataclass(frozen=True)
class TrainingConfig:
    """How a set of rotation masks is optimised (the defaults made the shipped set)."""

    side: int = 64                #: mask side M (a power of two): M^2 values per mask
    masks: int = 4                #: masks per sample count: 0 = film position, 1.. = other 2D dimensions
    sigma: float = 1.0            #: screen-space Gaussian of the energy, pixels
    iterations: int = 2_000_000   #: proposed swaps per mask
    edges: int = 160              #: random edges per mask
    bumps: int = 48               #: smooth bumps per mask
    bump_weight: float = 3.0      #: weight of the bumps' errors
    axis_steps: int = 48          #: horizontal and (as many) vertical image edges, mask 0 only
    axis_weight: float = 2.0      #: weight of their errors
    diagonal_steps: int = 0       #: diagonal image edges each way (x - y and x + y), mask 0 only, weight
    #:                               axis_weight (0: none, the shipped set)
    staircases: int = 64          #: light selections (integrands.staircases) in every mask but the film's
    staircase_weight: float = 2.0  #: weight of their errors
    tau: float = 0.1              #: initial annealing temperature / mean |dE|
    radius: int = 6               #: largest offset of a proposed swap, pixels
    seed: int = 0                 #: seeds the integrands, the initial void-and-cluster masks, the search
    film_latin: bool = True       #: Latin base sets for the film dimension where lattices are degenerate
    nets: str = "film"            #: dimensions that move searched (0,m,2)-nets where they beat the lattice:
    #:                               "film" (position), "all", "none"
    net_candidates: int = NET_CANDIDATES  #: Owen scrambles the net search compares
    net_check: bool = False       #: keep a film net only where its optimised mask also has the lower
    #:                               held-out blurred energy (off: the harness measured it rejecting the
    #:                               net at 16 spp, where the scenes gain from it)
    masks_1d: int = 0             #: 1D masks per count (0: the 1D dimensions read the rank mask)
    reversed_counts: tuple = (4,)  #: counts whose shading masks are also made for the reversed lattice
    #:                               (bases.reversed_lattice; the plugin's shading_set)
    iterations_1d: int = 1_000_000  #: proposed swaps per 1D mask
    steps_1d: int = 256           #: 1D steps per 1D mask, at stratified levels
    waves_1d: int = 32            #: smooth 1D waves per 1D mask

    def __post_init__(self):
        side = self.side
        if isinstance(side, bool) or not isinstance(side, int) or side < 8 or side > 256 or side & (side - 1):
            raise ValueError(f"side must be a power of two in [8, 256], got {side!r}")
        for name, lo in (("masks", 1), ("iterations", 0), ("edges", 0), ("bumps", 0), ("axis_steps", 0),
                         ("diagonal_steps", 0), ("staircases", 0),
                         ("radius", 1), ("net_candidates", 1), ("masks_1d", 0), ("iterations_1d", 0), ("steps_1d", 0),
                         ("waves_1d", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"{name} must be an integer >= {lo}, got {v!r}")
        if self.radius >= side:
            raise ValueError(f"radius must be below side ({side}), got {self.radius}")
        for name in ("sigma", "bump_weight", "axis_weight", "staircase_weight", "tau"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0 \
                    or (name == "sigma" and v == 0):
                raise ValueError(f"{name} must be a finite number {'> 0' if name == 'sigma' else '>= 0'}, "
                                 f"got {v!r}")
        for name in ("film_latin", "net_check"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if self.sigma > MAX_SIGMA:  # the energy's kernel grows as sigma^2 (sigma 100 did not finish)
            raise ValueError(f"sigma must be at most {MAX_SIGMA} pixels, got {self.sigma!r}")
        check_nets(self.nets)
        rc = self.reversed_counts
        if isinstance(rc, (list, tuple)):
            object.__setattr__(self, "reversed_counts", tuple(rc))
        if not isinstance(rc, (list, tuple)) or any(isinstance(n, bool) or not isinstance(n, int) or n < 4
                                                    or n & (n - 1) for n in rc):
            raise ValueError(f"reversed_counts must be powers of two >= 4, got {rc!r}")
        if self.edges + self.bumps == 0:
            raise ValueError("edges + bumps must be at least 1 (the masks need integrands to train on)")
        if self.masks_1d and self.steps_1d + self.waves_1d == 0:
            raise ValueError("steps_1d + waves_1d must be at least 1 when masks_1d > 0")
        check_seed(self.seed)
        if self.seed > MAX_SEED:  # the annealer's seeds are derived from it in 64-bit integers
            raise ValueError(f"seed must be an integer in [0, {MAX_SEED}], got {self.seed!r}")


def _check_count(n) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_COUNT:
        raise ValueError(f"sample count must be an integer in [1, {MAX_COUNT}], got {n!r}")
    return int(n)


@dataclass(frozen=True)
class RotationMasks:
    """The optimised masks of one sample count ``count``: ``values[k]`` is mask ``k`` (``side x side``);
    mask 0 moves the ``film`` base set, the others the ``shading`` one (:mod:`vcsampler.optimize.bases`)."""

    count: int
    values: np.ndarray = field(repr=False)
    film: BaseSet = field(repr=False, default=None)
    shading: BaseSet = field(repr=False, default=None)
    #: ``(K1, side, side)`` permutations of ``0 .. side^2 - 1``: the 1D dimensions' masks (levels
    #: ``(v + jitter) / side^2`` rotating the stratified set ``(k + u) / n``), or None
    values_1d: np.ndarray | None = field(repr=False, default=None)
    #: the reversed lattice (:func:`~vcsampler.optimize.bases.reversed_lattice`) and ``(K - 1, side, side)``
    #: masks of its own for the dimensions past the film's, or None: what the plugin's ``shading_set``
    #: moves instead of ``shading`` where it chooses the reversed lattice
    reversed: BaseSet | None = field(repr=False, default=None)
    values_reversed: np.ndarray | None = field(repr=False, default=None)

    @property
    def side(self) -> int:
        return int(self.values.shape[1])

    @property
    def masks(self) -> int:
        return int(self.values.shape[0])

    def base(self, k: int) -> BaseSet:
        """The base set mask ``k`` moves."""
        return self.film if k == 0 else self.shading

    def with_reversed(self) -> RotationMasks:
        """These masks with the reversed lattice and its masks in place of the shading set and masks 1..K-1
        (``self`` when there is none)."""
        if self.reversed is None:
            return self
        values = np.concatenate([np.asarray(self.values[:1]), np.asarray(self.values_reversed)])
        return RotationMasks(self.count, values, self.film, self.reversed, self.values_1d)

    def check(self) -> RotationMasks:
        """Raise :class:`RotationFileError` unless every mask is a permutation of ``0 .. side^2 - 1`` and
        every base set has ``count`` points in ``[0, 1)^2`` whose cells tile the torus."""
        v = np.asarray(self.values)
        if v.ndim != 3 or v.shape[1] != v.shape[2] or v.shape[0] < 1:
            raise RotationFileError(f"rotation masks for {self.count} spp: expected (K, M, M), got {v.shape}")
        m2 = v.shape[1] * v.shape[2]
        stacks = [("", v)] + ([("1D ", np.asarray(self.values_1d))] if self.values_1d is not None else [])
        if (self.reversed is None) != (self.values_reversed is None):
            raise RotationFileError(f"rotation masks for {self.count} spp: a reversed lattice needs its masks")
        if self.reversed is not None:
            r = np.asarray(self.values_reversed)
            if r.shape != (v.shape[0] - 1, *v.shape[1:]):
                raise RotationFileError(f"reversed-lattice masks for {self.count} spp: expected "
                                        f"{(v.shape[0] - 1, *v.shape[1:])}, got {r.shape}")
            stacks.append(("reversed-lattice ", r))
        for what, arr in stacks:
            if arr.ndim != 3 or arr.shape[1:] != v.shape[1:]:
                raise RotationFileError(f"{what}rotation masks for {self.count} spp: expected (K, M, M) like "
                                        f"the 2D masks, got {arr.shape}")
            for k in range(arr.shape[0]):
                if not np.array_equal(np.sort(arr[k].ravel()), np.arange(m2)):
                    raise RotationFileError(f"{what}rotation mask {k} for {self.count} spp is not a permutation "
                                            f"of 0..{m2 - 1}: a sample would not be uniform")
        for b in (self.film, self.shading) + ((self.reversed,) if self.reversed is not None else ()):
            pts = np.asarray(b.points) if b is not None else None
            if pts is None or pts.shape != (self.count, 2) or not np.all((pts >= 0) & (pts < 1)):
                raise RotationFileError(f"rotation masks for {self.count} spp: a base set is not "
                                        f"{self.count} points in [0, 1)^2")
            if not b.check_tiling():
                raise RotationFileError(f"rotation masks for {self.count} spp: base set {b.name!r}: its cells do "
                                        f"not tile the torus (a net: one point per box): a sample would not be "
                                        f"uniform")
        return self

    def cells(self, k: int) -> np.ndarray:
        """``(side, side, 2)`` integer cell ``(i, j)`` of the value at every pixel of mask ``k``."""
        v = np.asarray(self.values[k], dtype=np.int64)
        return np.stack([v // self.side, v % self.side], axis=-1)


def value_sets(base: BaseSet, side: int, jitter=None) -> np.ndarray:
    """``(side^2, n, 2)``: the point set of every value of a side-``side`` mask moving ``base``.

    Value ``v`` -> cell ``(i, j) = (v // side, v mod side)`` -> ``u = ((i, j) + jitter) / side``
    (``jitter`` default: the cell centre, 1/2) -> ``base`` shifted by ``u`` (:meth:`BaseSet.sets`).
    """
    v = np.arange(side * side)
    u = (np.stack([v // side, v % side], axis=1) + (0.5 if jitter is None else jitter)) / side
    return base.sets(u)


def lattice_sets(n: int, side: int, jitter=None) -> np.ndarray:
    """:func:`value_sets` of the rank-1 lattice of ``n`` samples."""
    return value_sets(lattice_base(_check_count(n)), side, jitter)


def count_bases(n: int, cfg: TrainingConfig) -> tuple[BaseSet, BaseSet]:
    """``(film, shading)`` base sets of count ``n`` under ``cfg`` (:func:`vcsampler.optimize.bases.base_sets`)."""
    return base_sets(n, cfg.film_latin, cfg.nets, cfg.net_candidates, cfg.seed)


def initial_assignment(side: int, seed: int = 0) -> np.ndarray:
    """The starting permutation: two void-and-cluster rank masks (the paper's array) quantised into one.

    ``u1`` is the rank of mask ``seed`` at the pixel, quantised to ``side`` levels (value row
    ``i = rank // side``), and ``j`` orders the ``side`` pixels of each level by the rank of the same
    mask rolled by ``(side/2 - 3, side/2 + 5)`` -- the two toroidally shifted copies of one scalar mask
    the plugin used before these masks existed, made into a permutation of the value grid.
    """
    from ..masks import cached_mask  # the mask cache (numba) only when optimising
    r = np.asarray(cached_mask(side, 1.5, check_seed(seed)).ranks, dtype=np.int64)
    r2 = np.roll(r, (side // 2 - 3, side // 2 + 5), axis=(0, 1))
    order = np.lexsort((r2.ravel(), r.ravel() // side))  # pixels sorted by (level of r, r2)
    a = np.empty(side * side, dtype=np.int64)
    a[order] = np.arange(side * side)
    return a


def _families(n: int, k: int, cfg: TrainingConfig) -> list:
    rng = np.random.default_rng([cfg.seed, n, k, 0x5EED])
    fams = [integrands.edges(cfg.edges, rng), integrands.bumps(cfg.bumps, rng, cfg.bump_weight)]
    if k == 0 and cfg.axis_steps:
        fams += [integrands.axis_steps(cfg.axis_steps, 1, rng, cfg.axis_weight),
                 integrands.axis_steps(cfg.axis_steps, 0, rng, cfg.axis_weight)]
    if k == 0 and cfg.diagonal_steps:
        fams += [integrands.diagonal_steps(cfg.diagonal_steps, -1, rng, cfg.axis_weight),
                 integrands.diagonal_steps(cfg.diagonal_steps, 1, rng, cfg.axis_weight)]
    if k > 0 and cfg.staircases:  # a stream of their own: the other families are the same draws without them
        fams.append(integrands.staircases(cfg.staircases, np.random.default_rng([cfg.seed, n, k, 0x57A1]),
                                          cfg.staircase_weight))
    return [f for f in fams if len(f)]


def _energy_table(sets, fams) -> tuple[np.ndarray, np.ndarray]:
    """The annealer's table and kernel kinds of ``fams`` on ``sets``: each family's error table, the
    staircases as their fewer columns of the same energy (:func:`~.integrands.staircase_energy_columns`)."""
    tables = [integrands.staircase_energy_columns(sets, f) if f.kind == "stair" else integrands.error_table(sets, f)
              for f in fams]
    kinds = np.concatenate([np.full(t.shape[1], f.kernel) for t, f in zip(tables, fams)])
    return np.concatenate(tables, axis=1), kinds


def _optimize_mask(n: int, k: int, cfg: TrainingConfig, bases: tuple | None = None):
    sets = value_sets((bases or count_bases(n, cfg))[0 if k == 0 else 1], cfg.side)
    table, kinds = _energy_table(sets, _families(n, k, cfg))
    a0 = initial_assignment(cfg.side, cfg.seed + k)
    a, e0, e1, acc = anneal.swap_optimize(table, kinds, a0, cfg.side, sigma=cfg.sigma, iterations=cfg.iterations,
                                          radius=cfg.radius, tau=cfg.tau, seed=cfg.seed * 7919 + n * 31 + k)
    return a.reshape(cfg.side, cfg.side), {"energy_initial": e0, "energy": e1, "accepted": acc}


def _film_mask(n: int, cfg: TrainingConfig, bases: tuple | None = None):
    """Mask 0 and the film base set it moves: ``(mask, stats, film base set)``.

    Mask 0 is optimised for the film base set of :func:`count_bases` (with the defaults the searched
    net at 4 and 16 spp).  With ``cfg.net_check``, where that set is a net, mask 0 is optimised for the
    set the film would move without it as well (the lattice, or the Latin set), and the one whose
    optimised mask has the lower energy on held-out integrands (256 fresh random edges and 64 bumps:
    the squared error after the filter, plain error included) is kept.  That check keeps the net at
    4 spp (the Latin set's held-out energy is 15 % higher) but not at 16, where the lattice's masks
    arrange the error of integrands *shared* by neighbouring pixels 10 % better -- while on the
    harness's scenes, whose integrands change from pixel to pixel, the net's lower plain error wins
    (at 16 spp, 48 seeds: blurred MSE 0.73x on the Cornell box, 0.79x on ``textured_light``, no scene
    worse beyond its interval; docs/rotations.md).  So it is off by default.
    """
    bases = bases or count_bases(n, cfg)
    a, st = _optimize_mask(n, 0, cfg, bases)
    if bases[0].box is None or not cfg.net_check:
        return a, st, bases[0]
    alt = base_sets(n, cfg.film_latin, "none", cfg.net_candidates, cfg.seed)
    b, st_alt = _optimize_mask(n, 0, cfg, alt)
    rng = np.random.default_rng([cfg.seed, n, 0, 0xC0DE])
    fams = [integrands.edges(256, rng), integrands.bumps(64, rng)]

    def held_out(base, mask):
        table, kinds = _energy_table(value_sets(base, cfg.side), fams)
        return anneal.energy(table, kinds, mask.ravel(), cfg.side, cfg.sigma)

    e_net, e_alt = held_out(bases[0], a), held_out(alt[0], b)
    choice = {"film_net": bases[0].name, "film_other": alt[0].name, "heldout_net": e_net, "heldout_other": e_alt}
    if e_net <= e_alt:
        return a, {**st, **choice}, bases[0]
    return b, {**st_alt, **choice}, alt[0]


def strata_sets(n: int, side: int) -> np.ndarray:
    """``(side^2, n)``: the 1D stratified set ``(k + u) / n`` of every value ``v`` (``u = (v + 1/2) / side^2``)."""
    u = (np.arange(side * side) + 0.5) / (side * side)
    return (np.arange(n)[None, :] + u[:, None]) / n


def _optimize_mask_1d(n: int, j: int, cfg: TrainingConfig):
    rng = np.random.default_rng([cfg.seed, n, j, 0x1D])
    fams = [f for f in (integrands.steps_1d(cfg.steps_1d, rng), integrands.waves_1d(cfg.waves_1d, rng)) if len(f)]
    table, kinds = _energy_table(strata_sets(n, cfg.side), fams)
    from ..masks import cached_mask  # the starting point: the void-and-cluster mask itself
    a0 = np.asarray(cached_mask(cfg.side, 1.5, check_seed(cfg.seed + 101 + j)).ranks, dtype=np.int64).ravel()
    a, e0, e1, acc = anneal.swap_optimize(table, kinds, a0, cfg.side,
                                          sigma=cfg.sigma, iterations=cfg.iterations_1d, radius=cfg.radius,
                                          tau=cfg.tau, seed=cfg.seed * 7919 + n * 31 + 1000 + j)
    return a.reshape(cfg.side, cfg.side), {"energy_initial": e0, "energy": e1, "accepted": acc}


def _tasks(n: int, cfg: TrainingConfig) -> list:
    """The masks of count ``n``: ``(k, reversed)`` -- 2D mask ``k >= 0``, 1D mask ``-1 - k`` for ``k < 0``,
    and with ``reversed`` mask ``k >= 1`` for the reversed lattice (``cfg.reversed_counts``)."""
    out = [(k, False) for k in range(-cfg.masks_1d, cfg.masks)]
    if n in cfg.reversed_counts:
        out += [(k, True) for k in range(1, cfg.masks)]
    return out


def optimize_count(n: int, config: TrainingConfig | None = None) -> tuple[RotationMasks, list]:
    """Optimise the masks of sample count ``n`` (:func:`_tasks`); returns the masks and per-mask stats."""
    n = _check_count(n)
    cfg = config or TrainingConfig()
    bases = count_bases(n, cfg)
    tasks = _tasks(n, cfg)
    done = {t: _optimize_task(n, *t, cfg, bases) for t in tasks}
    return _assemble(n, cfg, {t: r[0] for t, r in done.items()}, done[(0, False)][2], bases), \
        [done[t][1] for t in tasks]


def _optimize_task(n: int, k: int, rev: bool, cfg: TrainingConfig, bases: tuple):
    """Mask ``k`` of count ``n`` (:func:`_tasks`): ``(mask, stats, film base set)``, the last the set mask 0
    moves (None for the other masks).  A reversed-lattice mask ``k`` is trained like shading mask ``k`` (the
    same integrands, start and search seeds) for the reversed lattice."""
    if rev:
        return (*_optimize_mask(n, k, cfg, (bases[0], reversed_lattice(n))), None)
    if k == 0:
        return _film_mask(n, cfg, bases)
    if k > 0:
        return (*_optimize_mask(n, k, cfg, bases), None)
    return (*_optimize_mask_1d(n, -1 - k, cfg), None)


def _assemble(n: int, cfg: TrainingConfig, arrays: dict, film: BaseSet, bases: tuple) -> RotationMasks:
    """The :class:`RotationMasks` of count ``n`` from its masks ``{(k, reversed): mask}``."""
    def stack(keys):
        return np.stack([arrays[key] for key in keys]).astype(np.uint16) if keys else None
    rev = any(r for _, r in arrays)  # the tasks (_tasks) made reversed-lattice masks
    return RotationMasks(n, stack([(k, False) for k in range(cfg.masks)]), film, bases[1],
                         stack([(-1 - j, False) for j in range(cfg.masks_1d)]),
                         reversed_lattice(n) if rev else None,
                         stack([(k, True) for k in range(1, cfg.masks)]) if rev else None).check()


def _bases_worker(n, cfg_dict):
    """Task: the base sets of count ``n`` (the net search)."""
    import numba
    numba.set_num_threads(1)
    return n, count_bases(n, TrainingConfig(**cfg_dict))


def _worker(n, k, rev, cfg_dict, bases=None):
    """Task ``(n, k, rev)`` (:func:`_tasks`); returns ``(n, k, rev, mask, stats, film base set)`` (the last
    for mask 0 only, else None)."""
    import numba
    numba.set_num_threads(1)
    t = time.perf_counter()
    a, st, film = _optimize_task(n, k, rev, TrainingConfig(**cfg_dict), bases)
    st["seconds"] = time.perf_counter() - t
    return n, k, rev, a, st, film


@dataclass(frozen=True)
class RotationSet:
    """Optimised masks for several sample counts, and the configuration that made them."""

    config: TrainingConfig
    by_count: dict = field(repr=False)
    stats: dict = field(default_factory=dict, repr=False)

    @property
    def counts(self) -> tuple:
        return tuple(sorted(self.by_count))

    def get(self, n: int) -> RotationMasks | None:
        """The masks of sample count ``n``, or ``None`` when the set has none for it."""
        return self.by_count.get(int(n))

    def save(self, path) -> Path:
        """Write the set as ``.npz`` (atomically): one ``(K, M, M)`` array per count, the configuration as JSON."""
        arrays = {"format": np.array(FORMAT_VERSION), "config": np.array(json.dumps(asdict(self.config))),
                  "counts": np.array(self.counts, dtype=np.int64)}
        for n, m in self.by_count.items():
            arrays[f"masks_{n}"] = np.asarray(m.values)
            if m.values_1d is not None:
                arrays[f"masks1d_{n}"] = np.asarray(m.values_1d)
            if m.reversed is not None:
                arrays[f"masksrev_{n}"] = np.asarray(m.values_reversed)
            for tag, b in (("film", m.film), ("shading", m.shading), ("reversed", m.reversed)):
                if b is None:
                    continue
                arrays[f"{tag}_points_{n}"] = np.asarray(b.points, dtype=np.float64)
                arrays[f"{tag}_basis_{n}"] = np.array(b.basis if b.basis is not None else [], dtype=np.int64)
                arrays[f"{tag}_name_{n}"] = np.array(b.name)
                arrays[f"{tag}_box_{n}"] = np.array(b.box if b.box is not None else [], dtype=np.int64)

        def write(tmp):
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **arrays)
        return atomic_write(path, write)


def _parse(source, label: str) -> RotationSet:
    try:
        with np.load(source, allow_pickle=False) as z:
            if "format" not in z.files or int(z["format"]) not in READABLE_FORMATS:
                formats = " or ".join(map(str, READABLE_FORMATS))
                raise RotationFileError(f"{label}: not a rotation-mask file of format {formats} "
                                        f"(write one with `vcsampler optimize`)")
            cfg_dict = json.loads(str(z["config"]))
            if int(z["format"]) == 2:  # written before nets existed: its base sets are lattices and Latin sets
                cfg_dict.setdefault("nets", "none")
            if int(z["format"]) <= 3:  # written before reversed lattices existed
                cfg_dict.setdefault("reversed_counts", ())
            cfg_dict.setdefault("staircases", 0)  # written before the masks trained on light selections
            cfg = TrainingConfig(**cfg_dict)
            by = {}
            for n in z["counts"].tolist():
                bases = []
                for tag in ("film", "shading", "reversed"):
                    if f"{tag}_points_{n}" not in z.files and tag == "reversed":
                        bases.append(None)
                        continue
                    basis = z[f"{tag}_basis_{n}"].tolist()
                    box = z[f"{tag}_box_{n}"].tolist() if f"{tag}_box_{n}" in z.files else []
                    bases.append(BaseSet(np.array(z[f"{tag}_points_{n}"], dtype=np.float64),
                                         tuple(tuple(int(c) for c in v) for v in basis) if basis else None,
                                         str(z[f"{tag}_name_{n}"]), tuple(int(c) for c in box) if box else None))
                v1 = np.array(z[f"masks1d_{n}"]) if f"masks1d_{n}" in z.files else None
                vr = np.array(z[f"masksrev_{n}"]) if f"masksrev_{n}" in z.files else None
                by[int(n)] = RotationMasks(int(n), np.array(z[f"masks_{n}"]), bases[0], bases[1], v1, bases[2],
                                           vr).check()
                if by[int(n)].side != cfg.side:  # the plugin indexes every count's masks by the file's side
                    raise RotationFileError(f"{label}: the masks for {n} spp are {by[int(n)].side}x"
                                            f"{by[int(n)].side}, the file's side is {cfg.side}")
    except RotationFileError:
        raise
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as exc:
        why = "not an .npz file" if "allow_pickle" in str(exc) else str(exc)  # numpy's advice is not ours
        raise RotationFileError(f"{label}: cannot read a rotation-mask file ({why})") from None
    return RotationSet(cfg, by)


def load_rotations(path) -> RotationSet:
    """Read a file written by :meth:`RotationSet.save`; :class:`RotationFileError` if it is not one."""
    path = Path(path)
    if path.is_dir():
        raise RotationFileError(f"rotation-mask file {str(path)!r} is a folder")
    if not path.is_file():
        raise FileNotFoundError(f"rotation-mask file {str(path)!r} does not exist")
    return _parse(path, str(path))


def optimize_rotations(counts=DEFAULT_COUNTS, config: TrainingConfig | None = None, *, jobs: int = 1,
                       progress: bool = False) -> RotationSet:
    """Optimise the masks of every sample count in ``counts`` (``jobs`` worker processes).

    Each (count, mask) is an independent task with its own seeds, so the result does not depend on
    ``jobs`` or on the order the tasks finish in.
    """
    cfg = config or TrainingConfig()
    counts = sorted({_check_count(n) for n in counts})
    if not counts:
        raise ValueError("counts must name at least one sample count")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    tasks = [(n, k, rev) for n in counts for k, rev in _tasks(n, cfg)]
    # large counts first: their tables cost most, so the pool stays busy to the end
    tasks.sort(key=lambda t: -t[0])
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(tasks), desc="rotation masks", unit="mask")
    out, stats, films = {}, {}, {}
    searched = [n for n in counts if cfg.nets != "none" and n >= 2 and n & (n - 1) == 0]
    try:
        with ExitStack() as stack:
            if jobs == 1:
                bases = {n: count_bases(n, cfg) for n in counts}
                results = (_worker(n, k, rev, asdict(cfg), bases[n]) for n, k, rev in tasks)
            else:
                pool = stack.enter_context(Pool(jobs))
                # the net searches first (largest first), then every mask with its count's base sets
                bases = dict(pool.map(_bases_worker, sorted(searched, reverse=True), [asdict(cfg)] * len(searched)))
                bases.update({n: count_bases(n, cfg) for n in counts if n not in bases})
                futs = [pool.submit(_worker, n, k, rev, asdict(cfg), bases[n]) for n, k, rev in tasks]
                results = (fut.result() for fut in futs)
            for n, k, rev, a, st, film in results:
                out.setdefault(n, {})[(k, rev)] = a
                stats[f"{n}/{'r' if rev else ''}{k if k >= 0 else f'1d{-1 - k}'}"] = st
                if k == 0 and not rev:
                    films[n] = film
                bar and bar.update()
    finally:
        if bar is not None:
            bar.close()
    by = {n: _assemble(n, cfg, out[n], films[n], bases[n]) for n in counts}
    return RotationSet(cfg, by, stats)


@lru_cache(maxsize=1)
def default_rotations() -> RotationSet:
    """The shipped set (package data ``vcsampler/data/rotations.npz``, made by ``vcsampler optimize``)."""
    import io
    from importlib.resources import files
    data = files("vcsampler.data").joinpath(DATA_FILE).read_bytes()
    return _parse(io.BytesIO(data), f"vcsampler/data/{DATA_FILE}")
