"""Sampler-level error table: each sampler's own sample values on held-out test integrands, per pixel.

Every sampler (Mitsuba's and ours) draws the first 2D dimensions of a 64x64 film as a wavefront
integrator would (``vcsampler.check.draw``); every pixel then integrates the *same* test function,
so the per-pixel error image shows how the sampler distributes error over the screen.  Integrands
(none of them used to train the rotation masks: other seeds):

* ``edges 0-1`` / ``edges 2-3`` -- 512 random Heavisides on dimension pair 0-1 (the film position in
  Mitsuba) and on pair 2-3 (the first shading pair);
* ``bumps 2-3`` -- 128 smooth Gaussian bumps on pair 2-3;
* ``boxes 2-3`` -- 256 random axis-aligned rectangles ``[x0, x1) x [y0, y1)`` on pair 2-3: what the
  separable warps of a renderer (piecewise-constant 2D distributions, environment-map importance
  sampling) make of a region of their domain;
* ``strips 2-3`` -- 128 light-selection integrands on pair 2-3: the first coordinate picks one of 4
  strips (``i = floor(4 x)``, as Mitsuba's emitter selection does with the first coordinate of the
  emitter pair), and the rescaled ``(4 x - i, y)`` meets a random edge of that strip -- the sub-sets
  of a pixel's points that fall in one strip are what integrates each light;
* ``products`` -- 192 products ``f(x0, x1) g(x2, x3)`` of an edge on each pair (the pairing of the two
  pairs' samples inside a pixel matters: cross-pair structure);
* ``bands 2-3`` -- 256 thin bands ``|x cos t + y sin t - c| < w/2`` of random direction, position and
  width ``w`` in [0.01, 0.06] on pair 2-3: the shadow of a thin occluder (a wire) on a light's sample
  domain;
* ``coupled 2-3`` -- 256 random edges on pair 2-3 that move with the sample's film position:
  ``f(x, s) = 1[n . (s + A (x - 1/2)) < c]``, ``x`` the sample's offset in the pixel (pair 0-1) and ``A``
  a random 2x2 matrix of Frobenius norm 0.15 per edge -- the shading integrand changes across the
  pixel's footprint, as a shadow boundary on a light does when seen from points across the pixel, so
  the error depends on how a pixel pairs its film samples with its shading samples.

(Hundreds of edges: the error of one edge depends strongly on its direction, and with 192 of them the
ratios between two samplers moved by up to 10 % from one draw to another.)

Printed per integrand family and sample count, for every sampler, ratios over ``independent`` at the
same count (higher is better):

* ``plain`` -- MSE of the per-pixel error;
* ``blur`` -- MSE after a toroidal Gaussian of 1 pixel (the harness's blurred MSE);
* ``gain`` -- ``blur / plain``: how much more the screen-space filter removes than from white noise.

Samplers that round the sample count (``stratified``, ``ldsampler``, ``orthogonal``) are shown only at
counts they really render.  Intervals: the standard error of the mean over seeds of the *plain* ratio, as
a relative half-width (``+-``); the blurred ratio of a deterministic sampler varies more between seed
sets (its few seeds are toroidal offsets of one arrangement).
Run: ``python eval/sampler_level.py [--spp 1,2,4,8,16] [--seeds 8]``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

DEFAULT_SAMPLERS = ("independent", "stratified", "multijitter", "orthogonal", "ldsampler", "zsobol",
                    "vcsampler", "vcsampler:rotations=mask", "vcsampler:pattern=net")
SIZE = 64


def families(seed: int = 20261215):
    from vcsampler.optimize import integrands
    rng = np.random.default_rng(seed)
    boxes = integrands.rectangles(256, rng)
    fams = {"edges 0-1": (0, integrands.edges(512, rng)), "edges 2-3": (1, integrands.edges(512, rng)),
            "bumps 2-3": (1, integrands.bumps(128, rng)), "boxes 2-3": (1, boxes),
            "products": (None, (integrands.edges(192, rng), integrands.edges(192, rng)))}
    fams["strips 2-3"] = (1, Strips(STRIPS, integrands.edges(128 * STRIPS, rng)))  # drawn last: the others as before
    fams["bands 2-3"] = (1, bands(256, rng))  # drawn after the strips: the tables above as before
    fams["coupled 2-3"] = (None, Coupled(integrands.edges(256, rng), rng, COUPLING))  # drawn last, likewise
    return fams


def bands(count: int, rng):
    """``count`` thin bands as the pair of edges ``(lo, hi)`` whose difference of indicators they are:
    ``1[d < c + w/2] - 1[d < c - w/2]``, ``d = x cos t + y sin t``, exact integrals from the edges'."""
    from vcsampler.optimize import integrands
    theta = rng.uniform(0.0, np.pi, count)
    normal = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    c = (normal * rng.uniform(0.0, 1.0, (count, 2))).sum(axis=1)
    half = rng.uniform(0.005, 0.03, count)
    lo, hi = (np.concatenate([normal, (c + sign * half)[:, None]], axis=1) for sign in (-1.0, 1.0))
    return tuple(integrands.Family("edge", q, integrands.halfplane_areas(q), integrands.AREA, 1.0) for q in (lo, hi))


