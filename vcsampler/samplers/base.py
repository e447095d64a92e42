"""The Mitsuba glue shared by the screen-space samplers: properties, film binding, per-lane state.

:class:`ScreenSampler` is a plain Python class holding everything the three plugins share: it knows,
for every lane, the pixel it renders and the index of its sample in that pixel (see
:mod:`vcsampler.samplers.binding`).  A plugin is a subclass that implements

* ``read_parameters(props)`` -- a classmethod, the one place its properties are read (as pbrt-v4's
  ``Create(ParameterDictionary)``): it returns a frozen parameter object, checked on reading;
* ``_configure(params)``, ``_seed_pixels(lx, ly)``, ``_on_sample_count()`` and ``_sample_1d()`` /
  ``_sample_2d()``, computing values with the array helpers of :class:`JitOps` / :class:`NumpyOps`,
  which let the same arithmetic run on Dr.Jit arrays (wavefront variants) and on numpy arrays
  (scalar variants).  ``_sample_1d`` / ``_sample_2d`` must be elementwise functions of the lane state.

``mi.Sampler`` is a different (nanobind) class in every Mitsuba variant and accepts no second base
class, so :func:`variant_class` specialises a plugin for the active variant: it builds (once per
variant) a ``mi.Sampler`` subclass whose namespace is the plugin's, with the variant's ``mi`` and
``dr`` modules as class attributes.  Inside the plain classes, calls to ``mi.Sampler`` go through
``self.mi.Sampler`` (never ``super()``, which would name the plain class).

State kept in Dr.Jit arrays (so that symbolic loops carry it and a new seed or pass changes data, not
the kernel): ``_dim`` (dimension counter), ``_key`` (hash of the ``seed`` property and the render
seed), ``_rkey`` (``_key`` combined with the round, see below), ``_jbase`` and per lane ``_s`` (the
sample index of the lane in its pixel is ``_jbase + _s``), ``_pixkey`` (a hash of the absolute pixel
coordinates) plus what the plugin adds in ``_seed_pixels`` and ``_on_pass``.  Constant tables live in ``_tables``
(a plain holder outside the traversed attributes), and so does the film the sampler is bound to, re-read
at every ``seed()`` (a film changed after binding re-binds the sampler).

Scalar variants seed one pixel at a time and draw its samples one call at a time (see
:mod:`vcsampler.samplers.binding`).  A call there is a lookup: the first draw of a (round, dimension,
1D/2D) in a square tile of pixels sets the lane state to every sample of every pixel of the tile (numpy
arrays), runs the plugin's ``_sample_1d`` / ``_sample_2d`` once, and keeps the values; the same
elementwise arithmetic, so the same bits as one lane at a time, and as the wavefront variants.

Rounds: the ``sample_count`` samples of a pixel form one stratified *round*.  Mitsuba's multi-pass
renders step through the round (pass ``k`` holds samples ``k * spp_per_pass ...``), so a multi-pass
render draws exactly the samples of the single-pass render; a caller that advances past
``sample_count`` starts a new round with fresh hashes (new shifts and permutations).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..points.sobol import reverse_bits32
from . import hashing
from .binding import (
    FilmGrid,
    UnboundSamplerError,
    auto_block_size,
    decode_scalar_seed,
    film_grid,
    lane_layout,
    particle_grid,
    rounded_block_size,
)

#: a wavefront of one lane is Mitsuba resetting the sampler (``mi.render`` calls ``seed(0, 1)`` after
#: rendering); it is served as pixel (0, 0) of the grid
RESET_WAVEFRONT = 1


# ---- array helpers ---------------------------------------------------------------------------------

class JitOps:
    """Array helpers for Dr.Jit ``UInt32`` / ``Float`` values of the active wavefront variant."""

    def __init__(self, mi, dr):
        self.mi, self.dr = mi, dr

    def u32(self, x):
        return self.mi.UInt32(x)

    def table(self, arr):
        return self.mi.UInt32(np.ascontiguousarray(arr, dtype=np.uint32).ravel())

    def gather(self, table, idx, active=True):
        return self.dr.gather(self.mi.UInt32, table, idx, active)

    def select(self, cond, a, b):
        return self.dr.select(cond, a, b)

    def permute(self, j, n, seed):
        if n & (n - 1) == 0:
            return hashing.permute_pow2(j, n, seed)
        return self.mi.permute_kensler(j, n, seed)

    def brev(self, v):
        return self.dr.brev(v)

    def to_float(self, v):
        return self.mi.Float(v >> 8) * (1.0 / 16777216.0)


class NumpyOps:
    """The same helpers on numpy ``uint32`` arrays (scalar variants, and numpy reference computations)."""

    def __init__(self, mi=None):
        self.mi = mi

    def u32(self, x):
        return hashing.u32(x)

    def table(self, arr):
        return np.ascontiguousarray(arr, dtype=np.uint32).ravel()

    def gather(self, table, idx, active=True):
        idx = np.where(active, np.asarray(idx, dtype=np.int64), 0)
        return np.where(active, table[idx], 0).astype(np.uint32)

    def select(self, cond, a, b):
        return np.where(cond, a, b).astype(np.uint32)

    def permute(self, j, n, seed):
        if n & (n - 1) == 0:
            return hashing.permute_pow2(hashing.u32(j), n, hashing.u32(seed))
        j, seed = np.broadcast_arrays(np.asarray(j, np.uint32), np.asarray(seed, np.uint32))
        f = self.mi.permute_kensler
        return np.array([f(int(a), n, int(b)) for a, b in zip(j.ravel(), seed.ravel())],
                        dtype=np.uint32).reshape(j.shape)

    def brev(self, v):
        return reverse_bits32(v)

    def to_float(self, v):
        return (np.asarray(v, np.uint32) >> 8).astype(np.float32) * np.float32(1.0 / 16777216.0)


class Tables:
    """Constant tables the kernels gather from, held outside the sampler's ``__dict__``: Dr.Jit
    traverses a Python sampler's attributes as loop state, and constant tables need not be."""


