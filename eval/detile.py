"""Whether the masks' 64-px period can be broken by a ramp of the values, and what the ramp costs.

Every pixel of a render reads a 2D dimension's rotation mask under one toroidal offset, so the
values -- and, where the integrand is the same 64 px apart, the error -- repeat with the masks' period
(the harness's tiling check, docs/harness.md).  Adding a deterministic field ``c(p)`` to every pixel's
value, ``u -> u + c(p) (mod 1)``, keeps each sample exactly uniform (``u`` is uniform, and so is
``u + c`` for any fixed ``c``) and breaks the period when ``c(p + 64) != c(p)``.  The ramp here is
``c(p) = k (m_x, m_y) / 128`` with ``(m_x, m_y)`` the pixel modulo the rank mask's 128 px (so ``c``
wraps continuously, and tiles 64 px apart differ by half a cell for odd ``k``), on the 2D dimensions
that read optimised masks.  Its cost is that neighbours' values no longer keep the arrangement the
masks were optimised for: they drift by ``k / 128`` of the cell per pixel.

Printed per scene: the tiling check at 64 px (1 = no period) of the default and of each ramp, and the
ramp's plain and blurred (sigma 1 and 2 px) MSE over the default's, on the same seeds.  Harness
scenes (built-in names) at ``--size`` (at least 128, so that the period fits twice), references from
``--cache`` (rendered there when missing).

    python eval/detile.py --spp 1 --scene dof_motion --scene cornell
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

PLUGIN = "vcsampler_ramp"
RANK_SIDE = 128  # the pixel modulo the rank mask, (mx, my): the ramp's period


class _Ramped:
    """A 2D optimised-mask reader (``OptimizedRotation``) whose values are shifted by ``k (mx, my) / 128``
    for the lanes it was made for."""

    def __init__(self, base, lanes, step: int):
        self.base, self.lanes, self.step = base, lanes, step

    def __call__(self, key, okey, dim, rx, ry, state):
        u1, u2 = self.base(key, okey, dim, rx, ry, state)
        return u1 + self.lanes.mx * self.step, u2 + self.lanes.my * self.step


def ramp_class(k: int):
    """The plain sampler class: ``vcsampler`` with the ramp of slope ``k / 128`` on its optimised 2D masks."""
    from vcsampler.samplers.vcsampler import Values, VCSampler
    if not 1 <= k < RANK_SIDE:
        raise ValueError(f"k must be an integer in [1, {RANK_SIDE}), got {k!r}")
    step = (k * (1 << 32) // RANK_SIDE) & 0xFFFFFFFF

    class RampValues(Values):
        def value_2d(self, lanes, dim, may_be_film=True):
            if self.optimized is None:
                return Values.value_2d(self, lanes, dim, may_be_film)
            base, self.optimized = self.optimized, _Ramped(self.optimized, lanes, step)
            try:
                return Values.value_2d(self, lanes, dim, may_be_film)
            finally:
                self.optimized = base

    class RampSampler(VCSampler):
        """vcsampler with its optimised 2D values ramped (see the module docstring)."""

        PLUGIN = PLUGIN
        VALUES = RampValues

    return RampSampler


def register(k: int) -> str:
    """Register the ramped sampler of slope ``k / 128`` under :data:`PLUGIN` (llvm / cuda variants)."""
    from vcsampler.samplers import register_subclass
    return register_subclass(PLUGIN, ramp_class(k), "detile")


def _measure(source, ref, name: str, args) -> np.ndarray:
    """Mean over the seeds of (tiling at 64 px, MSE, blurred MSE 1 px, 2 px) of sampler ``name``."""
    from vcsampler.harness import diagnostics
    ms = diagnostics.measure_renders(source, {"type": name, "sample_count": args.spp}, args.spp, args.seeds, ref,
                                     args.cache, (1.0, 2.0), (64,))
    return np.array([(m["tiling64"], m["mse"], m["mse_blur1"], m["mse_blur2"]) for m in ms]).mean(axis=0)


def main(argv=None) -> dict:
    from vcsampler.harness import diagnostics
    from vcsampler.validation import arg_int
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", action="append", required=True, help="built-in scene name (repeatable)")
    ap.add_argument("--spp", type=arg_int(1, 256), default=1, help="sample count (default 1)")
    ap.add_argument("--k", default="1", help="ramp slopes k (of k/128 per pixel), comma-separated (default 1)")
    diagnostics.add_render_options(ap, cache="out/detile_cache", seeds=8, size=128, min_size=128)
    args = ap.parse_args(argv)
    try:
        ks = [int(k) for k in args.k.split(",")]
    except ValueError:
        ap.error(f"--k must be comma-separated integers in [1, {RANK_SIDE}), got {args.k!r}")
    if not all(1 <= k < RANK_SIDE for k in ks):
        ap.error(f"--k must be integers in [1, {RANK_SIDE}), got {args.k!r}")
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    import vcsampler
    from vcsampler.harness import references, scenes, sources
    for s in args.scene:
        scenes.check_scene(s)
    vcsampler.register()
    out = {}
    print(f"{args.spp} spp, {args.size} px, {args.seeds} seeds; ramp / default")
    print("| scene | tiling 64 px, default | k | tiling | MSE | blurred 1 px | blurred 2 px |")
    print("|---|---|---|---|---|---|---|")
    for s in args.scene:
        source = sources.BuiltinScene(s, args.size, mi.variant())
        ref, _ = references.cached_reference(args.cache, source, args.ref_spp)
        base = _measure(source, ref, "vcsampler", args)
        out[s] = {0: base}
        for k in ks:
            v = out[s][k] = _measure(source, ref, register(k), args)
            ratios = " | ".join(f"{v[i] / base[i]:.3f}" for i in (1, 2, 3))
            print(f"| {s} | {base[0]:.2f} | {k} | {v[0]:.2f} | {ratios} |", flush=True)
    return out


if __name__ == "__main__":
    main()
