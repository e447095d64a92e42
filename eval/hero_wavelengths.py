"""1D sets for hero-wavelength sampling: the plain stratified set against the block-offset set.

Mitsuba's spectral variants turn one 1D sample ``x`` into ``W = 4`` wavelengths ``x + i/W``.  For
each sample count this prints the mean squared integration error, over the offset ``u`` uniform on
``[0, 1)``, of the plugin's two 1D sets -- ``(k + u)/n`` (``wavelength_samples = 1``) and
``(k + {u + a_k/W})/n`` with ``a_k = floor(k gcd(n, W) / n)`` (the default in spectral variants,
:func:`vcsampler.samplers.vcsampler.hero_offset_block`) -- on three families: 256 steps ``1[x < t]``
and 64 smooth waves ``exp(a x) cos(b x + c)`` (:mod:`vcsampler.optimize.integrands`, the 1D masks'
families), and 64 sums over the four hero wavelengths ``sum_i w(x + i/4)`` of waves of higher frequency
(``a`` in [-1.5, 1.5], ``b`` in [0, 40]; 1/4-periodic: what a spectral render integrates with the 1D
sample, a spectrum seen through the inverse CDF of its wavelength distribution).  Ratios old / new:
> 1, the new set is better.
Run: ``python eval/hero_wavelengths.py [--counts 1,2,3,4,6,8,12,16,32]``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

#: offsets u of the table (midpoints of a fine grid)
OFFSETS = 4096
WAVELENGTHS = 4


def one_d_sets(n: int, w: int) -> np.ndarray:
    """``(OFFSETS, n)``: the plugin's 1D set for every offset ``u`` (``w = 1``: the plain stratified set)."""
    from vcsampler.samplers.vcsampler import hero_offset_block
    u = (np.arange(OFFSETS) + 0.5) / OFFSETS
    k = np.arange(n, dtype=np.uint32)
    a = np.asarray(hero_offset_block(k, n, w), dtype=np.float64)
    return (k[None, :] + np.mod(u[:, None] + a[None, :] / w, 1.0)) / n


def hero_sums(waves: np.ndarray):
    """The functions ``x -> sum_i wave(x + i/4)`` of the waves ``(a, b, c)`` (rows of ``waves``)."""
    def f(x):
        x = np.asarray(x, dtype=np.float64)[..., None]
        out = 0.0
        for i in range(WAVELENGTHS):
            y = np.mod(x + i / WAVELENGTHS, 1.0)
            out = out + np.exp(waves[:, 0] * y) * np.cos(waves[:, 1] * y + waves[:, 2])
        return out
    return f


def main(argv=None) -> int:
    from vcsampler.validation import arg_int_list
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=arg_int_list(1, 4096), default="1,2,3,4,6,8,12,16,32")
    args = ap.parse_args(argv)
    from vcsampler.optimize import integrands
    rng = np.random.default_rng(5)
    steps, waves = integrands.steps_1d(256, rng), integrands.waves_1d(64, rng)
    params = np.column_stack([rng.uniform(-1.5, 1.5, 64), rng.uniform(0, 40, 64), rng.uniform(0, 2 * np.pi, 64)])
    hero = hero_sums(params)
    grid = (np.arange(1 << 18) + 0.5) / (1 << 18)
    exact = hero(grid).mean(axis=0)
    print("| spp | steps: plain / hero set | waves | 1/4-periodic hero sums |")
    print("|---|---|---|---|")
    for n in args.counts:
        old, new = one_d_sets(n, 1), one_d_sets(n, WAVELENGTHS)
        cells = []
        for fam in (steps, waves):
            e_old = (integrands.error_table(old, fam) ** 2).mean()
            e_new = (integrands.error_table(new, fam) ** 2).mean()
            cells.append(f"{e_old:.3g} / {e_new:.3g} ({e_old / e_new:.2f}x)")
        h_old = ((hero(old).mean(axis=1) - exact) ** 2).mean()
        h_new = ((hero(new).mean(axis=1) - exact) ** 2).mean()
        cells.append(f"{h_old:.3g} / {h_new:.3g} ({h_old / h_new:.1f}x)")
        print(f"| {n} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
