"""Is a sampler's mean image that of ``independent``?  The bias check without a reference, on seeds that do not alias.

The harness's bias check (``vcsampler eval``, docs/harness.md "Bias check") tests each sampler's mean
over the seeds 0..K-1 against a rendered reference.  Two things it cannot rule out by itself: the
reference's own error, and Mitsuba's seed aliasing (its samplers' render with seed ``k + spp`` repeats
the patterns of seed ``k`` one pixel over, docs/check.md, so their renders at consecutive seeds are not
independent).  This script renders a scene with each sampler at seeds ``stride * k`` (``--stride``,
default 1009: no two of them alias below 1009 spp) and compares each sampler's mean luminance image
with ``independent``'s, which is unbiased by construction:

* ``mean z^2``: the mean over pixels of ``z = (m_s - m_ind) / sqrt(v_s + v_ind)`` squared, ``v`` the
  variance of a mean over the seeds (1 when both have one expectation);
* ``max |z| block``: the largest ``|z|`` of the 8x8 block means (:func:`vcsampler.harness.bias.block_means`;
  the block variance is the pixel variances' mean over the block's pixel count, which treats a
  block's pixels as independent -- conservative for blue-noise error, whose neighbours cancel), and where;
* ``image mean``: the difference of the two image means with its standard error.

Run: ``python eval/bias_vs_independent.py --scene scenes/heldout/panel_room.xml --spp 4 --seeds 256
--samplers stratified,multijitter,vcsampler``.  Scenes load with ``parallel=False`` (reproducible).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def mean_image(scene, spp: int, seeds: int, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """The mean luminance image over seeds ``stride * k`` and the variance of that mean, per pixel."""
    import mitsuba as mi

    from vcsampler.harness import metrics
    imgs = np.stack([metrics.luminance(np.array(mi.render(scene, spp=spp, seed=stride * k))[..., :3])
                     for k in range(seeds)])
    return imgs.mean(axis=0), imgs.var(axis=0, ddof=1) / seeds


def main(argv=None) -> int:
    from vcsampler.validation import arg_int
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", required=True, help="a Mitsuba 3 scene file")
    ap.add_argument("--spp", type=arg_int(1, 4096), default=4, help="samples per pixel (default 4)")
    ap.add_argument("--seeds", type=arg_int(2, 4096), default=256, help="renders per sampler (default 256)")
    ap.add_argument("--stride", type=arg_int(1, 1 << 20), default=1009, help="seed spacing (default 1009)")
    ap.add_argument("--size", type=arg_int(8, 1024), default=64, help="film width (default 64)")
    ap.add_argument("--samplers", default="stratified,multijitter,ldsampler,zsobol,vcsampler",
                    help="comma-separated sampler entries compared with independent")
    args = ap.parse_args(argv)
    import mitsuba as mi

    import vcsampler
    from vcsampler.harness import bias, entries, sources
    vcsampler.variant()
    vcsampler.register()
    mi.set_log_level(mi.LogLevel.Error)
    src = sources.prepare_file(sources.SceneSpec(str(Path(args.scene).resolve())), args.size, mi.variant())
    assets = Path("out/bias_vs_independent_assets")

    def load(entry):
        return src.load(entries.sampler_dict(entry, args.spp), assets)
    m0, v0 = mean_image(load("independent"), args.spp, args.seeds, args.stride)
    pixels = bias.block_weights(m0.shape)
    print(f"{src.label} at {args.size} px, {args.spp} spp, {args.seeds} seeds x {args.stride}: each sampler's "
          f"mean image against independent's")
    print("| sampler | mean z^2 (1: same expectation) | max abs z, 8x8 blocks (where) | image mean difference |")
    print("|---|---|---|---|")
    for entry in (e for e in args.samplers.split(",") if e):
        m, v = mean_image(load(entry), args.spp, args.seeds, args.stride)
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(v + v0 > 0, (m - m0) / np.sqrt(v + v0), 0.0)
            zb = bias.block_means(m - m0) / np.sqrt(bias.block_means(v + v0) / pixels)
        zb = np.where(np.isfinite(zb), zb, 0.0)
        i = np.unravel_index(int(np.argmax(np.abs(zb))), zb.shape)
        diff, se = float((m - m0).mean()), math.sqrt(float((v + v0).sum())) / m.size
        print(f"| {entry} | {np.mean(z ** 2):.2f} | {abs(zb[i]):.1f} ({i[0]}, {i[1]}) | {diff:+.3g} ± {se:.2g} |",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
