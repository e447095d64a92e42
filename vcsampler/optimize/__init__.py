"""Optimised rotation masks for the ``vcsampler`` plugin: per-pixel lattice shifts whose error is blue noise.

* :mod:`.integrands` -- the training integrands (edges, image-row/column edges, smooth bumps) and the
  error table of a base set;
* :mod:`.anneal` -- the swap optimiser (simulated annealing of a permutation under the filtered-error
  energy);
* :mod:`.bases` -- the rigid point sets the masks move (rank-1 lattices; Latin sets where lattices
  are degenerate);
* :mod:`.rotations` -- masks per sample count, their files, the shipped set, and why every sample
  stays exactly uniform.

``vcsampler optimize`` (:mod:`vcsampler.cli.optimize`) runs it from the command line.
"""
from .rotations import (
                        DEFAULT_COUNTS,
                        RotationFileError,
                        RotationMasks,
                        RotationSet,
                        TrainingConfig,
                        default_rotations,
                        initial_assignment,
                        lattice_sets,
                        load_rotations,
                        optimize_count,
                        optimize_rotations,
                        value_sets,
)

__all__ = ["DEFAULT_COUNTS", "RotationFileError", "RotationMasks", "RotationSet", "TrainingConfig",
           "default_rotations", "initial_assignment", "lattice_sets", "load_rotations", "optimize_count",
           "optimize_rotations", "value_sets"]
