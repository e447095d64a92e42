"""The ``bestcandidate`` Mitsuba sampler: progressive best-candidate sets, randomly shifted per pixel.

.. pluginparameters::

 * - name
   - type
   - default
   - meaning
 * - ``sample_count``
   - int in [1, 2**20]
   - 4
   - samples per pixel (the points per best-candidate set)
 * - ``seed``
   - int >= 0
   - 0
   - sampler seed, combined with the render seed
 * - ``sets``
   - int in [1, 4096]
   - 16
   - number of precomputed best-candidate sets (the table)
 * - ``table_seed``
   - int >= 0
   - 0
   - seed of the first set (set ``t`` uses ``table_seed + t``)
 * - ``film_width``, ``film_height``, ``film_offset_x``, ``film_offset_y``, ``block_size``
   - int
   - set by ``vcsampler.bind``
   - the film binding (:mod:`vcsampler.samplers.binding`)

Design
------
In the spirit of pbrt-v2's ``BestCandidateSampler`` (Pharr and Humphreys 2010, Section 7.5), which
tiled one precomputed best-candidate pattern over the image and added random offsets (mod 1) to the
other dimensions: a table holds ``sets`` independent progressive Mitchell best-candidate sets
(Mitchell 1991; :func:`vcsampler.points.best_candidate`) of ``sample_count`` points on the unit
torus.  In dimension ``d`` pixel ``p`` uses set ``t = h % sets`` and a toroidal shift ``(sx, sy)``,
both from a hash ``h`` of (seed, dimension, round, pixel); sample ``j`` is point ``j`` of that set,
shifted mod 1 (2D dimensions), or the first coordinate of it (1D dimensions).  Because the set is
progressive, the first ``k`` samples of every pixel are already well spread, and a uniformly random
shift makes every sample exactly uniform.  The shifts are white noise across the screen: this is the
per-pixel blue-noise peer (good sets in every pixel, no screen-space correlation) for comparisons.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from . import hashing, patterns
from .base import PropertyReader, ScreenParameters, ScreenSampler

DEFAULT_SETS = 16


@dataclass(frozen=True)
class Parameters:
    """Every property of a ``bestcandidate`` plugin, read and checked."""

    screen: ScreenParameters
    sets: int = DEFAULT_SETS
    table_seed: int = 0


class Lanes(NamedTuple):
    """Per-lane inputs of a sample value (Dr.Jit ``UInt32`` or numpy ``uint32`` arrays)."""

    rkey: object    # round key: hash of (seed property, render seed, round)
    index: object   # index of the lane's sample in its pixel
    pixkey: object  # hash of the absolute pixel coordinates


def value_bc(ops, table, n: int, sets: int, lanes: Lanes, dim, two_d: bool):
    """Fixed-point value(s) of dimension ``dim`` (``table``: ops table of ``sets`` sets of ``n`` points)."""
    h = hashing.combine(hashing.combine(lanes.rkey, dim), lanes.pixkey)
    t = h % sets if sets & (sets - 1) else h & (sets - 1)
    sx = hashing.mix32(h ^ hashing.SALT_A)
    base = (t * n + lanes.index) * 2
    x = ops.gather(table, base) + sx
    if not two_d:
        return x
    sy = hashing.mix32(h ^ hashing.SALT_B)
    return x, ops.gather(table, base + 1) + sy


class BestCandidateSampler(ScreenSampler):
    """Mitsuba sampler ``bestcandidate``: parameters and design in :mod:`vcsampler.samplers.bestcandidate`."""

    PLUGIN = "bestcandidate"

    @classmethod
    def read_parameters(cls, props: PropertyReader) -> Parameters:
        return Parameters(ScreenParameters.read(props), props.integer("sets", DEFAULT_SETS, 1, 4096),
                          props.integer("table_seed", 0, minimum=0))

    def _configure(self, params: Parameters) -> None:
        ScreenSampler._configure(self, params.screen)
        self.sets, self.table_seed = params.sets, params.table_seed
        self._on_sample_count()

    def _on_sample_count(self):
        self._tables.bc = self._ops.table(patterns.best_candidate_sets(self._spp, self.sets, self.table_seed))

    def _value(self, two_d: bool):
        lanes = Lanes(self._rkey, self._sample_index(), self._pixkey)
        return value_bc(self._ops, self._tables.bc, self._spp, self.sets, lanes, self._next_dim(), two_d)

    def _sample_1d(self):
        return self._value(False)

    def _sample_2d(self):
        return self._value(True)
