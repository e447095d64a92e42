"""Measuring dither-array environment light sets against the baselines: the library behind
``eval/envlights.py`` and the harness report's environment-lighting section.

For each map (the harness's ``envmap`` scene sky, and a harder HDR sky with a tiny, very bright sun),
each method (``dither`` = vcsampler.env_lights at texel centres, ``dither_fp`` = the same with
``footprint=True``, ``independent``, ``iid``, ``median_cut``) and each count in {16, 64, 256, 1024},
the scene is shaded with the light set and compared with a reference lit by the real environment map.
How the images are made (one primary ray per pixel centre, every light shaded exactly, a footprint
reference cross-checked against a Mitsuba envmap MIS render) is described in ``eval/envlights.py``
and docs/envlight.md.  :func:`run_measurements` runs it all and returns JSON-able results;
:func:`markdown` formats them as in the script, :func:`summary_markdown` as the harness section.
"""
from __future__ import annotations

import time

import numpy as np

from ..harness import scenes
from ..harness.metrics import error_image, mse
from ..variants import variant
from . import envmap, lights

COUNTS = (16, 64, 256, 1024)


# --------------------------------------------------------------------------------------------------
# maps and scene

def harness_sky() -> np.ndarray:
    """The sky of the harness's ``envmap`` scene (``harness.scenes.envmap_path``)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        return envmap.read_envmap(scenes.envmap_path(tmp))


def hdr_sun_sky() -> np.ndarray:
    """A harder map: low, tiny (0.5 deg) and very bright sun (about 45 % of the power in one texel), clouds."""
    return envmap.sky_envmap(width=256, height=128, sun_elevation=25.0, sun_azimuth=-40.0,
                             sun_radius=0.5, sun_radiance=20000.0, sky_radiance=1.0, clouds=0.35, seed=3)


def scene_without_sky(size: int):
    """The harness ``envmap`` scene's geometry and camera, without its sky and integrator."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        d = scenes.scene_dict("envmap", size, {"type": "independent", "sample_count": 1}, tmp)
    d.pop("sky")
    source = "vcsampler.harness.scenes 'envmap'"
    d.pop("integrator", None)
    return d, source


# --------------------------------------------------------------------------------------------------
# the deterministic renderer (thin Mitsuba glue)

