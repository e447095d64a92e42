"""The ``bestcandidate`` Mitsuba sampler: progressive best-candidate sets, randomly shifted per pixel.

In the spirit of pbrt-v2's ``BestCandidateSampler`` (Pharr and Humphreys 2010, Section 7.5), which
tiled one precomputed best-candidate pattern over the image and added random offsets (mod 1) to the
other dimensions: a table holds ``sets`` independent progressive Mitchell best-candidate sets
(Mitchell 1991; :func:`vcsampler.pointsets.best_candidate`) of ``sample_count`` points on the unit
torus.  In dimension ``d`` pixel ``p`` uses set ``t = h % sets`` and a toroidal shift ``(sx, sy)``,
both from a hash ``h`` of (seed, dimension, round, pixel); sample ``j`` is point ``j`` of that set,
shifted mod 1 (2D dimensions), or the first coordinate of it (1D dimensions).  Because the set is
progressive, the first ``k`` samples of every pixel are already well spread, and a uniformly random
shift makes every sample exactly uniform.  The shifts are white noise across the screen: this is the
per-pixel blue-noise peer (good sets in every pixel, no screen-space correlation) for comparisons.

Properties: ``sample_count`` (4), ``seed`` (0), ``sets`` (int, 16: table size), ``table_seed`` (0),
plus the film binding of :mod:`vcsampler.samplers.binding`.
"""
from __future__ import annotations

from . import hashing, patterns
from .base import _int_prop, per_variant, screen_sampler_class

DEFAULT_SETS = 16


def value_bc(ops, table, n: int, sets: int, rkey, dim, j, pixkey, two_d: bool):
    """Fixed-point value(s) of sample ``j`` in dimension ``dim`` (``table``: ops table (sets, n, 2))."""
    h = hashing.combine(hashing.combine(rkey, dim), pixkey)
    t = h % sets if sets & (sets - 1) else h & (sets - 1)
    sx = hashing.mix32(h ^ hashing.SALT_A)
    base = (t * n + j) * 2
    x = ops.gather(table, base) + sx
    if not two_d:
        return x
    sy = hashing.mix32(h ^ hashing.SALT_B)
    return x, ops.gather(table, base + 1) + sy


@per_variant("bestcandidate")
def bestcandidate_class(mi, dr):
    Base = screen_sampler_class(mi, dr)

    class BestCandidateSampler(Base):
        """Mitsuba sampler ``bestcandidate`` (see the module docstring)."""
        PLUGIN = "bestcandidate"

        def _configure(self, props):
            self.sets = _int_prop(props, "sets", DEFAULT_SETS, minimum=1)
            if self.sets > 4096:
                raise ValueError(f"bestcandidate: property 'sets' must be in [1, 4096], got {self.sets}")
            self.table_seed = _int_prop(props, "table_seed", 0, minimum=0)
            self._on_sample_count()

        def _on_sample_count(self):
            self._tables.bc = self._ops.table(patterns.best_candidate_sets(self._spp, self.sets, self.table_seed))

        def _sample_1d(self):
            d = self._next_dim()
            return value_bc(self._ops, self._tables.bc, self._spp, self.sets, self._rkey, d,
                            self._sample_index(), self._pixkey, False)

        def _sample_2d(self):
            d = self._next_dim()
            return value_bc(self._ops, self._tables.bc, self._spp, self.sets, self._rkey, d,
                            self._sample_index(), self._pixkey, True)

    return BestCandidateSampler