def mitsuba_thread_count(dr) -> int:
    """Mitsuba's ``Thread::thread_count()``: the worker pool (``dr.thread_count()``) plus the calling thread."""
    return max(1, int(dr.thread_count())) + 1


#: lanes of one bulk computation in scalar variants (a tile of pixels times the samples per pixel)
SCALAR_TILE_LANES = 16384


def _scalar_tile(block: int, spp: int) -> int:
    """Side of the square tiles whose values a scalar sampler computes at once: the largest power of two
    <= the block size with at most :data:`SCALAR_TILE_LANES` lanes (1 at least).  Mitsuba renders a
    block's pixels in Morton order, which visits aligned power-of-two tiles one after the other."""
    t = 1
    while 2 * t <= block and (2 * t) ** 2 * spp <= SCALAR_TILE_LANES:
        t *= 2
    return t


#: the largest sample count per pixel of the screen-space samplers (their per-count tables, made when the
#: count is set, grow with it: 2**31 asked for 16 GiB; at 2**20 they take about 20 MB and a second)
MAX_SAMPLE_COUNT = 2 ** 20


def check_sample_count(spp, name: str = "sample_count") -> int:
    if isinstance(spp, bool) or not isinstance(spp, (int, np.integer)) or not 1 <= spp <= MAX_SAMPLE_COUNT:
        raise ValueError(f"{name} must be an integer in [1, 2**20], got {spp!r}")
    return int(spp)


# ---- properties --------------------------------------------------------------------------------------

