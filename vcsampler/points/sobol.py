"""The (0,2)-sequence of the first two Sobol' dimensions, in 32-bit fixed point.

Point ``k`` is ``(van der Corput(k), Sobol_2(k))`` (Sobol' 1967; the first two dimensions of pbrt-v4's
``SobolSampler``): dimension 0 is the base-2 radical inverse, the bit reversal of the index;
dimension 1 has the Pascal matrix mod 2 as generator, direction numbers ``v_0 = 2^31``,
``v_{j+1} = v_j ^ (v_j >> 1)``.  For ``n = 2^m`` the first ``n`` points are a (0,m,2)-net: one point in
every elementary interval of area ``1/n``.

:func:`reverse_bits32` and :func:`sobol_2` use only ``^``, ``>>``, ``<<``, ``&`` and ``*`` on unsigned
32-bit integers, so they run on numpy ``uint32`` arrays and inside Dr.Jit kernels (``mi.UInt32``)
alike: the sampler plugins (``vcsampler`` pattern ``net``, ``zsobol``) and the test battery's
reference discrepancy (:mod:`vcsampler.check.battery`) share this one definition.
"""
from __future__ import annotations

import numpy as np

__all__ = ["reverse_bits32", "sobol_2", "sobol_02"]


def reverse_bits32(x):
    """Reverse the 32 bits of ``x`` (the base-2 radical inverse of an index, as fixed point)."""
    x = ((x >> 1) & 0x55555555) | ((x & 0x55555555) << 1)
    x = ((x >> 2) & 0x33333333) | ((x & 0x33333333) << 2)
    x = ((x >> 4) & 0x0F0F0F0F) | ((x & 0x0F0F0F0F) << 4)
    x = ((x >> 8) & 0x00FF00FF) | ((x & 0x00FF00FF) << 8)
    return (x >> 16) | (x << 16)


def sobol_2(k, nbits: int = 32):
    """Second Sobol' dimension (Pascal matrix mod 2) of index ``k``, from its low ``nbits`` bits."""
    out = k & 0  # zero of the right type and width
    v = 1 << 31
    for i in range(nbits):
        out = out ^ (((k >> i) & 1) * v)
        v = v ^ (v >> 1)
    return out


def sobol_02(n: int) -> np.ndarray:
    """``(n, 2)`` uint32: the first ``n`` points of the (0,2)-sequence (divide by ``2^32`` for [0, 1))."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= 2 ** 31:
        raise ValueError(f"n must be an integer in [1, 2^31], got {n!r}")
    k = np.arange(n, dtype=np.uint32)
    return np.stack([reverse_bits32(k), sobol_2(k, max(1, int(n - 1).bit_length()))], axis=1)
