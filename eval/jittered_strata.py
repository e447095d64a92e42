"""Whether the 1D strata should be jittered independently instead of rotated together.

A 1D dimension of ``vcsampler`` gives the ``n`` samples of a pixel the strata ``[k/n, (k+1)/n)`` and
one offset ``u / n`` inside them all, ``u`` the rank mask's value at the pixel (the paper's dither array
under the dimension's toroidal shift): a rotated grid, the 1D rank-1 lattice.  The alternative measured
here gives every stratum its own offset, ``(k + u_k) / n``, with ``u_k`` read from the same rank mask
under a toroidal shift of its own per (dimension, stratum): jittered sampling whose jitters are blue
noise across the screen, stratum by stratum.

Every sample stays exactly uniform: its stratum is uniform (the permuted, cyclically offset stratum of
the default, unchanged) and ``u_k`` uniform on ``[0, 1)`` under its uniformly random shift and the
jitter inside the rank's level (the default's argument, docs/samplers.md), so ``(k + u_k) / n`` is
uniform on ``[0, 1)``.  In spectral variants the offset keeps its block ``{u + a/W}``
(``hero_offset_block``): the top ``log2 W`` bits of ``u_k`` are those of the shared ``u`` (W a power of
two), so the ``n W`` hero wavelengths still fill their strata.

Against the rotated grid, the variance of jittered strata is the same on a step (only the stratum the
step cuts errs, by the same law), ``n`` times lower on a smooth non-periodic integrand (the rotated
grid errs by ``(f(1) - f(0)) (u - 1/2) / n``, jittered strata by ``n`` independent terms ``O(1/n^2)``),
and higher on a periodic one, which the rotated grid integrates exactly below frequency ``n``.

1. **Sampler level** (always): 64x64 pixels, every pixel the same 1D integrand, ``--integrands``
   of each family (steps ``1[x < t]``; ramps ``exp(a (x - b))``; waves ``sin(2 pi (m x + phi))``,
   ``m <= 8``; free flights in a slab, ``1[t(x) < d] exp(-c t(x))`` with ``t = -ln(1 - x) / s``) and
   4 toroidal shifts each; plain and blurred (sigma = 1 px) MSE of ``independent`` over the design's,
   higher is better.
2. **Scenes** (``--scene``, repeatable): renders with the jittered strata paired with the default on
   the same seeds; ratios jittered / default of plain and blurred MSE with 95 % intervals (delta
   method on the paired means; < 1: jitter helps).  ``--variant`` a spectral variant checks the hero
   wavelengths' case; ``--ref-sampler independent`` for scenes with media (the harness's rule).

    python eval/jittered_strata.py
    python eval/jittered_strata.py --spp 4,16 --scene dof_motion
    python eval/jittered_strata.py --scene scenes/heldout/fog.xml --ref-sampler independent --seeds 64
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

PLUGIN = "vcsampler_jittered_strata"
FAMILIES = ("steps", "ramps", "waves", "flights")
FILM = 64


def integrand(family: str, rng: np.random.Generator):
    """One random integrand of ``family`` on ``[0, 1)`` (see the module docstring)."""
    if family == "steps":
        t = rng.random()
        return lambda x: (x < t).astype(float)
    if family == "ramps":
        a, b = rng.uniform(-4, 4), rng.random()
        return lambda x: np.exp(a * (x - b))
    if family == "waves":
        m, ph = rng.integers(1, 9), rng.random()
        return lambda x: np.sin(2 * np.pi * (m * x + ph))
    if family == "flights":
        s, d, c = rng.uniform(0.5, 3), rng.uniform(0.3, 2), rng.uniform(0, 2)

        def flight(x):
            t = -np.log1p(-np.minimum(x, 1 - 1e-12)) / s
            return np.where(t < d, np.exp(-c * t), 0.0)
        return flight
    raise ValueError(f"family must be one of {', '.join(FAMILIES)}, got {family!r}")


def _mask_values(ranks: np.ndarray, shift, rng: np.random.Generator) -> np.ndarray:
    """The rank mask's values ``(r + jitter) / M^2`` on the film under the toroidal shift ``shift``."""
    m = ranks.shape[0]
    v = np.roll(ranks, (-int(shift[1]), -int(shift[0])), axis=(0, 1))[:FILM, :FILM]
    return (v + rng.random(v.shape)) / (m * m)


def sampler_level(counts=(2, 4, 8, 16), integrands: int = 24, shifts: int = 4, seed: int = 0) -> dict:
    """``{(n, family): {"rotated", "jittered"}: (plain, blurred)}``: ``independent``'s MSE over each
    design's, mean over the integrands and shifts (higher is better)."""
    from scipy.ndimage import gaussian_filter

    from vcsampler.samplers.vcsampler import resolve_mask
    ranks = resolve_mask().ranks.astype(np.float64)
    grid = (np.arange(1 << 18) + 0.5) / (1 << 18)
    rng = np.random.default_rng(seed)
    out = {}
    for n in counts:
        for family in FAMILIES:
            acc = {d: np.zeros(2) for d in ("rotated", "jittered", "independent")}
            frng = np.random.default_rng([seed, n, FAMILIES.index(family)])
            for _ in range(integrands):
                f = integrand(family, frng)
                exact = f(grid).mean()
                for _ in range(shifts):
                    sh = rng.integers(0, ranks.shape[0], (n + 1, 2))
                    u = _mask_values(ranks, sh[0], rng)
                    errs = {"rotated": np.mean([f((k + u) / n) for k in range(n)], axis=0) - exact,
                            "jittered": np.mean([f((k + _mask_values(ranks, sh[k + 1], rng)) / n)
                                                 for k in range(n)], axis=0) - exact,
                            "independent": np.mean([f(rng.random((FILM, FILM))) for _ in range(n)], axis=0) - exact}
                    for d, e in errs.items():
                        acc[d] += (np.mean(e * e), np.mean(gaussian_filter(e, 1.0, mode="wrap") ** 2))
            ind = acc.pop("independent")  # inf: the design integrates the family exactly (to rounding)
            out[n, family] = {d: tuple(np.where(a > 1e-20 * ind, ind / np.maximum(a, 1e-300), np.inf))
                              for d, a in acc.items()}
    return out


