"""Owen's nested uniform scrambling of a base-2 point set, in 32-bit fixed point.

Owen (1995, "Randomly permuted (t,m,s)-nets and (t,s)-sequences") permutes the digits of every
coordinate as a tree: bit ``l`` of ``x`` is flipped by a random bit that depends on the ``l`` bits above
it.  The scrambled set keeps every elementary-interval property of the original (a (0,m,2)-net stays
one: each of its elementary intervals maps onto an elementary interval of the same shape), and the
bits below the ``m`` scrambled ones are uniform random -- what a full-depth scramble gives a net of
``2^m`` points, whose points differ only in their top ``m`` bits.

Here the scrambles are drawn from a numpy ``Generator`` as whole tables (one random bit per tree node),
for the offline search of :func:`vcsampler.optimize.bases.net_base`; the sampler plugins scramble with
hashes instead (:mod:`vcsampler.samplers.zsobol`).
"""
from __future__ import annotations

import numpy as np

__all__ = ["owen_scramble"]


def owen_scramble(points, bits: int, rng: np.random.Generator) -> np.ndarray:
    """``points`` (``(n, d)`` uint32 fixed point) Owen-scrambled on their top ``bits`` bits, with uniform
    random bits below; ``rng`` draws one flip per node of each coordinate's tree (``2^bits - 1`` nodes)."""
    p = np.asarray(points, dtype=np.uint64)
    if p.ndim != 2:
        raise ValueError(f"points must be an (n, d) array, got shape {p.shape}")
    if isinstance(bits, bool) or not isinstance(bits, (int, np.integer)) or not 0 <= bits <= 24:
        raise ValueError(f"bits must be an integer in [0, 24], got {bits!r}")
    out = np.zeros_like(p)
    one = np.uint64(1)
    for c in range(p.shape[1]):
        x = p[:, c]
        y = np.zeros_like(x)
        for level in range(bits):
            node = (x >> np.uint64(32 - level)) if level else np.zeros_like(x)  # the bits above this one
            flips = rng.integers(0, 2, 1 << level, dtype=np.uint64)
            bit = (x >> np.uint64(31 - level)) & one
            y |= (bit ^ flips[node.astype(np.int64)]) << np.uint64(31 - level)
        if bits < 32:
            y |= rng.integers(0, 1 << (32 - bits), len(x), dtype=np.uint64)
        out[:, c] = y
    return out.astype(np.uint32)
