"""Render-time ratios of the vcsampler plugins over Mitsuba's ``independent`` sampler.

The Cornell box (``mi.cornell_box()``, 256x256, 64 spp, ``path``) rendered with ``vcsampler``,
``bestcandidate`` and ``zsobol``, against the time of ``independent`` (median of interleaved runs
after warm-up).

Each round renders every sampler once, in a rotating order, with a new seed (the kernels are compiled
once during the warm-up rounds and reused: a new seed changes data, not code).  Times are wall-clock
around ``mi.render`` + ``dr.eval`` + ``dr.sync_thread``, and the process CPU time over the same span
(all threads: less sensitive to other processes on a shared machine).  Prints the medians per sampler
and the ratios side by side.  Run on a quiet machine:

    .venv/bin/python eval/bench_samplers.py [--rounds 7] [--warmup 2] [--size 256] [--spp 64] [--value-order]

``--variant`` picks the Mitsuba variant (default: :func:`vcsampler.variant`'s choice); ``--scalar`` is the
measurement of the ``scalar_rgb`` fallback (a machine without libLLVM >= 17), a 64x64 Cornell box at
4 spp: ``--variant scalar_rgb --size 64 --spp 4``.

``--value-order`` adds two rows that isolate what the *values* cost: ``vcsampler`` with the shipped masks of
the count, whose shading masks (1-3) are replaced by the raster-order permutation (neighbouring pixels get
neighbouring rotations: coherent rays) and by a random one -- the same code and gathers as the default,
only the arrangement differs, so the rows' gap to the default is the cost of its blue-noise arrangement
(neighbouring pixels' bounce rays deliberately differ, which the renderer's vectorised traversal pays
for), not of the sampler's arithmetic.

``--sampling-only`` times the samplers alone (8 x (next_2d + next_1d) over size^2 * spp lanes, no
rendering); ``--blue-noise`` prints, per sampler and at 1, 4 and 16 spp, for a smooth integrand of dimensions 0..3
on 64x64 pixels (seeds 0..3): the fraction of the error power at |k| <= N/8 (white noise: ~0.049), the
RMS pixel error and the RMS error of the image mean (docs/samplers.md's table).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time


def main(argv=None) -> int:
    from vcsampler.validation import arg_int
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=arg_int(1), default=7)
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--samplers", default="independent,vcsampler,vcsampler:rotations=mask,bestcandidate,zsobol",
                    help="samplers (name[:key=value,...], space separated or a JSON array; render-time table only "
                         "takes options)")
    ap.add_argument("--integrator", default="path")
    ap.add_argument("--variant", default=None, help="Mitsuba variant (default: vcsampler.variant())")
    ap.add_argument("--scalar", action="store_true", help="--variant scalar_rgb --size 64 --spp 4")
    ap.add_argument("--sampling-only", action="store_true")
    ap.add_argument("--blue-noise", action="store_true")
    ap.add_argument("--value-order", action="store_true",
                    help="add vcsampler with its shading masks in raster order and in a random order")
    args = ap.parse_args(argv)
    if args.scalar:
        args.variant, args.size, args.spp = "scalar_rgb", 64, 4

    import drjit as dr
    import mitsuba as mi

    import vcsampler
    variant = vcsampler.variant(args.variant)
    import vcsampler.samplers as vs
    available = set(vs.register()) | {"independent"}
    from vcsampler.samplers.spec import parse_sampler, parse_samplers
    specs = parse_samplers(args.samplers)
    unknown = [sp for sp in specs if parse_sampler(sp)[0] not in available]
    if unknown:  # the project's plugins and independent (the baseline) only
        ap.error(f"--samplers: {', '.join(unknown)} not timed here (choose among {', '.join(sorted(available))})")
    names = list(dict.fromkeys(parse_sampler(sp)[0] for sp in specs))

    if args.blue_noise:
        return blue_noise(mi, dr, names)
    if args.sampling_only:
        return sampling_only(mi, dr, names, args)

    labels = {}
    if args.value_order:
        import tempfile
        labels = value_order_specs(args.spp, tempfile.mkdtemp(prefix="vcs-bench-"))
        specs += list(labels)
    scenes = {}
    for name in specs:
        d = mi.cornell_box()
        d["integrator"] = {"type": args.integrator}
        d["sensor"]["film"]["width"] = args.size
        d["sensor"]["film"]["height"] = args.size
        plugin, opts = parse_sampler(name)
        d["sensor"]["sampler"] = {"type": plugin, "sample_count": args.spp, **opts}
        scenes[name] = vs.load_dict(d)

    names = specs  # the render-time table: one row per spec
    times = {n: [] for n in names}
    cpu = {n: [] for n in names}
    for r in range(args.warmup + args.rounds):
        order = names[r % len(names):] + names[:r % len(names)]
        for name in order:
            dr.sync_thread()
            t0, c0 = time.perf_counter(), time.process_time()
            img = mi.render(scenes[name], seed=r, spp=args.spp)
            dr.eval(img)
            dr.sync_thread()
            dt, dc = time.perf_counter() - t0, time.process_time() - c0
            if r >= args.warmup:
                times[name].append(dt)
                cpu[name].append(dc)

    print(f"variant {variant}; Cornell box {args.size}x{args.size}, {args.spp} spp, {args.integrator}; "
          f"{args.rounds} interleaved rounds after {args.warmup} warm-up")
    ref = statistics.median(times["independent"]) if "independent" in times else None
    cref = statistics.median(cpu["independent"]) if "independent" in cpu else None
    print(f"{'sampler':<26}{'wall med s':>11}{'wall min s':>11}{'ratio':>8}{'cpu med s':>11}{'cpu ratio':>10}")
    for name in names:
        med, cmed = statistics.median(times[name]), statistics.median(cpu[name])
        ratio = f"{med / ref:8.3f}" if ref else "       -"
        cratio = f"{cmed / cref:10.3f}" if cref else "         -"
        print(f"{labels.get(name, name):<26}{med:11.4f}{min(times[name]):11.4f}{ratio}{cmed:11.3f}{cratio}")
    return 0


def value_order_specs(spp: int, folder) -> dict:
    """``{spec: label}``: rotation files in ``folder`` holding the shipped masks of ``spp`` with masks 1-3
    replaced by the raster-order permutation and by a random one (seed 0); the film mask is kept."""
    import dataclasses
    from pathlib import Path

    import numpy as np

    from vcsampler.optimize import default_rotations
    from vcsampler.optimize.rotations import RotationSet
    shipped = default_rotations()
    masks = shipped.get(spp)
    if masks is None or masks.masks < 2:
        raise SystemExit(f"--value-order: the shipped set has no shading masks for {spp} spp")
    side = masks.side
    out = {}
    for label, name, order in (("vcsampler, raster masks", "raster.npz", np.arange(side * side)),
                               ("vcsampler, random masks", "random.npz",
                                np.random.default_rng(0).permutation(side * side))):
        values = np.array(masks.values)
        values[1:] = order.reshape(side, side)
        path = Path(folder) / name
        RotationSet(shipped.config, {spp: dataclasses.replace(masks, values=values)}).save(path)
        out[f"vcsampler:rotation_masks={path}"] = label
    return out


def _sampler(mi, name, spp, w, h, **extra):
    d = {"type": name, "sample_count": spp, **extra}
    if name != "independent":
        d.update(film_width=w, film_height=h)
    return mi.load_dict(d)


def sampling_only(mi, dr, names, args) -> int:
    lanes = args.size * args.size * args.spp
    print(f"sampling only: {lanes} lanes, 8 x (next_2d + next_1d); min of {args.rounds} after warm-up")
    ref = None
    for name in names:
        s = _sampler(mi, name, args.spp, args.size, args.size)
        ts = []
        for r in range(args.rounds + 1):
            s.seed(r, lanes)
            acc = mi.Float(0)
            for _ in range(8):
                p = s.next_2d()
                acc = acc + p.x + p.y + s.next_1d()
            t0 = time.perf_counter()
            dr.eval(acc)
            dr.sync_thread()
            ts.append(time.perf_counter() - t0)
        best = min(ts[1:])
        ref = ref or best
        print(f"{name:<15}{best:10.4f} s{best / ref:8.2f}")
    return 0


def blue_noise(mi, dr, names, n=64) -> int:
    """Per sampler (vcsampler: each pattern) and spp in 1, 4, 16: the low-frequency power fraction of
    the pixel-mean error image and its RMS error, for a smooth integrand over dimensions 0..3."""
    import numpy as np

    def low_fraction(e):
        p = np.abs(np.fft.fft2(e - e.mean())) ** 2
        k = np.fft.fftfreq(n) * n
        r = np.hypot(k[:, None], k[None, :])
        p[0, 0] = 0
        return p[(r > 0) & (r <= n / 8)].sum() / p.sum()

    g = (np.arange(4096) + 0.5) / 4096
    gx, gy = np.meshgrid(g, g)
    exact = (np.exp(-((gx - .5) ** 2 + (gy - .5) ** 2) / 0.1).mean() + (g ** 2).mean()
             + np.exp(-((gx - .3) ** 2 + (gy - .6) ** 2) / 0.2).mean() + np.sin(3 * g).mean())
    print(f"{n}x{n} pixels, seeds 0..3: low-frequency fraction of the error power at |k| <= N/8 "
          f"(white noise ~{np.pi / 64:.3f}) / RMS error / RMS error of the image mean")
    cases = []
    for name in names:
        if name == "vcsampler":
            from vcsampler.samplers.vcsampler import PATTERNS
            cases += [(name, {"pattern": p}) for p in PATTERNS]
        else:
            cases.append((name, {}))
    print(f"{'sampler':<28}" + "".join(f"{f'{spp} spp':>29}" for spp in (1, 4, 16)))
    for name, extra in cases:
        row = f"{name + (':' + extra['pattern'] if extra else ''):<28}"
        for spp in (1, 4, 16):
            s = _sampler(mi, name, spp, n, n, **extra)
            fr, mse, dc = [], [], []
            for seed in range(4):
                s.seed(seed, n * n * spp)
                p0, a1 = s.next_2d(), np.array(s.next_1d())
                p2, a3 = s.next_2d(), np.array(s.next_1d())
                x, y, u, v = (np.array(c) for c in (p0.x, p0.y, p2.x, p2.y))
                f = (np.exp(-((x - .5) ** 2 + (y - .5) ** 2) / 0.1) + a1 ** 2
                     + np.exp(-((u - .3) ** 2 + (v - .6) ** 2) / 0.2) + np.sin(3 * a3))
                img = f.reshape(n, n, spp).mean(2)
                fr.append(low_fraction(img))
                mse.append(((img - exact) ** 2).mean())
                dc.append((img.mean() - exact) ** 2)
            row += f"{np.mean(fr):>9.4f} /{np.sqrt(np.mean(mse)):8.1e} /{np.sqrt(np.mean(dc)):8.1e}"
        print(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