def jittered_class():
    """The plain sampler class: ``vcsampler`` whose 1D strata take their own offsets (module docstring)."""
    from vcsampler.samplers import hashing
    from vcsampler.samplers.vcsampler import (
        Values,
        VCSampler,
        _scale_down,
        _stratum_index,
        dimension_key,
        fixed_fraction,
        hero_offset_block,
    )

    class JitteredValues(Values):
        def value_1d(self, lanes, dim):
            ops, n, w = self.ops, self.n, self.wavelengths
            if n == 1 or w & (w - 1):  # one stratum / a block count that is not a power of two: the default
                return Values.value_1d(self, lanes, dim)
            key, okey = dimension_key(lanes.rkey, dim), hashing.offset_key(dim)
            k = _stratum_index(ops, hashing.combine(key, lanes.pixkey), lanes.index, n)
            u = self._offset_1d(lanes, key, okey, hashing.mix32(hashing.SALT_A ^ (k * hashing.GOLDEN)))
            if w > 1:  # the shared offset's block of 1/W, the stratum's own value inside it
                b = w.bit_length() - 1
                shared = self._offset_1d(lanes, key, okey, hashing.SALT_A)
                u = ((shared >> (32 - b)) << (32 - b)) + (u >> b)
                u = u + fixed_fraction(hero_offset_block(k, n, w), w)
            return fixed_fraction(k, n) + _scale_down(u, n)

    class JitteredSampler(VCSampler):
        """vcsampler with jittered 1D strata (see the module docstring)."""

        PLUGIN = PLUGIN
        VALUES = JitteredValues

    return JitteredSampler


def register() -> str:
    """Register the jittered-strata sampler under :data:`PLUGIN` in the active (llvm / cuda) variant."""
    from vcsampler.samplers import register_subclass
    return register_subclass(PLUGIN, jittered_class(), "jittered_strata")


def main(argv=None) -> dict:
    from vcsampler.harness import diagnostics
    from vcsampler.validation import arg_int
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spp", default="2,4,8,16", help="sample counts, comma-separated (default 2,4,8,16)")
    ap.add_argument("--integrands", type=arg_int(1, 4096), default=24,
                    help="sampler level: integrands per family (default 24)")
    ap.add_argument("--scene", action="append", default=[], help="built-in scene name or scene file (repeatable)")
    ap.add_argument("--variant", default="llvm_ad_rgb", help="Mitsuba variant of the renders (default llvm_ad_rgb)")
    ap.add_argument("--ref-sampler", default="multijitter", help="sampler of the references (default multijitter)")
    diagnostics.add_render_options(ap, cache="out/strata_cache", seeds=32)
    args = ap.parse_args(argv)
    try:
        counts = tuple(int(c) for c in args.spp.split(","))
    except ValueError:
        ap.error(f"--spp must be comma-separated integers in [2, 256], got {args.spp!r}")
    if not all(2 <= c <= 256 for c in counts):
        ap.error(f"--spp must be comma-separated integers in [2, 256], got {args.spp!r}")
    table = sampler_level(counts, args.integrands)
    print("sampler level: independent's MSE over the design's (higher is better), plain / blurred 1 px")
    print("| spp | family | rotated (default) | jittered |")
    print("|---|---|---|---|")
    for (n, fam), v in table.items():
        cell = lambda r: "exact" if np.isinf(r) else f"{r:.2f}"  # noqa: E731
        print(f"| {n} | {fam} | " + " | ".join(f"{cell(p)} / {cell(b)}" for p, b in (v["rotated"], v["jittered"]))
              + " |")
    scenes_out = {}
    if args.scene:
        import mitsuba as mi
        try:
            mi.set_variant(args.variant)
        except Exception:  # noqa: BLE001 -- Mitsuba raises its own types for unknown variants
            ap.error(f"--variant must be one of {', '.join(mi.variants())}, got {args.variant!r}")
        import vcsampler
        vcsampler.register()
        name = register()
        print(f"\n{args.size} px, {args.seeds} seeds, {args.variant}; jittered / default, 95 % intervals")
        print("| scene | spp | MSE | blurred 1 px |")
        print("|---|---|---|---|")
        for s in args.scene:
            r = scenes_out[s] = diagnostics.paired_scene_ratios(s, name, counts, args.seeds, args.size, args.cache,
                                                                args.ref_spp, args.ref_sampler)
            for spp, cells in r.items():
                print(f"| {Path(s).stem} | {spp} | " + " | ".join(f"{c[0]:.3f} [{c[1]:.3f}, {c[2]:.3f}]"
                                                               for c in cells) + " |", flush=True)
    return {"sampler_level": table, "scenes": scenes_out}


if __name__ == "__main__":
    main()