#: strips of the light-selection family
STRIPS = 4


class Strips:
    """Light-selection integrands: ``f(x, y) = g_i(N x - i, y)`` with ``i = floor(N x)`` and ``g_i`` the
    edge ``N f + i`` of ``edges`` (``N`` strips, ``len(edges) / N`` integrands)."""

    def __init__(self, strips: int, edges):
        self.strips, self.edges = strips, edges

    def errors(self, samples) -> np.ndarray:
        """(F, P) per-pixel errors for ``samples`` (P, n, 2)."""
        from vcsampler.optimize.integrands import light_selection_errors
        return light_selection_errors(samples, self.strips, self.edges)


#: Frobenius norm of the film-to-shading coupling of the ``coupled 2-3`` family
COUPLING = 0.15


class Coupled:
    """Edges on pair 2-3 moved by the sample's film offset: ``f(x, s) = 1[n . (s + A (x - 1/2)) < c]``.

    ``edges``: the ``(nx, ny, c)`` edges; ``A``: one random 2x2 matrix of Frobenius norm ``scale`` per
    edge.  The edge seen from film offset ``x`` is the edge ``(nx, ny, c - n . A (x - 1/2))``, so the
    integral over the 4D cube is that edge's exact area averaged over ``x`` (a 64^2 midpoint grid: the
    area is a smooth function of ``x``, the rule's error ``O(64^-2)``)."""

    def __init__(self, edges, rng, scale: float):
        from vcsampler.optimize.integrands import halfplane_areas
        a = rng.normal(size=(len(edges.params), 2, 2))
        self.params = edges.params
        self.coupling = scale * a / np.linalg.norm(a, axis=(1, 2), keepdims=True)
        g = (np.arange(64) + 0.5) / 64 - 0.5
        x = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
        shift = np.einsum("fi,fij,xj->fx", self.params[:, :2], self.coupling, x)  # n . A (x - 1/2)
        moved = np.repeat(self.params[:, None, :], len(x), axis=1)
        moved[..., 2] -= shift
        self.integrals = halfplane_areas(moved.reshape(-1, 3)).reshape(len(self.params), -1).mean(axis=1)

    def errors(self, samples) -> np.ndarray:
        """(F, P) per-pixel errors for ``samples`` (P, n, 4): pair 0-1 the film offset, 2-3 the shading pair."""
        x, s = samples[..., 0:2] - 0.5, samples[..., 2:4]
        out = np.empty((len(self.params), samples.shape[0]))
        for f, ((nx, ny, c), a) in enumerate(zip(self.params, self.coupling)):
            m = np.array([nx, ny]) @ a  # n . A x = (n^T A) . x
            hit = nx * s[..., 0] + ny * s[..., 1] + m[0] * x[..., 0] + m[1] * x[..., 1] < c
            out[f] = hit.mean(axis=1) - self.integrals[f]
        return out


def _indicator(samples, fam):
    """(F, P, n) values of the edges of ``fam`` at ``samples`` (P, n, 2)."""
    p = fam.params
    return (p[:, 0, None, None] * samples[None, :, :, 0] + p[:, 1, None, None] * samples[None, :, :, 1]
            < p[:, 2, None, None]).astype(np.float32)