class PropertyReader:
    """Typed, checked reads of a plugin's ``mi.Properties`` (used by each plugin's ``read_parameters``).

    A property that is absent gives the default; a present one is read (which marks it as used for
    Mitsuba's "unreferenced property" check) and checked, raising ``ValueError`` naming the property.
    """

    def __init__(self, props, plugin: str):
        self.props, self.plugin = props, plugin

    def __contains__(self, name: str) -> bool:
        return name in self.props

    def get(self, name: str, default=None):
        """The raw value (as Mitsuba stores it), or ``default`` when absent."""
        return self.props.get(name) if name in self.props else default

    def integer(self, name: str, default, minimum: int | None = None, maximum: int | None = None):
        """An integer property (a float holding an integer counts); ``default`` when absent."""
        if name not in self.props:
            return default
        v = self.props.get(name)
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        bad_range = isinstance(v, int) and ((minimum is not None and v < minimum)
                                            or (maximum is not None and v > maximum))
        if not isinstance(v, int) or isinstance(v, bool) or bad_range:
            lim = (f" in [{minimum}, {maximum}]" if minimum is not None and maximum is not None else
                   f" >= {minimum}" if minimum is not None else f" <= {maximum}" if maximum is not None else "")
            raise ValueError(f"{self.plugin}: property '{name}' must be an integer{lim}, got {v!r}")
        return v


@dataclass(frozen=True)
class ScreenParameters:
    """The properties every screen-space sampler reads (see the plugins' parameter tables)."""

    sample_count: int = 4
    seed: int = 0
    grid: FilmGrid | None = None
    block_size: int = 0

    @classmethod
    def read(cls, props: PropertyReader) -> ScreenParameters:
        spp = check_sample_count(props.integer("sample_count", 4), f"{props.plugin}: property 'sample_count'")
        seed = props.integer("seed", 0, minimum=0) & hashing.U32_MASK
        w = props.integer("film_width", None, minimum=1)
        h = props.integer("film_height", None, minimum=1)
        if (w is None) != (h is None):
            raise ValueError(f"{props.plugin}: give both film_width and film_height, or neither")
        if w is None and ("film_offset_x" in props or "film_offset_y" in props):
            raise ValueError(f"{props.plugin}: film_offset_x / film_offset_y need film_width and film_height "
                             f"(or leave all four out: vcsampler.load_file / load_dict / bind read the film)")
        grid = None if w is None else FilmGrid(w, h, props.integer("film_offset_x", 0),
                                                props.integer("film_offset_y", 0))
        return cls(spp, seed, grid, props.integer("block_size", 0, minimum=0))


def pixel_key(ax, ay):
    """Hash of absolute film pixel coordinates (UInt32 / uint32 arrays): the per-pixel key."""
    return hashing.combine(hashing.mix32(ax), ay)


# ---- the shared sampler ------------------------------------------------------------------------------

