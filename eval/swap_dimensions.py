"""Which dimensions carry a sampler's error: renders with some of vcsampler's requests served by zsobol.

A diagnostic for one scene and one sample count.  The *swap sampler* defined here is ``vcsampler``
(the default configuration) except that the requests whose index (0 = the film position, then every
``next_1d`` / ``next_2d`` call in Mitsuba's order: aperture, time, then the integrator's) is in a
chosen set get the value ``zsobol`` would have returned for that request -- ``zsobol``'s own
dimension numbering and hashes, so a set holding every request renders ``zsobol``'s image bit for bit,
and the empty set ``vcsampler``'s (the tests check both; bit for bit with a box reconstruction filter,
as the harness's scenes have -- with a wider filter Mitsuba's splatting order alone makes two renders
of one sampler differ by float rounding).  Comparing the blurred and plain MSE of, say,
"film from zsobol" and "everything but the film from zsobol" with both samplers says which part of the
sample vector a difference between them comes from.  Each sample stays exactly uniform (each request
is one of the two samplers' values); only the cross-dimension structure between swapped and kept
requests is that of two independent constructions.

Printed per set: plain MSE, blurred MSE (Gaussian sigma 1 and 2 px, :mod:`vcsampler.harness.metrics`)
with 95 % intervals over the seeds, and the ratio to ``vcsampler``'s (< 1: the set from ``zsobol`` is
better).  References come from the harness's cache (``--cache``, rendered there when missing, as
``vcsampler eval`` does).  Run, e.g.::

    python eval/swap_dimensions.py --scene dof_motion --spp 4 --seeds 64 --swap 0 --swap 3 --swap 1-40

``--scene`` takes a built-in scene name or a scene file; ``--swap`` a set of request indices (``0``,
``1,2``, ``1-40``), repeatable; ``vcsampler`` and ``zsobol`` themselves are always rendered;
``--property KEY=VALUE`` sets a property of ``vcsampler`` and of the swap sampler (e.g.
``wavelength_samples=1``).  Request indices past the scene's last request change nothing.
``--zsobol-offset D`` numbers zsobol's dimensions from ``D`` in the swapped sets: zsobol's digit
permutations (as pbrt-v4's) depend on the dimension but not on the seed, so the ordering of its
pixels in one dimension is the same in every render; ``--swap 0-99 --zsobol-offset 100`` is zsobol
with other fixed orderings, which shows how much its error on one scene owes to that draw.  The
sample count must be a power of two (``zsobol`` rounds up to one).  Llvm / cuda variants only.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

PLUGIN = "vcsampler_swap"


def parse_set(text: str) -> tuple[int, ...]:
    """``"0"``, ``"1,2"``, ``"1-40"`` (or a mix) -> sorted request indices."""
    out = set()
    for part in text.split(","):
        part = part.strip()
        lo, sep, hi = part.partition("-")
        if not lo.isdigit() or (sep and not (hi.isdigit() and int(hi) >= int(lo))):
            raise ValueError(f"--swap: request indices such as '0', '1,2' or '1-40' (a <= b) are expected, "
                             f"got {text!r}")
        out.update(range(int(lo), int(hi) + 1) if sep else (int(lo),))
    return tuple(sorted(out))


def swap_class(swapped: tuple[int, ...], offset: int = 0):
    """The plain (variant-independent) swap sampler class serving the requests ``swapped`` from zsobol,
    whose dimension numbering starts at ``offset`` (0: zsobol's own)."""
    from vcsampler.samplers import zsobol
    from vcsampler.samplers.vcsampler import VCSampler

    class SwapSampler(VCSampler):
        """vcsampler with the requests in ``SWAPPED`` served by zsobol (see the module docstring)."""

        PLUGIN = PLUGIN
        SWAPPED = tuple(swapped)
        OFFSET = int(offset)

        def _configure(self, params):
            VCSampler._configure(self, params)
            if self._spp & (self._spp - 1):
                raise ValueError(f"{PLUGIN}: sample_count must be a power of two (zsobol's), got {self._spp}")
            self._tables.perms = self._ops.table(zsobol.DIGIT_PERMUTATIONS)

        def _seed_pixels(self, lx, ly):
            VCSampler._seed_pixels(self, lx, ly)
            zsobol.ZSobolSampler._seed_pixels(self, lx, ly)

        def _extra_state(self):
            return VCSampler._extra_state(self) + (self._morton, self._zdim)

        def _set_pass_state(self):
            VCSampler._set_pass_state(self)
            if self._jit:
                self._zdim = self.mi.UInt32(self.OFFSET)  # zsobol's dimension counter (a 2D request takes two)

        def _swapped(self, request):
            cond = request == 0xFFFFFFFF  # all false
            for r in self.SWAPPED:
                cond = cond | (request == r)
            return cond

        def _zsobol_index(self):
            return (self._morton << self._layout.log2_spp) | self._sample_index()

        def _sample_1d(self):
            request, zd = self._dim, self._zdim
            self._zdim = zd + 1
            ours = VCSampler._sample_1d(self)
            theirs = zsobol.value_1d(self._ops, self._tables.perms, self._layout, self._rkey, zd,
                                     self._zsobol_index())
            return self.dr.select(self._swapped(request), theirs, ours)

        def _sample_2d(self):
            request, zd = self._dim, self._zdim
            self._zdim = zd + 2
            ox, oy = VCSampler._sample_2d(self)
            tx, ty = zsobol.value_2d(self._ops, self._tables.perms, self._layout, self._rkey, zd,
                                     self._zsobol_index())
            s = self._swapped(request)
            return self.dr.select(s, tx, ox), self.dr.select(s, ty, oy)

    return SwapSampler


def register(swapped: tuple[int, ...], offset: int = 0) -> str:
    """Register the swap sampler for ``swapped`` (zsobol dimensions from ``offset``) under :data:`PLUGIN` in
    the active variant."""
    from vcsampler.samplers import register_subclass
    return register_subclass(PLUGIN, swap_class(swapped, offset), "swap_dimensions")


def _stats(vals) -> tuple[float, float]:
    v = np.asarray(vals, dtype=np.float64)
    return float(v.mean()), float(1.96 * v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan")


def main(argv=None) -> int:
    from vcsampler.harness import diagnostics
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", required=True, help="built-in scene name or a scene file")
    ap.add_argument("--spp", type=int, default=4, help="sample count, a power of two (default 4)")
    ap.add_argument("--swap", action="append", default=[], help="request indices from zsobol (repeatable)")
    ap.add_argument("--zsobol-offset", type=int, default=0,
                    help="zsobol dimension of request 0 in the swapped sets (default 0: zsobol's own numbering)")
    diagnostics.add_render_options(ap, cache="out/swap_cache")
    ap.add_argument("--variant", default=None, help="Mitsuba variant, llvm_* or cuda_* (default: llvm_ad_rgb)")
    ap.add_argument("--property", action="append", default=[], metavar="KEY=VALUE",
                    help="a property of vcsampler (and of the swap sampler), e.g. wavelength_samples=1 (repeatable)")
    args = ap.parse_args(argv)
    if args.variant and not args.variant.startswith(("llvm", "cuda")):
        ap.error(f"--variant must be a llvm_* or cuda_* variant (the swap sampler is wavefront only), got "
                 f"{args.variant!r}")
    props = {}
    for item in args.property:
        key, sep, value = item.partition("=")
        if not sep or not key:
            ap.error(f"--property must be KEY=VALUE, got {item!r}")
        props[key] = int(value) if value.lstrip("-").isdigit() else value
    try:
        swaps = [(s, parse_set(s)) for s in args.swap]
    except ValueError as e:
        ap.error(str(e))
    if args.spp < 1 or args.spp & (args.spp - 1):
        ap.error(f"--spp must be a power of two >= 1, got {args.spp}")
    if not 0 <= args.zsobol_offset < 1 << 20:
        ap.error(f"--zsobol-offset must be in [0, {1 << 20}), got {args.zsobol_offset}")
    if args.seeds < 2:
        ap.error(f"--seeds must be >= 2, got {args.seeds}")
    sets = [("vcsampler", ()), ("zsobol", None)] + swaps

    import mitsuba as mi

    import vcsampler
    mi.set_variant(args.variant or "llvm_ad_rgb")
    from vcsampler.harness import references, sources
    source = sources.scene_source(args.scene, args.size, mi.variant())
    ref, _ = references.cached_reference(args.cache, source, args.ref_spp)
    vcsampler.register()
    rows = {}
    print(f"{source.label} at {args.size}px, {args.spp} spp, {args.seeds} seeds ({mi.variant()}); "
          f"'a-b': requests a..b from zsobol" + (f", its dimensions numbered from {args.zsobol_offset}"
                                                 if args.zsobol_offset else ""))
    print("| requests from zsobol | MSE | blurred MSE, 1 px | blurred MSE, 2 px | MSE / vcsampler's | "
          "blurred 1 px / vcsampler's |")
    print("|---|---|---|---|---|---|")
    for label, swapped in sets:
        name = "zsobol" if swapped is None else register(swapped, args.zsobol_offset)
        extra = {} if swapped is None else props  # zsobol takes none of vcsampler's properties
        ms = diagnostics.measure_renders(source, {"type": name, "sample_count": args.spp, **extra}, args.spp,
                                         args.seeds, ref, args.cache, (1.0, 2.0))
        rows[label] = {k: _stats([m[k] for m in ms]) for k in ("mse", "mse_blur1", "mse_blur2")}
        base = rows["vcsampler"]
        cells = [f"{rows[label][k][0]:.4g} ± {rows[label][k][1] / rows[label][k][0] * 100:.0f} %"
                 for k in ("mse", "mse_blur1", "mse_blur2")]
        ratios = [f"{rows[label][k][0] / base[k][0]:.3f}" for k in ("mse", "mse_blur1")]
        shown = "none (vcsampler)" if swapped == () else "all (zsobol)" if swapped is None else label
        print(f"| {shown} | " + " | ".join(cells + ratios) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