class Shader:
    """Primary hits of one ray per pixel centre, and exact shading with directional lights."""

    def __init__(self, scene_dict: dict, chunk_lanes: int = 1 << 22):
        import drjit as dr
        import mitsuba as mi
        self.mi, self.dr = mi, dr
        self.scene_dict = dict(scene_dict)
        self.scene = mi.load_dict(self.scene_dict, parallel=False)
        sensor = self.scene.sensors()[0]
        w, h = sensor.film().crop_size()
        self.width, self.height = int(w), int(h)
        self.pixels = self.width * self.height
        self.chunk = int(chunk_lanes)
        idx = np.arange(self.pixels)
        self._px = ((idx % self.width) + 0.5) / self.width
        self._py = ((idx // self.width) + 0.5) / self.height
        self.sensor = sensor
        _, self._si = self._primary(dr.arange(mi.UInt32, self.pixels))   # one ray per pixel centre
        dr.eval(self._si)

    def _primary(self, pixel_index):
        mi, dr = self.mi, self.dr
        px = dr.gather(mi.Float, mi.Float(self._px.astype(np.float32)), pixel_index)
        py = dr.gather(mi.Float, mi.Float(self._py.astype(np.float32)), pixel_index)
        ray, _ = self.sensor.sample_ray(0.0, 0.5, mi.Point2f(px, py), mi.Point2f(0.5, 0.5))
        si = self.scene.ray_intersect(ray)
        return ray, si

    def shade(self, directions, weights) -> np.ndarray:
        """``(H, W, 3)`` image lit by directional lights (directions towards the light, RGB irradiance)."""
        mi, dr = self.mi, self.dr
        directions = np.asarray(directions, dtype=np.float32).reshape(-1, 3)
        weights = np.asarray(weights, dtype=np.float32).reshape(-1, 3)
        out = np.zeros((self.pixels, 3))
        per = max(1, self.chunk // self.pixels)
        ctx = mi.BSDFContext()
        for start in range(0, len(directions), per):
            d = directions[start:start + per]
            e = weights[start:start + per]
            n = len(d)
            lane = dr.arange(mi.UInt32, n * self.pixels)
            pix = lane % self.pixels
            li = lane // self.pixels
            si = dr.gather(type(self._si), self._si, pix)
            valid = si.is_valid()
            dl = mi.Vector3f(*[dr.gather(mi.Float, mi.Float(d[:, k].copy()), li) for k in range(3)])
            el = mi.Color3f(*[dr.gather(mi.Float, mi.Float(e[:, k].copy()), li) for k in range(3)])
            bsdf = si.bsdf()
            wo = si.to_local(dl)
            f = bsdf.eval(ctx, si, wo, valid)
            lit = valid & dr.any(f != 0.0)                  # no shadow ray behind the surface
            vis = ~self.scene.ray_test(si.spawn_ray(dl), lit)
            val = dr.select(lit & vis, f * el, 0.0)
            arr = np.array(val).T.reshape(n, self.pixels, 3)
            out += arr.sum(axis=0, dtype=np.float64)
        return out.reshape(self.height, self.width, 3)

    def reference(self, img: np.ndarray, spp: int, seed: int = 0, chunk_spp: int | None = None):
        """Envmap render, MIS of one emitter and one BSDF sample per spp: (mean image, half A, half B)."""
        mi, dr = self.mi, self.dr
        # the same geometry and camera plus the envmap
        sky = {"type": "envmap", "bitmap": mi.Bitmap(np.ascontiguousarray(img, dtype=np.float32))}
        scene = mi.load_dict(dict(self.scene_dict, sky=sky), parallel=False)
        ctx = mi.BSDFContext()
        if spp < 2:
            raise ValueError("spp must be >= 2 (two halves estimate the reference's noise)")
        per = chunk_spp or max(1, min(self.chunk // self.pixels, (spp + 1) // 2))
        halves = [np.zeros((self.pixels, 3)), np.zeros((self.pixels, 3))]
        done = [0, 0]
        for k, start in enumerate(range(0, spp, per)):
            n = min(per, spp - start)
            lane = dr.arange(mi.UInt32, n * self.pixels)
            pix = lane % self.pixels
            ray, si = self._primary_in(scene, pix)
            valid = si.is_valid()
            # independent uniforms from numpy's PCG64, one generator per (seed, chunk)
            uni = np.random.default_rng([seed, k]).random((5, n * self.pixels), dtype=np.float32)
            u = [mi.Float(row) for row in uni]
            bsdf = si.bsdf(ray)
            # emitter sample through the envmap's warp
            ds, w_em = scene.sample_emitter_direction(si, mi.Point2f(u[0], u[1]), True, valid)
            wo = si.to_local(ds.d)
            f, pdf_b = bsdf.eval_pdf(ctx, si, wo, valid)
            mis_e = dr.select(ds.delta, 1.0, ds.pdf / (ds.pdf + pdf_b))
            acc = dr.select(valid & (ds.pdf > 0), f * w_em * mis_e, 0.0)
            # BSDF sample
            bs, w_b = bsdf.sample(ctx, si, u[2], mi.Point2f(u[3], u[4]), valid)
            ray2 = si.spawn_ray(si.to_world(bs.wo))
            si2 = scene.ray_intersect(ray2, valid)
            esc = valid & ~si2.is_valid() & (bs.pdf > 0)
            ds2 = mi.DirectionSample3f(scene, si2, si)
            pdf_e = scene.pdf_emitter_direction(si, ds2, esc)
            em2 = si2.emitter(scene, esc)
            le = em2.eval(si2, esc)
            mis_b = bs.pdf / (bs.pdf + pdf_e)
            acc += dr.select(esc, w_b * le * mis_b, 0.0)
            arr = np.array(acc).T.reshape(n, self.pixels, 3).sum(axis=0, dtype=np.float64)
            halves[k % 2] += arr
            done[k % 2] += n
        a = halves[0] / max(done[0], 1)
        b = halves[1] / max(done[1], 1)
        mean = (halves[0] + halves[1]) / spp
        shape = (self.height, self.width, 3)
        return mean.reshape(shape), a.reshape(shape), b.reshape(shape)

    def _primary_in(self, scene, pixel_index):
        mi, dr = self.mi, self.dr
        px = dr.gather(mi.Float, mi.Float(self._px.astype(np.float32)), pixel_index)
        py = dr.gather(mi.Float, mi.Float(self._py.astype(np.float32)), pixel_index)
        ray, _ = self.sensor.sample_ray(0.0, 0.5, mi.Point2f(px, py), mi.Point2f(0.5, 0.5))
        return ray, scene.ray_intersect(ray)

    def hit_mask(self) -> np.ndarray:
        dr, mi = self.dr, self.mi
        _, si = self._primary(dr.arange(mi.UInt32, self.pixels))
        return np.array(si.is_valid()).reshape(self.height, self.width)


# --------------------------------------------------------------------------------------------------
# measurement

def rmse(img, ref) -> float:
    """Root mean squared luminance error (the harness's :func:`~vcsampler.harness.metrics.mse`)."""
    return float(np.sqrt(mse(error_image(img, ref))))


def quadrature_lights(img, footprint_seed: int | None = None, extra: int | None = None):
    """Every texel a light (p = 1).

    ``footprint_seed=None``: at the texel centres -- the texel quadrature, the exact expectation of
    the texel-centre light sets.  Else directions drawn in the texels' bilinear footprints
    (``envmap.sample_texel_footprint``): an unbiased estimate of the continuous envmap emitter's
    lighting.  Bright texels get several footprint draws (``1 + floor(extra * power / total)``, each
    with its share of the weight; ``extra`` defaults to the number of texels), so that a sun that fits
    in one texel is spread over its footprint by many lights and the reference's noise stays low.
    """
    h, w = img.shape[:2]
    ys, xs = np.divmod(np.arange(h * w), w)
    if footprint_seed is None:
        dirs = envmap.texel_directions(h, w).reshape(-1, 3)
        solid = envmap.texel_solid_angles(h, w).ravel()
        wts = img[ys, xs].astype(np.float64) * solid[:, None]
    else:
        power = envmap.importance(img).ravel()
        extra = h * w if extra is None else int(extra)
        reps = 1 + np.floor(extra * power / power.sum()).astype(np.int64)
        ys, xs, reps = np.repeat(ys, reps), np.repeat(xs, reps), np.repeat(reps, reps)
        dirs, solid = envmap.sample_texel_footprint(ys, xs, h, w, np.random.default_rng(footprint_seed))
        wts = img[ys, xs].astype(np.float64) * (solid / reps)[:, None]
    keep = np.any(wts > 0, axis=1)
    return dirs[keep], wts[keep]


#: rows of the tables: (label, env_lights method, footprint)
VARIANTS = (("dither", "dither", False), ("dither_fp", "dither", True), ("independent", "independent", False),
            ("iid", "iid", False), ("median_cut", "median_cut", False))
RANDOM_LABELS = ("dither", "dither_fp", "independent", "iid")


def measure_map(name, img, shader, counts, seeds, mc_spp, log):
    t0 = time.perf_counter()
    ra = shader.shade(*quadrature_lights(img, footprint_seed=1000))
    rb = shader.shade(*quadrature_lights(img, footprint_seed=1001))
    ref = 0.5 * (ra + rb)
    t_ref = time.perf_counter() - t0
    ref_noise = rmse(ra, rb) / 2.0            # std. error of the mean of two independent draws
    log(f"[{name}] reference (every texel, 2 footprint draws, bright texels split) in {t_ref:.1f} s; "
        f"its noise (RMSE) ~ {ref_noise:.3g}; mean luminance {float(np.mean(ref @ envmap.LUMINANCE_WEIGHTS)):.4g}")
    t0 = time.perf_counter()
    mc, ma, mb = shader.reference(img, mc_spp)
    t_mc = time.perf_counter() - t0
    mc_noise = rmse(ma, mb) / 2.0
    mc_vs_ref = rmse(mc, ref)
    log(f"[{name}] Mitsuba envmap emitter, {mc_spp} spp MIS, in {t_mc:.1f} s: RMSE vs reference {mc_vs_ref:.3g} "
        f"(its own noise ~ {mc_noise:.3g}, reference noise ~ {ref_noise:.3g})")
    t0 = time.perf_counter()
    qd, qw = quadrature_lights(img)
    quad = shader.shade(qd, qw)
    t_quad = time.perf_counter() - t0
    disc = rmse(quad, ref)
    log(f"[{name}] texel quadrature ({len(qd)} lights at texel centres) in {t_quad:.1f} s: RMSE vs reference "
        f"{disc:.4g} (the discretisation floor of texel-centre light sets)")
    rows = []
    for count in counts:
        for label, method, fp in VARIANTS:
            sds = list(range(seeds)) if label in RANDOM_LABELS else [0]
            errs_ref, errs_quad, times, nlights = [], [], [], []
            acc = None
            for s in sds:
                ls = lights.env_lights(img, count, seed=s, method=method, footprint=fp)
                t0 = time.perf_counter()
                im = shader.shade(ls.directions, ls.weights)
                times.append(time.perf_counter() - t0)
                nlights.append(len(ls))
                errs_ref.append(rmse(im, ref))
                errs_quad.append(rmse(im, quad))
                acc = im if acc is None else acc + im
            mean_img = acc / len(sds)
            k = len(sds)
            row = {"map": name, "method": label, "footprint": fp, "count": count, "seeds": k,
                   "lights_mean": float(np.mean(nlights)),
                   "rmse_ref": float(np.mean(errs_ref)),
                   "rmse_ref_se": float(np.std(errs_ref, ddof=1) / np.sqrt(k)) if k > 1 else 0.0,
                   "rmse_quad": float(np.mean(errs_quad)),
                   "mean_image_rmse_quad": rmse(mean_img, quad),
                   "mean_image_rmse_ref": rmse(mean_img, ref),
                   "time_s": float(np.mean(times))}
            rows.append(row)
            log(f"[{name}] {label:11s} n={count:5d}: lights {row['lights_mean']:7.1f}  RMSE vs ref "
                f"{row['rmse_ref']:.4g} (+-{row['rmse_ref_se']:.2g})  vs quad {row['rmse_quad']:.4g}  "
                f"mean-of-{k}: vs quad {row['mean_image_rmse_quad']:.4g} vs ref {row['mean_image_rmse_ref']:.4g}  "
                f"{row['time_s']:.2f} s/render")
    return {"map": name, "map_shape": list(img.shape[:2]), "reference_noise_rmse": ref_noise,
            "reference_time_s": t_ref, "mc_spp": mc_spp, "mc_rmse_ref": mc_vs_ref, "mc_noise_rmse": mc_noise,
            "mc_time_s": t_mc, "quadrature_lights": int(len(qd)), "quadrature_rmse_ref": disc,
            "quadrature_time_s": t_quad, "rows": rows, "_images": (quad, ref)}


def unbiasedness(name, img, shader, count: int, ks, log, quad=None, ref=None) -> dict:
    """RMSE of the mean image of the first K dither light sets against their expectation, for growing K.

    An unbiased estimator gives ``RMSE(mean_K) ~ RMSE(single) / sqrt(K)`` (here ``RMSE(single)`` is the
    root of the mean per-seed MSE); a bias would show as a floor.  Against the texel quadrature for the
    texel-centre sets and against the footprint reference for ``footprint=True``."""
    if quad is None:
        quad = shader.shade(*quadrature_lights(img))
    if ref is None:
        ref = 0.5 * (shader.shade(*quadrature_lights(img, 1000)) + shader.shade(*quadrature_lights(img, 1001)))
    out = {"map": name, "count": count, "rows": []}
    for fp, target in ((False, quad), (True, ref)):
        acc, mses, k_done = None, [], 0
        for k in ks:
            for s in range(k_done, k):
                ls = lights.env_lights(img, count, seed=s, footprint=fp)
                im = shader.shade(ls.directions, ls.weights)
                acc = im if acc is None else acc + im
                mses.append(rmse(im, target) ** 2)
            k_done = k
            got = rmse(acc / k, target)
            exp = float(np.sqrt(np.mean(mses) / k))
            out["rows"].append({"footprint": fp, "k": k, "rmse_mean": got, "expected": exp})
            log(f"[{name}] unbiasedness, dither{' footprint' if fp else ''} n={count}: mean of {k} seeds "
                f"RMSE {got:.4g} (unbiased: ~{exp:.4g})")
    return out


def markdown(results, meta) -> str:
    labels = [v[0] for v in VARIANTS]
    out = ["### Environment light sets: RMSE of the lighting against the map", "",
           f"`eval/envlights.py` ({meta['args']}). Scene: {meta['scene']}, {meta['size']}x{meta['size']} px, "
           f"one primary ray per pixel centre, each light shaded exactly (shadow ray + BSDF), so an image's "
           f"error is its light set's alone. Random methods: mean over {meta['seeds']} seeds. Variant "
           f"{meta['variant']}. RMSE of the luminance error against the reference: every texel of the map a "
           "light with its direction drawn in the texel's bilinear footprint (unbiased for Mitsuba's envmap "
           "emitter; 2 draws averaged), cross-checked against a Mitsuba envmap MIS render. `dither` = "
           "`vcsampler.env_lights` (texel centres), `dither_fp` = the same with `footprint=True`; "
           "'quad' = the texel quadrature (all texels at their centres, the exact expectation of the "
           "texel-centre sets).", ""]
    for res in results:
        out += [f"**Map `{res['map']}`** ({res['map_shape'][1]}x{res['map_shape'][0]}): reference noise "
                f"{res['reference_noise_rmse']:.3g}; Mitsuba envmap MIS render ({res['mc_spp']} spp) vs reference "
                f"{res['mc_rmse_ref']:.3g} (its own noise {res['mc_noise_rmse']:.3g}); texel quadrature "
                f"({res['quadrature_lights']} lights) vs reference {res['quadrature_rmse_ref']:.3g} "
                "(the floor of texel-centre sets).", "",
                "| count | " + " | ".join(labels) + " | iid / dither | independent / dither |",
                "|---:|" + "---:|" * (len(labels) + 2)]
        by = {(r["method"], r["count"]): r for r in res["rows"]}
        counts = sorted({r["count"] for r in res["rows"]})
        for c in counts:
            cells = [f"{by[(m, c)]['rmse_ref']:.4g}" for m in labels]
            d = by[("dither", c)]["rmse_ref"]
            out.append(f"| {c} | " + " | ".join(cells) +
                       f" | {by[('iid', c)]['rmse_ref'] / d:.2f} | {by[('independent', c)]['rmse_ref'] / d:.2f} |")
        out += ["", "Light-set error only (against the texel quadrature), unbiasedness (mean image over the "
                "seeds against its expectation; 'expected' = single-seed RMSE / sqrt(seeds), what an unbiased "
                "estimator gives), mean number of lights and render time (s per light set):", "",
                "| count | " + " | ".join(labels) + " | dither mean-of-seeds vs quad (expected) | "
                "dither_fp mean-of-seeds vs ref (expected) | lights (dither, indep., iid) | s/render (dither) |",
                "|---:|" + "---:|" * (len(labels) + 4)]
        for c in counts:
            dq, df = by[("dither", c)], by[("dither_fp", c)]
            exp_fp = float(np.hypot(df["rmse_ref"] / np.sqrt(df["seeds"]), res["reference_noise_rmse"]))
            out.append(f"| {c} | " + " | ".join(f"{by[(m, c)]['rmse_quad']:.4g}" for m in labels) +
                       f" | {dq['mean_image_rmse_quad']:.4g} ({dq['rmse_quad'] / np.sqrt(dq['seeds']):.4g}) | "
                       f"{df['mean_image_rmse_ref']:.4g} ({exp_fp:.4g}) | "
                       f"{dq['lights_mean']:.1f}, {by[('independent', c)]['lights_mean']:.1f}, "
                       f"{by[('iid', c)]['lights_mean']:.1f} | {dq['time_s']:.2f} |")
        out.append("")
    for ub in meta.get("unbiasedness", []):
        out += [f"Unbiasedness on `{ub['map']}`, {ub['count']} lights: RMSE of the mean image of the first K "
                "dither light sets against their expectation (texel quadrature for texel-centre sets, the "
                "footprint reference for `footprint=True`) and what an unbiased estimator gives, "
                "sqrt(mean per-seed MSE / K):", "",
                "| K | dither | unbiased | dither_fp | unbiased |", "|---:|---:|---:|---:|---:|"]
        rows = {(r["footprint"], r["k"]): r for r in ub["rows"]}
        for k in sorted({r["k"] for r in ub["rows"]}):
            a, b = rows[(False, k)], rows[(True, k)]
            out.append(f"| {k} | {a['rmse_mean']:.4g} | {a['expected']:.4g} | {b['rmse_mean']:.4g} | "
                       f"{b['expected']:.4g} |")
        out.append("")
    return "\n".join(out)


# --------------------------------------------------------------------------------------------------
# one whole measurement run, and its summary for the harness report

MAPS = {"harness_sky": harness_sky, "hdr_sun": hdr_sun_sky}
#: ``eval/envlights.py``'s settings (full and ``--quick``): image side, seeds per random method, spp
#: of the Mitsuba cross-check render, and the K of the unbiasedness run
FULL = {"size": 96, "seeds": 16, "mc_spp": 2048, "counts": COUNTS, "unbiased_ks": (16, 64, 256)}
QUICK = {"size": 48, "seeds": 4, "mc_spp": 256, "counts": COUNTS, "unbiased_ks": (4, 16)}
#: the dither-array advantage the measurement checks: RMSE this much lower at this many lights
ADVANTAGE_RATIO, ADVANTAGE_COUNT = 1.3, 256


def run_measurements(size: int, seeds: int, mc_spp: int, counts=COUNTS, maps=tuple(MAPS),
                     unbiased_ks=None, log=None, args_text: str = "defaults") -> tuple[list, dict]:
    """Measure every map, method and count: ``(results, meta)``, both JSON-able.

    ``results``: one dict per map (:func:`measure_map` without its images); ``meta``: the run's
    settings, the unbiasedness rows (on the first map, at 256 lights or the first count, for the K in
    ``unbiased_ks``; none when it is ``None`` or empty) and the total time.  Selects the variant."""
    for pname, v, lo in (("size", size, 8), ("seeds", seeds, 2), ("mc_spp", mc_spp, 2)):
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < lo:
            raise ValueError(f"{pname} must be an integer >= {lo}, got {v!r}")
    counts = [int(c) for c in counts]
    if not counts or any(c < 1 for c in counts):
        raise ValueError(f"counts must be integers >= 1, got {counts!r}")
    maps = list(maps)
    for m in maps:
        if m not in MAPS:
            raise ValueError(f"maps must be among {sorted(MAPS)}, got {m!r}")
    log = log or (lambda s: None)
    var = variant()
    sd, source = scene_without_sky(size)
    shader = Shader(sd)
    log(f"variant {var}; scene: {source}; {size}x{size}; seeds {seeds}; Mitsuba cross-check {mc_spp} spp")
    t_all = time.perf_counter()
    results = [measure_map(m, MAPS[m](), shader, counts, seeds, mc_spp, log) for m in maps]
    images = [r.pop("_images") for r in results]
    ub = [unbiasedness(maps[0], MAPS[maps[0]](), shader, 256 if 256 in counts else counts[0],
                       tuple(unbiased_ks), log, *images[0])] if unbiased_ks else []
    meta = {"scene": source, "size": size, "seeds": seeds, "variant": var, "unbiasedness": ub,
            "args": args_text, "total_time_s": time.perf_counter() - t_all}
    return results, meta


def ratios(results) -> list[dict]:
    """Per map and count: RMSE of ``iid`` and ``independent`` over ``dither``'s (vs the reference)."""
    out = []
    for res in results:
        by = {(r["method"], r["count"]): r["rmse_ref"] for r in res["rows"]}
        for c in sorted({r["count"] for r in res["rows"]}):
            d = by[("dither", c)]
            out.append({"map": res["map"], "count": c, "dither": d,
                        "iid_ratio": by[("iid", c)] / d if d > 0 else float("inf"),
                        "independent_ratio": by[("independent", c)] / d if d > 0 else float("inf")})
    return out


def advantage_met(results) -> dict:
    """Does the dither set beat the baselines on each map: RMSE at least :data:`ADVANTAGE_RATIO` (1.3x)
    below iid and independent at :data:`ADVANTAGE_COUNT` (256) lights, and lower than both at every count?

    Returns ``{map: {"at_256": bool or None (no such row), "every_count": bool}}``."""
    out = {}
    for res in results:
        rs = ratios([res])
        at = [r for r in rs if r["count"] == ADVANTAGE_COUNT]
        out[res["map"]] = {
            "at_256": (min(at[0]["iid_ratio"], at[0]["independent_ratio"]) >= ADVANTAGE_RATIO) if at else None,
            "every_count": all(r["iid_ratio"] > 1 and r["independent_ratio"] > 1 for r in rs)}
    return out


def summary_markdown(results, meta, heading: str = "##") -> str:
    """The harness report's environment-lighting section: RMSE table (methods x counts x maps), the
    ratios dither vs iid and vs independent at each count, and the line of :func:`advantage_met`."""
    labels = [v[0] for v in VARIANTS]
    out = [f"{heading} Environment lighting: RMSE of dither-array light sets and baselines", "",
           f"`vcsampler.envlight.measure` (as `eval/envlights.py`): the harness's `envmap` scene without its "
           f"sky ({meta['size']}x{meta['size']} px, one primary ray per pixel centre), lit by N directional "
           "lights chosen from the map, every light shaded exactly (shadow ray + BSDF), so an image's "
           "error is its light set's alone. RMSE of the luminance error against the map itself (every "
           "texel a light, directions in the texels' bilinear footprints, 2 draws averaged); random "
           f"methods: mean over {meta['seeds']} seeds (± its standard error). `dither` = "
           "`vcsampler.env_lights` (rank mask thresholds against the inclusion probabilities, texel "
           "centres), `dither_fp` = the same with `footprint=True`, `independent` = independent "
           "inclusion with the same probabilities, `iid` = N i.i.d. importance samples, `median_cut` = "
           "Debevec's median cut (deterministic). Maps: `harness_sky` (the scene's sky) and `hdr_sun` "
           "(a 0.5° sun of radiance 20000 in one texel, clouds). Settings of this run: "
           f"{meta['args']}; {meta['total_time_s']:.0f} s.", ""]
    head = "| map | count | " + " | ".join(labels) + " | iid / dither | independent / dither |"
    out += [head, "|---|---:|" + "---:|" * (len(labels) + 2)]
    rat = {(r["map"], r["count"]): r for r in ratios(results)}
    for res in results:
        by = {(r["method"], r["count"]): r for r in res["rows"]}
        for c in sorted({r["count"] for r in res["rows"]}):
            cells = []
            for m in labels:
                r = by[(m, c)]
                cells.append(f"{r['rmse_ref']:.4g}" + (f" ± {r['rmse_ref_se']:.2g}" if r["seeds"] > 1 else ""))
            q = rat[(res["map"], c)]
            out.append(f"| {res['map']} | {c} | " + " | ".join(cells) +
                       f" | {q['iid_ratio']:.2f} | {q['independent_ratio']:.2f} |")
    out.append("")
    met = advantage_met(results)
    for res in results:
        m = met[res["map"]]
        at = rat.get((res["map"], ADVANTAGE_COUNT))
        at_txt = ("no 256-light row in this run" if at is None else
                  f"{at['iid_ratio']:.2f}x (iid) and {at['independent_ratio']:.2f}x (independent) at "
                  f"{ADVANTAGE_COUNT} lights: {'met' if m['at_256'] else '**not met**'}")
        out.append(f"Dither-array advantage on `{res['map']}` (RMSE at least {ADVANTAGE_RATIO}x below iid and "
                   f"independent at {ADVANTAGE_COUNT} lights, lower at every count): {at_txt}; lower at every count: "
                   f"{'yes' if m['every_count'] else '**no**'}. Reference noise {res['reference_noise_rmse']:.3g}; "
                   f"texel quadrature vs reference {res['quadrature_rmse_ref']:.3g} (the floor of texel-centre "
                   f"sets); Mitsuba envmap MIS render ({res['mc_spp']} spp) vs reference {res['mc_rmse_ref']:.3g} "
                   f"(its own noise {res['mc_noise_rmse']:.3g}).")
        out.append("")
    out.append("The harness's own convergence numbers for the `envmap` scene (Mitsuba's envmap emitter "
               "sampling, one emitter + one BSDF sample per spp, driven by each sampler's 2D samples) are "
               "in the scene's section above.")
    return "\n".join(out) + "\n"