class ScreenSampler:
    """Plain-Python part of the screen-space samplers; :func:`variant_class` makes it a ``mi.Sampler``.

    Subclasses set :attr:`PLUGIN` and implement the hooks listed in the module docstring.
    """

    PLUGIN = "screen-space sampler"
    #: the Mitsuba and Dr.Jit modules of the variant and whether it is a JIT (wavefront) one; set by
    #: :func:`variant_class`
    mi = dr = None
    _jit = False

    def __init__(self, props=None):
        mi = self.mi
        props = mi.Properties() if props is None else props
        mi.Sampler.__init__(self, props)
        self._ops = JitOps(mi, self.dr) if self._jit else NumpyOps(mi)
        self._tables = Tables()
        self._seeded = False
        self._passes = 0
        self._traced = 0            # requests traced since the last seed / advance (_may_be_first)
        self._spp_pp = 1
        self._scalar_group = None   # scalar variants: (render seed, tile x, tile y, tile size) of the tables
        self._scalar_tables = {}    # (round, dimension, kind) -> (next dimension, values...) of that tile
        self._configure(self.read_parameters(PropertyReader(props, self.PLUGIN)))

    # ---- to override --------------------------------------------------------------------------
    @classmethod
    def read_parameters(cls, props: PropertyReader):
        """Every property of the plugin, read and checked in one place (override to add options)."""
        return ScreenParameters.read(props)

    def _configure(self, params: ScreenParameters) -> None:
        self._spp = params.sample_count
        self._base_seed = params.seed
        self._grid = params.grid
        self._props_grid = params.grid  # film_width / film_height / film_offset_* as given, or None
        self._block_size = rounded_block_size(params.block_size) if params.block_size else 0
        #: whether an emitter of the scene the sampler is bound to samples an image (None: no scene)
        self._emitter_images = None
        self._particles = False

    def _seed_pixels(self, lx, ly):
        """Per-lane state from grid pixel coordinates ``lx, ly`` (UInt32 / uint32 arrays)."""

    def _on_sample_count(self):
        """Rebuild tables that depend on ``self._spp``."""

    def _sample_1d(self):
        raise NotImplementedError

    def _sample_2d(self):
        raise NotImplementedError

    def _extra_state(self):
        return ()

    def _on_pass(self, base, render_seed, rnd):
        """Per-pass state of the plugin from the ``seed`` property, the render seed and the round
        (one-element arrays of the variant; opaque under a JIT); called by ``seed`` / ``advance``."""

    def _pass_inputs(self, render_seed: int, rnd: int):
        """``(seed property, render seed, round)`` of a pass as one-element arrays of the variant: what
        :meth:`_on_pass` receives in the scalar path."""
        return tuple(self._ops.u32([int(v) & hashing.U32_MASK]) for v in (self._base_seed, render_seed, rnd))

    def _on_bind(self):
        """Rebuild what depends on the bound scene (:meth:`bind_film`'s ``emitter_images``)."""

    # ---- binding --------------------------------------------------------------------------------
    def bind_film(self, film_or_grid, block_size=None, emitter_images=None, particles=None):
        """Bind to a Mitsuba film (or a :class:`FilmGrid`); ``block_size``: the integrator's (scalar variants);
        ``emitter_images``: whether an emitter of the scene samples an image; ``particles``: whether the
        scene's integrator is a particle tracer (lanes numbered over :func:`~.binding.particle_grid`, not the
        film's pixels; refused in scalar variants, which seed it per work range).  None: not known -- a
        sampler bound to a scene before keeps what that scene said.

        Bound to a film, the sampler keeps a reference to it and re-reads its crop, offset and border at
        every ``seed()``: a film changed after binding (``mi.traverse`` + ``update()``) re-binds itself.
        Raises ``ValueError`` when the sampler's own ``film_width`` / ``film_height`` (/ offsets) properties
        do not describe that film.
        """
        if particles is not None:
            if particles and not self._jit:
                raise UnboundSamplerError(
                    f"{self.PLUGIN}: the particle tracer (ptracer) is not supported in scalar variants: it seeds "
                    f"the sampler once per work range, not per pixel; render it in an llvm or cuda variant "
                    f"(vcsampler.variant()) or with another sampler")
            self._particles = particles
        if isinstance(film_or_grid, FilmGrid):
            film, grid = None, film_or_grid
        else:
            film, grid = film_or_grid, self._grid_of(film_or_grid)
            hand = self._props_grid
            if hand is not None and hand != grid:
                raise ValueError(
                    f"{self.PLUGIN}: the properties film_width={hand.width}, film_height={hand.height}, "
                    f"film_offset_x={hand.origin_x}, film_offset_y={hand.origin_y} do not match the film it "
                    f"renders ({grid.width}x{grid.height} pixels from ({grid.origin_x}, {grid.origin_y})); "
                    f"remove them: vcsampler.bind / load_file / load_dict bind the sampler to its film")
        self._tables.film = film
        self._grid = grid
        if block_size is not None:
            self._block_size = rounded_block_size(block_size)
        if emitter_images is not None and emitter_images != self._emitter_images:  # None: keep what is known
            self._emitter_images = emitter_images
            self._on_bind()
        self._seeded = False
        self._scalar_group = None

    @property
    def film_grid(self):
        return self._grid

    @property
    def seed_property(self) -> int:
        """The ``seed`` property (combined with every render seed)."""
        return self._base_seed

    def render_key(self, render_seed: int) -> int:
        """The key of a render with seed ``render_seed`` (the same in wavefront and scalar variants)."""
        return hashing.combine_int(hashing.mix32_int(self._base_seed), int(render_seed) & hashing.U32_MASK)

    # ---- Mitsuba interface ------------------------------------------------------------------------
    def set_sample_count(self, spp):
        spp = check_sample_count(spp)
        if spp != self._spp:
            old, self._spp = self._spp, spp
            try:
                self._on_sample_count()
            except Exception:  # a refused count (say a net's non-power of two) leaves the sampler as it was
                self._spp = old
                raise
            self._scalar_group = None
            self._seeded = False
        self.mi.Sampler.set_sample_count(self, spp)

    def sample_count(self):
        return self._spp

    def _grid_of(self, film) -> FilmGrid:
        return particle_grid(film) if self._particles else film_grid(film)

    def _current_grid(self) -> FilmGrid:
        """The bound grid, re-read from the bound film (which may have changed since binding)."""
        film = getattr(self._tables, "film", None)
        if film is not None:
            grid = self._grid_of(film)
            if grid != self._grid:
                self._grid = grid
                self._scalar_group = None
        if self._grid is None:
            raise UnboundSamplerError(
                f"{self.PLUGIN}: the sampler does not know the film it renders; load the scene with "
                f"vcsampler.load_file(...) / vcsampler.load_dict(...), call vcsampler.bind(scene) after "
                f"mi.load_file, or give the sampler film_width and film_height properties")
        return self._grid

    def seed(self, seed, wavefront_size=0xFFFFFFFF):
        mi, dr = self.mi, self.dr
        grid = self._current_grid()
        mi.Sampler.seed(self, seed, wavefront_size)
        if not self._jit:
            self._seed_scalar(int(seed), grid)
            return
        ws = int(wavefront_size)
        if ws == RESET_WAVEFRONT and grid.pixel_count > 1:
            spp_pp = 1
        else:
            spp_pp = lane_layout(grid, ws, self._spp)
        idx = dr.arange(mi.UInt32, ws)
        if spp_pp & (spp_pp - 1) == 0:
            pix = idx >> (spp_pp.bit_length() - 1)
        else:
            pix = idx // spp_pp
        s = idx - pix * spp_pp
        ly = pix // grid.width
        lx = pix - ly * grid.width
        if isinstance(seed, mi.UInt32):
            seed_u = mi.UInt32(seed)
            dr.make_opaque(seed_u)
        else:
            seed_u = dr.opaque(mi.UInt32, int(seed) & hashing.U32_MASK)
        base_u = dr.opaque(mi.UInt32, self._base_seed)  # data, not literals: one kernel for every seed
        key = hashing.combine(hashing.mix32(base_u), seed_u)
        dr.make_opaque(key)
        self._key = key
        self._base_u, self._seed_u = base_u, seed_u
        self._s = s
        self._spp_pp = spp_pp
        self._set_pixels(lx, ly)
        self._passes = 0
        self._set_pass_state()
        self._seeded = True

    def _set_pixels(self, lx, ly):
        """Per-lane pixel state: ``_pixkey`` and the plugin's (``_seed_pixels``) from grid coordinates."""
        ops, grid = self._ops, self._grid
        self._pixkey = pixel_key(lx + ops.u32(grid.origin_x & hashing.U32_MASK),
                                 ly + ops.u32(grid.origin_y & hashing.U32_MASK))
        self._seed_pixels(lx, ly)

    # ---- scalar variants: one pixel per seed, values computed per tile in bulk ------------------------
    def _seed_scalar(self, seed: int, grid: FilmGrid) -> None:
        """Scalar variants seed one pixel (see :func:`decode_scalar_seed`).  Its values are looked up
        in a table computed in bulk for a whole tile of pixels (see :meth:`_scalar_value`)."""
        block = self._block_size or auto_block_size(grid.width, grid.height, mitsuba_thread_count(self.dr))
        pos = decode_scalar_seed(seed, grid, block)
        x, y, render_seed = pos if pos is not None else (0, 0, 0)
        tile = _scalar_tile(block, self._spp)
        tx, ty = x - x % tile, y - y % tile
        group = (render_seed, tx, ty, tile)
        if group != self._scalar_group:
            self._scalar_group = group
            self._scalar_tables = {}
            self._scalar_lanes = None  # the tile's lane state is built at the first draw
        self._scalar_lane0 = ((y - ty) * min(tile, grid.width - tx) + (x - tx)) * self._spp
        self._spp_pp = 1
        self._passes = 0
        self._set_pass_state()
        self._seeded = True

    def _scalar_tile_state(self) -> None:
        """Lane state for every sample of round 0 of every pixel of the current tile (numpy arrays)."""
        render_seed, tx, ty, tile = self._scalar_group
        g, ops, n = self._grid, self._ops, self._spp
        w, h = min(tile, g.width - tx), min(tile, g.height - ty)
        py, px = np.divmod(np.arange(w * h, dtype=np.int64), w)
        lx, ly = np.repeat(px + tx, n), np.repeat(py + ty, n)
        lanes = lx.size
        self._key = ops.u32(np.full(lanes, self.render_key(render_seed), dtype=np.int64))
        self._s = ops.u32(np.zeros(lanes, dtype=np.int64))
        self._jbase = ops.u32(np.tile(np.arange(n, dtype=np.int64), w * h))
        self._set_pixels(ops.u32(lx), ops.u32(ly))
        self._scalar_lanes = lanes

    def _scalar_value(self, kind: int):
        """The value (``kind`` 1: a float, 2: an ``(x, y)`` pair) of the seeded pixel's current sample and
        dimension, from the tile's table for (round, dimension, kind), computed on first use by the
        plugin's own ``_sample_1d`` / ``_sample_2d`` on the tile's lanes: the same elementwise numpy
        arithmetic as one lane at a time, so the same bits, at a fraction of the cost per call."""
        if not self._seeded:
            self._check_seeded()
        key = (self._scalar_round, self._scalar_dim, kind)
        entry = self._scalar_tables.get(key)
        if entry is None:
            entry = self._scalar_tables[key] = self._scalar_compute(*key)
        self._scalar_dim = entry[0]
        lane = self._scalar_lane
        return entry[1][lane] if kind == 1 else (entry[1][lane], entry[2][lane])

    def _scalar_compute(self, rnd: int, dim: int, kind: int) -> tuple:
        if self._scalar_lanes is None:
            self._scalar_tile_state()
        ops, lanes = self._ops, self._scalar_lanes
        self._rkey = hashing.combine(self._key, ops.u32(np.full(lanes, rnd, dtype=np.int64)))
        self._on_pass(*self._pass_inputs(self._scalar_group[0], rnd))
        self._dim = ops.u32(np.full(lanes, dim, dtype=np.int64))
        values = (self._sample_1d(),) if kind == 1 else self._sample_2d()
        next_dim = int(np.asarray(self._dim).ravel()[0])
        return (next_dim, *(ops.to_float(v).tolist() for v in values))

    def _set_pass_state(self):
        """``_jbase`` and ``_rkey`` from the Python-side pass count (called by seed / advance)."""
        if not self._jit:  # scalar: the round and the lane of the sample in the tile's tables
            self._scalar_round, j = divmod(self._passes, self._spp)
            self._scalar_lane = self._scalar_lane0 + j
            self._scalar_dim = 0
            return
        mi, dr = self.mi, self.dr
        first = self._passes * self._spp_pp
        rnd, jbase = divmod(first, self._spp)
        self._jbase = dr.opaque(mi.UInt32, jbase)
        r = dr.opaque(mi.UInt32, rnd)
        self._rkey = hashing.combine(self._key, r)
        self._on_pass(self._base_u, self._seed_u, r)
        self._dim = mi.UInt32(0)
        self._traced = 0

    def advance(self):
        # not mi.Sampler.advance: from Python it dispatches back into this override (nanobind
        # trampoline), which would advance twice; the base class only resets counters we do not use
        self._check_seeded()
        self._passes += 1
        self._set_pass_state()

    def _check_seeded(self):
        if not self._seeded:
            raise UnboundSamplerError(f"{self.PLUGIN}: seed() must be called before drawing samples")

    def _next_dim(self):
        d = self._dim
        self._dim = d + 1  # never `+=` (in place: would change `d` too)
        self._traced += 1
        return d

    def _may_be_first(self) -> bool:
        """Whether the next request can be dimension 0 of a sample: always in scalar variants (numpy
        values per lane); under a JIT, when no request was traced since the last ``seed`` / ``advance``
        (Python counts the requests in the order it traces them: a request inside a symbolic loop or
        branch that follows another request of the pass has a dimension >= 1 in every iteration;
        only symbolic branches whose first requests differ could make a later-traced request the
        first one executed)."""
        return not self._jit or self._traced == 0

    def _sample_index(self):
        return self._jbase + self._s

    def next_1d(self, active=True):
        if not self._jit:
            return self._scalar_value(1)
        self._check_seeded()
        return self._ops.to_float(self._sample_1d())

    def next_2d(self, active=True):
        if not self._jit:
            return self.mi.Point2f(*self._scalar_value(2))
        self._check_seeded()
        vx, vy = self._sample_2d()
        return self.mi.Point2f(self._ops.to_float(vx), self._ops.to_float(vy))

    def schedule_state(self):
        if self._jit and self._seeded:
            self.dr.schedule(self._dim, self._rkey, self._jbase, self._s, self._pixkey, *self._extra_state())

    # ---- copies -----------------------------------------------------------------------------------
    def _copy(self):
        # A fresh Properties (Mitsuba may have moved the one the plugin was built from), then
        # this sampler's attributes.  Every Dr.Jit array gets an object of its own (sharing the JIT
        # variable): a symbolic loop or call writes its state back *into* the array objects it
        # traversed, so a loop run on the copy would otherwise move the original's counters -- and
        # prb's adjoint pass, which replays the primal pass's samples on the original, would not.
        # The constant tables are never changed in place and stay shared.
        mi = self.mi
        other = type(self).__new__(type(self))
        p = mi.Properties()
        p["sample_count"] = self._spp
        p["seed"] = self._base_seed
        mi.Sampler.__init__(other, p)
        dr = self.dr
        other.__dict__.update({k: type(v)(v) if dr.is_array_v(v) else v for k, v in self.__dict__.items()})
        other._tables = Tables()  # its own holder: set_sample_count on one must not change the other
        other._tables.__dict__.update(self._tables.__dict__)
        other._scalar_tables = dict(self._scalar_tables)  # its own cache (the values are the same)
        return other

    def clone(self):
        """A copy with the same state: it draws the same numbers as this sampler."""
        return self._copy()

    def fork(self):
        """A copy with the same parameters and binding (Mitsuba re-seeds it before use)."""
        return self._copy()

    def to_string(self):
        g = self._grid
        bound = f"{g.width}x{g.height}+{g.origin_x}+{g.origin_y}" if g else "unbound"
        return f"{type(self).__name__}[sample_count={self._spp}, seed={self._base_seed}, film={bound}]"

    def __repr__(self):
        return self.to_string()


# ---- one mi.Sampler subclass per variant ---------------------------------------------------------------

_CLASSES: dict[tuple[str, type], type] = {}


def variant_class(plugin: type) -> type:
    """``plugin`` (a :class:`ScreenSampler` subclass) as a ``mi.Sampler`` subclass of the active variant.

    Built once per (variant, plugin) and cached: a ``mi.Sampler`` subclass whose namespace is that of
    ``plugin`` and its bases (a subclass's attributes override its bases'), plus ``mi``, ``dr`` and
    ``_jit`` for the variant.
    """
    import drjit as dr
    import mitsuba as mi
    key = (mi.variant(), plugin)
    if key not in _CLASSES:
        ns = {}
        for klass in reversed(plugin.__mro__[:-1]):  # object last: not copied
            ns.update({k: v for k, v in vars(klass).items() if k not in ("__dict__", "__weakref__")})
        ns.update(mi=mi, dr=dr, _jit=bool(dr.is_jit_v(mi.Float)), __doc__=plugin.__doc__,
                  __module__=plugin.__module__, __qualname__=plugin.__qualname__)
        _CLASSES[key] = type(plugin.__name__, (mi.Sampler,), ns)
    return _CLASSES[key]
