"""Package data: the shipped optimised rotation masks (``rotations.npz``, :mod:`vcsampler.optimize`)."""
