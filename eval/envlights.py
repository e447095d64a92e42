"""Measure dither-array environment light sets against the baselines.

For each map (the harness's ``envmap`` scene sky, and a harder HDR sky with a tiny, very bright sun),
each method (``dither`` = vcsampler.env_lights at texel centres, ``dither_fp`` = the same with
``footprint=True``, ``independent``, ``iid``, ``median_cut``) and each count in {16, 64, 256, 1024},
the scene is shaded with the light set and compared with a reference lit by the real environment map.

How the images are made (deterministic integrand)
-------------------------------------------------
The scene is the harness's ``envmap`` scene (``vcsampler.harness.scenes``) without its sky: a
diffuse and a glossy (GGX gold) sphere on a diffuse ground, direct illumination only.  One primary
ray per pixel through the pixel centre (the same rays for every image, so pixel antialiasing plays no
part).  For a light set the shading of a pixel is computed *exactly*: for every light, one shadow
ray and one BSDF evaluation, ``sum_lights f(wi, d) cos * E * V(d)`` -- no Monte Carlo noise, so the
error of an image is the light set's error alone.  Pixels whose primary ray escapes (sky seen
directly) are 0 in every image.

Reference: the same shading with *every* texel a light whose direction is drawn in the texel's
bilinear footprint (``envmap.sample_texel_footprint``; bright texels split into many draws), which is
an unbiased estimate of the lighting by the continuous (bilinear) radiance of Mitsuba's envmap
emitter; two independent draws are averaged and their difference gives the reference's noise.  It is
cross-checked against a Mitsuba envmap render with the same primary rays (MIS of one emitter sample
through the envmap's warp and one BSDF sample, ``--mc-spp`` per pixel), whose own noise is estimated
from two independent halves.  The texel quadrature ``sum_texels f(d_c) L_c Omega_c V`` (every texel a
light at its centre: the exact expectation of the texel-centre light sets) is rendered too, so that
the texel discretisation is reported apart from the light-set error.

Errors: RMSE of the luminance error image (``vcsampler.harness.metrics``), averaged over ``--seeds``
seeds for the random methods (mean of per-seed RMSEs, with the std. error of that mean).
Unbiasedness: RMSE of the mean image of K dither sets against its expectation for K = 16, 64, 256,
next to sqrt(mean per-seed MSE / K), what an unbiased estimator gives.  ``--harness`` adds the
harness's convergence table for its envmap scene (Mitsuba's own envmap emitter sampling driven by
each sampler's 2D samples).

Usage::

    .venv/bin/python eval/envlights.py            # full run (~ 4-7 min on 2 cores)
    .venv/bin/python eval/envlights.py --quick    # 48x48, 4 seeds (~ 45 s)
    .venv/bin/python eval/envlights.py --json out.json --markdown out.md
    .venv/bin/python eval/envlights.py --quick --harness   # + the harness's envmap-scene convergence
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

# the measurement code lives in vcsampler.envlight.measure (the harness report uses it too)
from vcsampler.envlight.measure import COUNTS, markdown, run_measurements  # noqa: E402
from vcsampler.harness import entries, runner  # noqa: E402
from vcsampler.io import write_text  # noqa: E402


def harness_convergence(size: int, spp, seeds: int, ref_spp: int, cache: Path, log) -> str:
    """The harness's convergence numbers for its ``envmap`` scene (emitter sampling through Mitsuba's
    envmap warp, 2D samples from each sampler): mean MSE over seeds per sampler and spp, as markdown."""
    cfg = runner.EvalConfig(scenes=("envmap",), samplers=tuple(entries.default_entries()), spp=tuple(spp),
                            seeds=seeds, size=size, ref_spp=ref_spp, out=str(cache / "out"), cache=str(cache),
                            progress=False)
    t0 = time.perf_counter()
    data = runner.run(cfg)
    log(f"harness envmap scene: {len(data['records'])} renders in {time.perf_counter() - t0:.1f} s")
    table: dict = {}
    for r in data["records"]:
        table.setdefault(r["sampler"], {}).setdefault(r["spp"], []).append(r["mse"])
    counts = sorted({n for v in table.values() for n in v})
    out = [f"Harness `envmap` scene ({size}x{size}, Mitsuba `direct` integrator, one envmap emitter sample + "
           f"one BSDF sample per spp, reference {ref_spp} spp): mean MSE over {seeds} seeds "
           "(ratio to `independent` in brackets).", "",
           "| sampler | " + " | ".join(f"{n} spp" for n in counts) + " |", "|---|" + "---:|" * len(counts)]
    base = table.get("independent", {})
    for name, row in table.items():
        cells = []
        for n in counts:
            if n not in row:
                cells.append("-")
                continue
            m = float(np.mean(row[n]))
            ratio = f" ({m / float(np.mean(base[n])):.2f})" if n in base else ""
            cells.append(f"{m:.3g}{ratio}")
        out.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    from vcsampler.io import check_output
    from vcsampler.validation import arg_int
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="48x48 image, 4 seeds, 256-spp Mitsuba cross-check")
    ap.add_argument("--size", type=arg_int(8, 4096), default=None, help="image side (default 96; quick 48)")
    ap.add_argument("--seeds", type=arg_int(2, 4096), default=None,
                    help="seeds per random method (default 16; quick 4)")
    ap.add_argument("--mc-spp", type=arg_int(1, 1 << 20), default=None,
                    help="spp of the Mitsuba envmap cross-check render (default 2048; quick 256)")
    ap.add_argument("--counts", type=arg_int(1, 1 << 20), nargs="+", default=list(COUNTS))
    ap.add_argument("--maps", nargs="+", default=["harness_sky", "hdr_sun"], choices=["harness_sky", "hdr_sun"])
    ap.add_argument("--no-unbiasedness", action="store_true",
                    help="skip the unbiasedness run (mean of up to 256 dither sets on the first map)")
    ap.add_argument("--harness", action="store_true",
                    help="also run the harness's convergence grid on its envmap scene (vcsampler vs the other "
                         "samplers driving Mitsuba's envmap emitter sampling)")
    ap.add_argument("--harness-cache", type=Path, default=ROOT / "out" / "cache",
                    help="cache folder of the harness renders")
    ap.add_argument("--json", type=Path, default=None, help="write the results as JSON here")
    ap.add_argument("--markdown", type=Path, default=None, help="write the report section here")
    args = ap.parse_args(argv)
    size = args.size if args.size is not None else (48 if args.quick else 96)
    seeds = args.seeds if args.seeds is not None else (4 if args.quick else 16)
    ref_spp = args.mc_spp if args.mc_spp is not None else (256 if args.quick else 2048)
    try:  # the output files, before minutes of work
        for flag, path, suffix in (("--json", args.json, ".json"), ("--markdown", args.markdown, ".md")):
            if path is not None:
                check_output(path, flag, (suffix,))
    except ValueError as exc:
        ap.error(str(exc))
    log = lambda s: print(s, flush=True)  # noqa: E731
    ks = (4, 16) if args.quick else (16, 64, 256)
    results, meta = run_measurements(size, seeds, ref_spp, args.counts, args.maps,
                                     None if args.no_unbiasedness else ks, log,
                                     " ".join(sys.argv[1:] if argv is None else argv) or "defaults")
    md = markdown(results, meta)
    harness_md = None
    if args.harness:
        q = args.quick
        harness_md = harness_convergence(64, (1, 4, 16, 64) if q else (1, 4, 16, 64, 256),
                                         4 if q else 8, 1024 if q else 4096, args.harness_cache, log)
        md += "\n" + harness_md
    print()
    print(md)
    if args.json:
        write_text(args.json, json.dumps({"meta": meta, "maps": results, "harness": harness_md}, indent=1))
    if args.markdown:
        write_text(args.markdown, md)
    log(f"total {meta['total_time_s']:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