def errors(samples, fams):
    """{family: (F, H, W) per-pixel errors} for ``samples`` (H, W, n, 4)."""
    from vcsampler.optimize import integrands
    h, w, n, _ = samples.shape
    out = {}
    for name, (pair, fam) in fams.items():
        s = samples[..., 2 * pair:2 * pair + 2].reshape(h * w, n, 2) if pair is not None else None
        if isinstance(fam, Strips):
            out[name] = fam.errors(s).reshape(-1, h, w)
        elif isinstance(fam, Coupled):
            out[name] = fam.errors(samples.reshape(h * w, n, 4)).reshape(-1, h, w)
        elif pair is not None and isinstance(fam, tuple):  # bands: the difference of two edges
            lo, hi = (integrands.error_table(s, f).T.astype(np.float64) for f in fam)
            out[name] = (hi - lo).reshape(-1, h, w)
        elif pair is not None:
            out[name] = integrands.error_table(s, fam).T.reshape(-1, h, w).astype(np.float64)
        else:
            f, g = fam
            a = _indicator(samples[..., 0:2].reshape(h * w, n, 2), f)
            b = _indicator(samples[..., 2:4].reshape(h * w, n, 2), g)
            est = (a * b).mean(axis=2)
            out[name] = (est - (f.integrals * g.integrals)[:, None]).reshape(-1, h, w)
    return out


def measure(spec: str, spp: int, seeds: int, fams):
    """(used spp, {family: (plain per seed, blurred per seed)})."""
    from vcsampler.check.draw import _draw_one, load_sampler
    from vcsampler.harness import entries, metrics
    name, opts = entries.parse_entry(spec)
    smp = load_sampler({"type": name, **opts}, spp, SIZE, SIZE)
    used = int(smp.sample_count())
    res = {k: ([], []) for k in fams}
    for seed in range(seeds):
        vals = _draw_one(smp, seed, SIZE * SIZE * used, used, (2, 2)).reshape(SIZE, SIZE, used, 4)
        for k, e in errors(vals.astype(np.float64), fams).items():
            res[k][0].append(float((e ** 2).mean()))
            res[k][1].append(float(np.mean([metrics.blurred_mse(x, 1.0) for x in e])))
    return used, res


def main(argv=None) -> int:
    from vcsampler.validation import arg_int, arg_int_list
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spp", type=arg_int_list(1, 256), default="1,2,4,8,16", help="comma-separated sample counts")
    ap.add_argument("--seeds", type=arg_int(2), default=8, help="seeds per sampler and count (>= 2)")
    ap.add_argument("--samplers", default=",".join(DEFAULT_SAMPLERS), help="comma-separated entries name[:k=v]")
    args = ap.parse_args(argv)
    spps = list(args.spp)
    if args.seeds < 2:
        raise SystemExit("--seeds must be >= 2")
    import mitsuba as mi

    import vcsampler
    vcsampler.variant()
    mi.set_log_level(mi.LogLevel.Error)
    fams = families()
    specs = [s for s in args.samplers.split(",") if s]
    if "independent" not in specs:
        specs.insert(0, "independent")
    table = {}
    for spec in specs:
        for n in spps:
            table[(spec, n)] = measure(spec, n, args.seeds, fams)
    print(f"# Sampler-level errors, {SIZE}x{SIZE} pixels, {args.seeds} seeds: ratio independent / sampler "
          f"(higher is better; +- relative standard error of the plain ratio)\n")
    for fam in fams:
        print(f"## {fam}\n")
        print("| sampler | " + " | ".join(f"{n} spp: plain / blur / gain" for n in spps) + " |")
        print("|---|" + "---|" * len(spps))
        for spec in specs:
            row = []
            for n in spps:
                used, res = table[(spec, n)]
                if used != n:
                    row.append("-")
                    continue
                p0, b0 = (np.array(v) for v in table[("independent", n)][1][fam])
                p, b = (np.array(v) for v in res[fam])
                rel = np.sqrt((p.std(ddof=1) / p.mean()) ** 2 / len(p) + (p0.std(ddof=1) / p0.mean()) ** 2 / len(p0))
                rp, rb = p0.mean() / p.mean(), b0.mean() / b.mean()
                row.append(f"{rp:.2f} / {rb:.2f} / {rb / rp:.2f} (plain +-{100 * rel:.1f}%)")
            print(f"| {spec} | " + " | ".join(row) + " |")
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
