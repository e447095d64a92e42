"""Turning the measurements into the evaluation report: CSVs, PNG plots, verdict and target tables.

Comparisons between samplers that rendered different sample counts (``ldsampler`` rounds to powers
of 4, ``stratified``/``multijitter`` to squares, ``orthogonal`` to squares of primes) are made on
the log-log curve of each sampler, interpolated linearly in ``(log spp, log value)`` between the
counts it really rendered (never extrapolated: outside them the sampler has no value); every table says
which entries are interpolated (``*``).  Values are means over seeds; ``±`` is the half-width of
the 95 % Student-t interval of that mean.
"""
from __future__ import annotations

import csv
import io
import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from ..io import save_figure, write_text
from . import bias, denoise, metrics, sections
from .runner import CROP_SPP

METRICS = ("mse", "rel_mse", "mse_blur1", "mse_blur2", "gain_blur1", "gain_blur2", "lowfreq")
#: the measures after the denoiser (:mod:`.denoise`): in every table, plot and CSV when recorded
DENOISE_METRICS = denoise.MEASURES
VERDICT_METRICS = ("mse", "rel_mse", "mse_blur1", "mse_blur2", *DENOISE_METRICS)
LOW, HIGH = (1, 16), (64, 256)
LABELS = {"mse": "MSE", "rel_mse": "relMSE", "mse_blur1": "MSE blur σ=1", "mse_blur2": "MSE blur σ=2",
          "gain_blur1": "blur gain σ=1", "gain_blur2": "blur gain σ=2", "lowfreq": "low-freq fraction",
          "mse_oidn": "MSE after OIDN", "mse_oidn_aux": "MSE after OIDN+aux"}


def denoised(records_or_summary) -> bool:
    """Do the records (or a :func:`summarize` dict) carry the measures after the denoiser?"""
    rows = records_or_summary.values() if isinstance(records_or_summary, dict) else records_or_summary
    return any(DENOISE_METRICS[0] in r for r in rows)


# --------------------------------------------------------------------------------------------------
# aggregation

def summarize(records) -> dict:
    """``{(scene, sampler, spp): {metric: (mean, ci95), "n": seeds, "time_s": median}}``."""
    groups = defaultdict(list)
    for r in records:
        groups[(r["scene"], r["sampler"], int(r["spp"]))].append(r)
    # the denoiser's measures in every row once any render has them (a broken render has none)
    denoised_names = {k for r in records for k in r if k in DENOISE_METRICS}
    out = {}
    for key, rs in groups.items():
        row = {"n": len(rs)}
        names = set(METRICS) | denoised_names | {k for r in rs for k in r if k.startswith("tiling")}
        broken = sorted(int(r["seed"]) for r in rs if r.get("nonfinite_pixels"))
        for m in names:  # a cell with a render of NaN or infinite pixels has no measure (not the other seeds')
            row[m] = (float("nan"), float("nan")) if broken else metrics.mean_ci([r.get(m, float("nan")) for r in rs])
        if broken:
            row["nonfinite_seeds"] = broken
        # seed 0 pays the kernel compilation: the median over the others is the render time
        ts = [r["time_s"] for r in rs if r["seed"] != 0] or [r["time_s"] for r in rs]
        row["time_s"] = float(np.median(ts))
        out[key] = row
    return out


def curve(summary, scene, sampler, metric) -> tuple[np.ndarray, np.ndarray]:
    """``(spp, mean)`` of one sampler on one scene, sorted by spp."""
    pts = sorted((k[2], v[metric][0]) for k, v in summary.items() if k[0] == scene and k[1] == sampler)
    if not pts:
        return np.array([]), np.array([])
    a = np.array(pts, dtype=np.float64)
    return a[:, 0], a[:, 1]


def value_at(summary, scene, sampler, metric, spp) -> tuple[float, bool]:
    """``(value, exact)``: the mean at ``spp`` if rendered, else interpolated linearly in log-log
    between the two rendered counts around it; NaN outside the rendered range (no extrapolation:
    ``orthogonal`` cannot render 1 spp, so it has no value there)."""
    x, y = curve(summary, scene, sampler, metric)
    if x.size == 0:
        return float("nan"), False
    hit = np.nonzero(x == spp)[0]
    if hit.size:
        return float(y[hit[0]]), True
    if spp < x[0] or spp > x[-1] or np.any(y <= 0):
        return float("nan"), False
    lx, ly, t = np.log(x), np.log(y), math.log(spp)
    i = int(np.searchsorted(lx, t))
    w = (t - lx[i - 1]) / (lx[i] - lx[i - 1])
    return float(math.exp(ly[i - 1] + w * (ly[i] - ly[i - 1]))), False


def ladder_points(config, lo_hi) -> list[int]:
    lo, hi = lo_hi
    return [n for n in config["spp"] if lo <= n <= hi]


def verdict(summary, config, samplers) -> list[dict]:
    """Per scene and metric: the best sampler at low and high spp.

    Score = geometric mean of the sampler's value over ``independent``'s (or of the plain value
    without ``independent`` in the run), over the requested counts of the range at which *every*
    sampler has a value (rendered or interpolated): ``ldsampler`` and ``orthogonal`` cannot render
    1 or 2 spp, so with them the low range is scored at 4-16 spp.  When no count is common to all,
    each sampler is scored on its own counts (listed as ``partial``).
    """
    rows = []
    for scene in config["scenes"]:
        for m in (m for m in VERDICT_METRICS if m not in DENOISE_METRICS or denoised(summary)):
            row = {"scene": scene, "metric": m}
            for tag, rng in (("low", LOW), ("high", HIGH)):
                pts = ladder_points(config, rng)
                base = ({n: value_at(summary, scene, "independent", m, n)[0] for n in pts}
                        if "independent" in samplers else {n: 1.0 for n in pts})
                ratios, inexact = {}, {}
                for s in samplers:
                    r = {}
                    for n in pts:
                        v, exact = value_at(summary, scene, s, m, n)
                        if v > 0 and math.isfinite(v) and base[n] > 0 and math.isfinite(base[n]):
                            r[n] = v / base[n]
                            if not exact:
                                inexact.setdefault(s, set()).add(n)
                    if r:
                        ratios[s] = r
                if not ratios:
                    row[tag] = None
                    continue
                common = sorted(set.intersection(*(set(r) for r in ratios.values())))
                scores, partial = {}, []
                for s, r in ratios.items():
                    use = common or sorted(r)
                    scores[s] = math.exp(np.mean([math.log(r[n]) for n in use]))
                    if not common:
                        partial.append(f"{s} ({'/'.join(map(str, use))})")
                order = sorted(scores, key=scores.get)
                best = order[0]
                row[tag] = {"best": best, "second": order[1] if len(order) > 1 else None,
                            "ratio_second": scores[order[1]] / scores[best] if len(order) > 1 else None,
                            "vs_independent": 1.0 / scores[best] if "independent" in samplers else None,
                            "spp": common, "partial": partial,
                            "missing": [s for s in samplers if s not in ratios],
                            "interpolated": sorted(s for s in ratios
                                                   if inexact.get(s, set()) & set(common or ratios[s]))}
            rows.append(row)
    return rows


#: the criteria the dither-array sampler is held to (:func:`criteria`), by their report headings
CRITERIA = {
    "blur_low": "lowest blurred MSE (σ = 1 px) of all samplers at every count 1-16 it renders, against each "
                "other sampler at the counts that sampler really renders (a tie within the 95 % interval "
                "of the difference counts: `yes (tie)`)",
    "blur_geomean": "geometric mean, over the counts 1-16 both render, of the other's blurred MSE over ours "
                    "at least 1.25 for `zsobol` and for `ldsampler`",
    "mse_4up": "plain MSE at every count >= 4 not above `ldsampler`'s or `stratified`'s where they render "
               "that count (ties within the 95 % interval count)",
}
#: the peers of the geometric-mean criterion and the factor it asks for
GEOMEAN_PEERS, GEOMEAN_FACTOR = ("zsobol", "ldsampler"), 1.25


def _exact(summary, scene, sampler, metric, n):
    """``(mean, ci95)`` where ``sampler`` really rendered ``n`` samples, else None."""
    row = summary.get((scene, sampler, n))
    if row is None or metric not in row or not math.isfinite(row[metric][0]):
        return None
    return row[metric]


def _ratio(a: float, b: float) -> float:
    """``a / b``, NaN where ``b`` is 0 (a window that only sees background renders without error)."""
    return a / b if b != 0 else float("nan")


def _not_above(ours, other) -> bool:
    """``ours <= other``, or above it by less than the 95 % interval of the difference."""
    (a, ca), (b, cb) = ours, other
    return a <= b or a - b <= math.hypot(ca if math.isfinite(ca) else 0.0, cb if math.isfinite(cb) else 0.0)


def criteria(summary, config, samplers, biased=frozenset()) -> list[dict]:
    """:data:`CRITERIA` for every ``vcsampler`` entry; peers compared only at counts they really render.

    ``biased``: the (scene, sampler, spp) cells the bias check flags (:mod:`.bias`); a row names the
    peers of its comparison among them (``best_other_biased``, ``biased_peers``) and counts them as usual.

    Rows: ``criterion`` ``"blur_low"`` (one per entry, scene and count 1-16: ``met``, the best other
    sampler there and the ratios over ``independent`` and ``zsobol``), ``"blur_geomean"`` (one per
    entry, scene -- and ``"all scenes"`` -- and peer of :data:`GEOMEAN_PEERS`: ``factor``, the geometric
    mean of peer / ours, over ``counts``) and ``"mse_4up"`` (one per entry, scene and count >= 4)."""
    rows = []
    ours = [s for s in samplers if s.split(":")[0] == "vcsampler"]
    others = [s for s in samplers if s not in ours]
    for v in ours:
        logs_all = {p: [] for p in GEOMEAN_PEERS}
        for scene in config["scenes"]:
            xs, _ = curve(summary, scene, v, "mse_blur1")
            logs = {p: [] for p in GEOMEAN_PEERS}
            for n in (int(x) for x in xs):
                mine = _exact(summary, scene, v, "mse_blur1", n)
                if mine is None:  # no finite measure (a cell with a render of NaN pixels has none)
                    continue
                if LOW[0] <= n <= LOW[1]:
                    peer = {s: e for s in others if (e := _exact(summary, scene, s, "mse_blur1", n)) is not None}
                    best = min(peer, key=lambda s: peer[s][0]) if peer else None
                    ind, zs = peer.get("independent"), peer.get("zsobol")
                    rows.append({"criterion": "blur_low", "sampler": v, "scene": scene, "spp": n, "value": mine[0],
                                 "ci": mine[1], "best_other": best,
                                 "best_other_value": peer[best][0] if best else float("nan"),
                                 "best_other_biased": (scene, best, n) in biased,
                                 "independent_ratio": _ratio(ind[0], mine[0]) if ind else float("nan"),
                                 "zsobol_ratio": _ratio(zs[0], mine[0]) if zs else float("nan"),
                                 "lowest": best is None or mine[0] < peer[best][0],
                                 "met": all(_not_above(mine, e) for e in peer.values())})
                    for p in GEOMEAN_PEERS:
                        if p in peer:
                            if peer[p][0] > 0 and mine[0] > 0:  # an error of exactly 0 has no ratio
                                logs[p].append(math.log(peer[p][0] / mine[0]))
                if n >= 4:
                    m = _exact(summary, scene, v, "mse", n)
                    st, ld = (_exact(summary, scene, s, "mse", n) for s in ("stratified", "ldsampler"))
                    if st is None and ld is None:
                        continue
                    rows.append({"criterion": "mse_4up", "sampler": v, "scene": scene, "spp": n, "value": m[0],
                                 "vs_stratified": _ratio(m[0], st[0]) if st else float("nan"),
                                 "vs_ldsampler": _ratio(m[0], ld[0]) if ld else float("nan"),
                                 "biased_peers": [s for s, e in (("stratified", st), ("ldsampler", ld))
                                                  if e is not None and (scene, s, n) in biased],
                                 "met": all(_not_above(m, e) for e in (st, ld) if e is not None)})
            for p in GEOMEAN_PEERS:
                if logs[p]:
                    logs_all[p] += logs[p]
                    f = math.exp(np.mean(logs[p]))
                    rows.append({"criterion": "blur_geomean", "sampler": v, "scene": scene, "peer": p,
                                 "factor": f, "counts": len(logs[p]), "met": f >= GEOMEAN_FACTOR})
        for p in GEOMEAN_PEERS:
            if logs_all[p]:
                f = math.exp(np.mean(logs_all[p]))
                rows.append({"criterion": "blur_geomean", "sampler": v, "scene": "all scenes", "peer": p,
                             "factor": f, "counts": len(logs_all[p]), "met": f >= GEOMEAN_FACTOR})
    return rows


def ranking(summary, config, samplers) -> list[dict]:
    """Every sampler's geometric mean, over scenes and requested counts, of its value over
    ``independent``'s: blurred MSE (sigma 1) at 1-16 spp and MSE at >= 4 spp (the two criteria).

    Only the (scene, count) points at which *every* sampler has a value are used (``ldsampler``
    has none at 1 or 2 spp), so all samplers are ranked on the same points; when no point is common
    to all, each sampler uses its own points (the count of points is returned either way)."""
    out = {s: {"sampler": s} for s in samplers}
    for tag, m, keep in (("blur_low", "mse_blur1", lambda n: LOW[0] <= n <= LOW[1]),
                         ("mse_4up", "mse", lambda n: n >= 4)):
        ratios = {s: {} for s in samplers}
        inexact = {s: set() for s in samplers}
        for scene in config["scenes"]:
            for n in (n for n in config["spp"] if keep(n)):
                b = value_at(summary, scene, "independent", m, n)[0]
                for s in samplers:
                    v, exact = value_at(summary, scene, s, m, n)
                    if v > 0 and b > 0 and math.isfinite(v) and math.isfinite(b):
                        ratios[s][(scene, n)] = v / b
                        if not exact:
                            inexact[s].add((scene, n))
        common = set.intersection(*(set(r) for r in ratios.values())) if ratios else set()
        for s in samplers:
            pts = common if common else set(ratios[s])
            logs = [math.log(ratios[s][p]) for p in pts if p in ratios[s]]
            out[s][tag] = math.exp(np.mean(logs)) if logs else float("nan")
            out[s][tag + "_n"] = len(logs)
            out[s][tag + "_interpolated"] = len(inexact[s] & pts)
    return list(out.values())


# --------------------------------------------------------------------------------------------------
# files

def records_csv(records) -> str:
    keys = ["scene", "sampler", "spp", "spp_requested", "seed", "size", "time_s", "code", *METRICS,
            *(DENOISE_METRICS if denoised(records) else ())]
    extra = sorted({k for r in records for k in r if k not in keys})
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(keys + extra)
    for r in sorted(records, key=lambda r: (r["scene"], r["sampler"], r["spp"], r["seed"])):
        w.writerow([" ".join(map(str, r[k])) if k == "spp_requested" else _fmt_csv(r.get(k))
                    for k in keys + extra])
    return buf.getvalue()


def summary_csv(summary, checked=None) -> str:
    """One row per (scene, sampler, spp): seeds, time, every measure with its 95 % half-width, and with
    ``checked`` (:func:`bias_results`) the bias check's relative bias, its half-width, Holm p and verdict
    (empty where the cell was not checked)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    tiles = sorted({k for v in summary.values() for k in v if k.startswith("tiling")})
    ms = list(METRICS) + list(DENOISE_METRICS if denoised(summary) else ()) + tiles
    bias_cols = ["bias_rel", "bias_rel_ci95", "bias_p_holm", "biased"] if checked is not None else []
    w.writerow(["scene", "sampler", "spp", "seeds", "time_s"] + [c for m in ms for c in (m, m + "_ci95")] + bias_cols)
    for k in sorted(summary):
        v = summary[k]
        row = [*k, v["n"], _fmt_csv(v["time_s"])] + [_fmt_csv(x) for m in ms for x in v.get(m, (None, None))]
        if checked is not None:
            r = checked.get(k)
            row += ([_fmt_csv(r["rel_bias"]), _fmt_csv(r["rel_bias_ci"]), _fmt_csv(r["p_holm"]),
                     int(r["biased"])] if r else ["", "", "", ""])
        w.writerow(row)
    return buf.getvalue()


def _fmt_csv(x):
    if isinstance(x, float):
        return repr(x)
    return "" if x is None else x


def _g(x, digits=3) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


# --------------------------------------------------------------------------------------------------
# plots

def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _colors(samplers):
    plt = _plt()
    palette = list(plt.get_cmap("tab10").colors) + list(plt.get_cmap("Dark2").colors)
    return {s: palette[i % len(palette)] for i, s in enumerate(samplers)}


def _save(fig, path: Path) -> None:
    save_figure(fig, path, dpi=90, bbox_inches="tight")
    _plt().close(fig)


def _legend_outside(fig, ax) -> None:
    """One legend for the figure, right of the axes, so that it covers no data."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8, frameon=False)


def _positive_errorbars(y, e, floor) -> np.ndarray:
    """``yerr`` rows (below, above) of an interval ``y ± e`` on a log axis: the lower end is clipped
    to ``floor`` (> 0) where ``y - e`` is not positive, so every bar stays on the axis."""
    y, e = np.asarray(y, dtype=np.float64), np.asarray(e, dtype=np.float64)
    lower = np.where(y - e > floor, e, np.maximum(y - floor, 0.0))
    return np.vstack([lower, e])


def plot_convergence(summary, scene, samplers, path: Path) -> None:
    plt = _plt()
    col = _colors(samplers)
    panels = ["mse", "rel_mse", "mse_blur1", "gain_blur1"]
    if denoised(summary):
        panels += list(DENOISE_METRICS)
    ncol = 3 if len(panels) > 4 else 2
    fig, axes = plt.subplots(2, ncol, figsize=(5.2 * ncol, 8), squeeze=False)
    for ax in axes.flat[len(panels):]:
        ax.axis("off")
    for ax, m in zip(axes.flat, panels):
        log = m != "gain_blur1"
        ys = [v[m][0] for k, v in summary.items() if k[0] == scene and math.isfinite(v[m][0]) and v[m][0] > 0]
        floor = 0.3 * min(ys) if ys else 1e-12
        for s in samplers:
            pts = sorted((k[2], v[m]) for k, v in summary.items() if k[0] == scene and k[1] == s)
            if not pts:
                continue
            x = [p[0] for p in pts]
            y = np.array([p[1][0] for p in pts])
            e = np.array([p[1][1] if math.isfinite(p[1][1]) else 0.0 for p in pts])
            style = "-" if s.startswith("vcsampler") else "--"
            ax.errorbar(x, y, yerr=_positive_errorbars(y, e, floor) if log else e, fmt=style, marker="o", ms=3,
                        lw=2 if s.startswith("vcsampler") else 1, color=col[s], label=s, capsize=2)
        ax.set_xscale("log", base=2)
        if log:
            ax.set_yscale("log")
            ax.set_ylim(bottom=floor)
        else:
            ax.axhline(1.0, color="k", lw=0.7, ls=":")
        ax.set_xlabel("samples per pixel (real count)")
        ax.set_title(LABELS[m])
        ax.grid(True, which="both", alpha=0.3)
    _legend_outside(fig, axes[0, 0])
    fig.suptitle(f"{scene}: convergence (mean over seeds, 95% CI; lower ends clipped to the axis)")
    fig.tight_layout()
    _save(fig, path)


def plot_spectra(spectra, summary, scene, samplers, spp_list, size, path: Path) -> None:
    plt = _plt()
    col = _colors(samplers)
    fig, axes = plt.subplots(1, len(spp_list), figsize=(5 * len(spp_list), 4), squeeze=False)
    for ax, n in zip(axes[0], spp_list):
        for s in samplers:
            specs = spectra.get((scene, s, n))
            if not specs:
                continue
            p = np.mean(specs, axis=0)
            m = summary[(scene, s, n)]["mse"][0]
            f = (np.arange(p.size) + 0.5) * 0.5 / p.size
            ax.plot(f, p / m if m > 0 else p, color=col[s], label=s,
                    lw=2 if s.startswith("vcsampler") else 1)
        ax.axhline(1.0, color="k", lw=0.7, ls=":")
        ax.axvline(0.25, color="gray", lw=0.7, ls="--")
        ax.set_yscale("log")
        ax.set_xlabel("frequency (cycles/pixel)")
        ax.set_ylabel("power / MSE (white = 1)")
        ax.set_title(f"{scene}: error RAPS at {n} spp")
        ax.grid(True, alpha=0.3)
    _legend_outside(fig, axes[0, 0])
    fig.tight_layout()
    _save(fig, path)


def _tonemap(img):
    return np.clip(np.clip(img, 0, None) ** (1 / 2.2), 0, 1)


def plot_crops(images, reference, scene, samplers, spp_list, path: Path, crop: int = 64) -> None:
    plt = _plt()
    h, w = reference.shape[:2]
    cy, cx = min(crop, h), min(crop, w)
    y0, x0 = (h - cy) // 2, (w - cx) // 2
    sl = (slice(y0, y0 + cy), slice(x0, x0 + cx))
    ref_y = metrics.luminance(reference)
    scale = {}
    for n in spp_list:
        errs = [np.abs(metrics.luminance(images[(scene, s, n)]) - ref_y)[sl]
                for s in samplers if (scene, s, n) in images]
        scale[n] = float(np.percentile(np.concatenate([e.ravel() for e in errs]), 99)) if errs else 1.0
    rows = ["reference", *samplers]
    cols = len(spp_list) * 2
    mappable = {}
    # one more, thin row at the bottom holds the colour bars of the error columns
    fig, all_axes = plt.subplots(len(rows) + 1, cols, figsize=(1.6 * cols, 1.6 * len(rows) + 0.5), squeeze=False,
                                 gridspec_kw={"wspace": 0.05, "hspace": 0.08,
                                              "height_ratios": [1.0] * len(rows) + [0.09]})
    axes, bar_axes = all_axes[:-1], all_axes[-1]
    for ax in bar_axes:
        ax.axis("off")
    for i, s in enumerate(rows):
        for j in range(cols):
            ax = axes[i, j]
            ax.set_xticks([])
            ax.set_yticks([])
            n = spp_list[j % len(spp_list)]
            if s == "reference":
                if j < len(spp_list):
                    ax.imshow(_tonemap(reference[sl]), interpolation="nearest")
                    ax.set_title(f"{n} spp" if i == 0 else "", fontsize=8)
                else:
                    ax.set_title(f"error {n} spp", fontsize=8)
                    ax.axis("off")
                if j == 0:
                    ax.set_ylabel("reference", fontsize=7)
                continue
            img = images.get((scene, s, n))
            if img is None:
                ax.text(0.5, 0.5, "n/a", ha="center", va="center", fontsize=7, transform=ax.transAxes)
            elif j < len(spp_list):
                ax.imshow(_tonemap(img[sl]), interpolation="nearest")
            else:
                e = (metrics.luminance(img) - ref_y)[sl]
                mappable[n] = ax.imshow(e, cmap="RdBu_r", vmin=-scale[n], vmax=scale[n], interpolation="nearest")
            if j == 0:
                ax.set_ylabel(s, fontsize=6)
    for j, n in enumerate(spp_list):  # one colour bar under each error column: luminance error
        if n in mappable:
            cax = bar_axes[len(spp_list) + j]
            cax.axis("on")
            cb = fig.colorbar(mappable[n], cax=cax, orientation="horizontal")
            cb.ax.tick_params(labelsize=6)
            cb.set_label(f"luminance error, {n} spp", fontsize=6)
    fig.suptitle(f"{scene}: seed-0 renders ({cx}x{cy} centre crop) and luminance errors", fontsize=9, y=0.91)
    _save(fig, path)


# --------------------------------------------------------------------------------------------------
# the report: one function per section, each returning its markdown lines

def _resolution(data, scene, cfg) -> str:
    w, h = (data.get("sources") or {}).get(scene, {}).get("resolution") or (cfg["size"], cfg["size"])
    return f"{w}x{h}"


def _references_text(data, cfg) -> str:
    """What the references are, from their metadata: the count really rendered (samplers round a batch's
    count: ``ldsampler`` to a power of 4, ``multijitter`` to ...), or the user's files."""
    metas = [(data.get("references") or {}).get(s, (None, {}))[1] for s in cfg["scenes"]]
    rendered = sorted({(m.get("spp"), m.get("sampler"), m.get("batches")) for m in metas
                       if m.get("mse_estimate") is not None})
    parts = [f"rendered references {spp} spp (`{smp}`, {b} batches"
             + (f"; {cfg['ref_spp']} asked" if spp != cfg.get("ref_spp") else "") + ")"
             for spp, smp, b in rendered]
    users = sum(1 for m in metas if m.get("mse_estimate") is None)
    if users:
        parts.append(f"the user's reference file for {users} scene{'s' if users > 1 else ''}")
    return "; ".join(parts) or "no references"


def _nonfinite(records) -> list[str]:
    """``"sampler on scene at N spp (seeds ...: P pixels)"`` for every cell with a non-finite render."""
    cells = defaultdict(list)
    for r in records:
        if r.get("nonfinite_pixels"):
            cells[(r["scene"], r["sampler"], int(r["spp"]))].append((int(r["seed"]), int(r["nonfinite_pixels"])))
    return [f"`{smp}` on {scene} at {n} spp (seed{'s' if len(v) > 1 else ''} "
            f"{', '.join(str(sd) for sd, _ in sorted(v))}: {sum(px for _, px in v)} pixels)"
            for (scene, smp, n), v in sorted(cells.items())]


def _header(data, cfg, samplers, records) -> list[str]:
    scenes_txt = ", ".join(f"{s} ({_resolution(data, s, cfg)} px)" for s in cfg["scenes"])
    out = ["# vcsampler evaluation report\n",
           f"Scenes {scenes_txt}; samplers "
           f"{', '.join(f'`{s}`' for s in samplers)}; requested spp {list(cfg['spp'])}; "
           f"{cfg['seeds']} seeds (0..{cfg['seeds'] - 1}); {_references_text(data, cfg)}"
           + (f"; Mitsuba variant `{cfg['variant']}`" if cfg.get("variant") else "")
           + f"{' -- quick mode' if cfg.get('quick') else ''}."]
    if "wall_s" in data:
        out.append(f"Wall time of this run: {data['wall_s']:.0f} s ({data.get('rendered', 0)} new renders, "
                   f"{len(records)} in total, the rest from the cache).")
    missing = cfg.get("extra", {}).get("missing_samplers")
    if missing:
        out.append("\nNot measured in this run: " + "; ".join(missing) + ".")
    broken = _nonfinite(records)
    if broken:
        out.append("\n**Renders with NaN or infinite pixels** (the integrator returned invalid samples with that "
                   "sampler -- Mitsuba's `multijitter`, `stratified` and `orthogonal` return exactly 1.0 now and "
                   "then; these (scene, sampler, count) cells have no measure and are left out of every "
                   "comparison): " + "; ".join(broken) + ".")
    if not denoised(records):
        out.append("\n" + _no_denoiser(cfg))
    out.append("\nAll errors are on the luminance (Rec. 709) of the render minus the reference. Blurred MSE: "
               "the error image convolved with a toroidal Gaussian of σ = 1 or 2 px; blur gain = blurred MSE "
               "/ (MSE · Σk²), 1 for white error, < 1 for blue-noise error. Low-frequency fraction: error power "
               "at |f| < 0.25 cycles/px over the total (white noise ≈ 0.196). Samplers that round the sample "
               "count are compared on their log-log curves at the requested counts (`*` = interpolated)."
               + (" MSE after OIDN: the MSE of Intel Open Image Denoise's output (RT filter, HDR, quality high) "
                  "on the colour alone; +aux: with the albedo and shading-normal AOVs rendered with the same "
                  "sampler, count and seed (prefiltered by OIDN)." if denoised(records) else "") + "\n")
    return out


def _references_section(data, cfg, summary) -> list[str]:
    out = ["## References\n", "| scene | spp | reference MSE (estimated) | smallest measured MSE | ratio |",
           "|---|---|---|---|---|"]
    for scene in cfg["scenes"]:
        _, meta = data["references"][scene]
        smallest = min((v["mse"][0] for k, v in summary.items() if k[0] == scene), default=float("nan"))
        est = meta.get("mse_estimate")
        if est is None:  # the user's own reference: its error is unknown
            out.append(f"| {scene} | user's file `{meta.get('file', '?')}` | unknown | {_g(smallest)} | n/a |")
            continue
        r = smallest / est if est > 0 else float("nan")
        ratio = (f"{_g(r)}x{' (**reference error not negligible**)' if r < 10 else ''}" if math.isfinite(r)
                 else "n/a (no error measured)")
        out.append(f"| {scene} | {meta['spp']} (`{meta.get('sampler', '?')}`) | {_g(est)} | {_g(smallest)} | "
                   f"{ratio} |")
    return out


def _verdict_section(cfg, summary, samplers) -> list[str]:
    out = ["\n## Verdict: best sampler per scene and metric\n",
           f"Score: geometric mean of the sampler's value over `independent`'s at the same count, over the "
           f"requested counts in {LOW[0]}-{LOW[1]} (low) and {HIGH[0]}-{HIGH[1]} (high) spp at which every "
           "sampler has a value (`ldsampler` and `orthogonal` round 1 and 2 spp up to 4, so with them the "
           "low range is scored at 4-16 spp; the counts used follow each entry; a `*` after a sampler: "
           "some of its values are interpolated on its log-log curve, at counts it does not render). In "
           "brackets: the runner-up's score over the best's, and independent's over the best's.\n",
           "| scene | metric | best at low spp | best at high spp |", "|---|---|---|---|"]
    for row in verdict(summary, cfg, samplers):
        cells = []
        for tag in ("low", "high"):
            v = row[tag]
            star = (lambda name, v=v: f"{name}*" if v and name in v.get("interpolated", ()) else name)  # noqa: E731
            cells.append("n/a" if v is None else
                         f"**{star(v['best'])}** ("
                         + (f"2nd {star(v['second'])} x{_g(v['ratio_second'])}, " if v["second"] is not None else "")
                         + f"indep x{_g(v['vs_independent'])})"
                         + (f" at {'/'.join(map(str, v['spp']))} spp" if v["spp"] else
                            f"; each at its own counts: {', '.join(v['partial'])}"))
        out.append(f"| {row['scene']} | {LABELS[row['metric']]} | {cells[0]} | {cells[1]} |")
    return out


def _met_low(r) -> str:
    """``yes`` when strictly lowest, ``yes (tie)`` when another sampler is lower within the interval."""
    if not r["met"]:
        return "**no**"
    return "yes" if r["lowest"] else "yes (tie)"


def _criteria_section(cfg, summary, samplers, biased=frozenset()) -> list[str]:
    rows = criteria(summary, cfg, samplers, biased)
    out = ["\n## The dither-array sampler against the others: blurred MSE at 1-16 spp, MSE at >= 4 spp\n"]
    if not rows:
        return out + ["No `vcsampler` entry was measured in this run: the criteria cannot be checked."]
    if any(e.split(":")[0] == "zsobol" and "ordering=seeded" not in e for e in samplers):
        out.append("(`zsobol`'s renders at different seeds are not independent -- pbrt-v4's Z-order is the same "
                   "for every seed -- so its intervals, computed from its seeds, are narrower than its real "
                   "uncertainty; `zsobol:ordering=seeded` has independent seeds: docs/check.md.)\n")
    out += [f"Blurred MSE at 1-16 spp: {CRITERIA['blur_low']}.\n",
            "| sampler | scene | spp | blurred MSE ± 95 % | best other | its value | indep / ours | zsobol / ours "
            "| met |", "|---|---|---|---|---|---|---|---|---|"]
    for r in (r for r in rows if r["criterion"] == "blur_low"):
        out.append(f"| {r['sampler']} | {r['scene']} | {r['spp']} | {_g(r['value'])} ± {_g(r['ci'], 2)} | "
                   f"{r['best_other']}{' (biased)' if r['best_other_biased'] else ''} | "
                   f"{_g(r['best_other_value'])} | {_g(r['independent_ratio'])} | "
                   f"{_g(r['zsobol_ratio'])} | {_met_low(r)} |")
    out += [f"\nAdvantage in blurred MSE: {CRITERIA['blur_geomean']}.\n",
            "| sampler | scene | " + " | ".join(f"{p} / ours (counts)" for p in GEOMEAN_PEERS) + " | met |",
            "|---|---|" + "---|" * len(GEOMEAN_PEERS) + "---|"]
    geo = [r for r in rows if r["criterion"] == "blur_geomean"]
    for key in dict.fromkeys((r["sampler"], r["scene"]) for r in geo):
        rs = {r["peer"]: r for r in geo if (r["sampler"], r["scene"]) == key}
        cells = [f"{_g(rs[p]['factor'])} ({rs[p]['counts']})" if p in rs else "-" for p in GEOMEAN_PEERS]
        out.append(f"| {key[0]} | {key[1]} | " + " | ".join(cells) +
                   f" | {'yes' if all(r['met'] for r in rs.values()) else '**no**'} |")
    out += [f"\nMSE at >= 4 spp: {CRITERIA['mse_4up']}.\n",
            "| sampler | scene | spp | MSE | ours / stratified | ours / ldsampler | met |",
            "|---|---|---|---|---|---|---|"]
    for r in (r for r in rows if r["criterion"] == "mse_4up"):
        mark = {p: " (biased)" if p in r["biased_peers"] else "" for p in ("stratified", "ldsampler")}
        out.append(f"| {r['sampler']} | {r['scene']} | {r['spp']} | {_g(r['value'])} | "
                   f"{_g(r['vs_stratified'])}{mark['stratified']} | {_g(r['vs_ldsampler'])}{mark['ldsampler']} | "
                   f"{'yes' if r['met'] else '**no**'} |")
    if biased:
        out.append("\n(biased): the bias check below flags that peer's cell -- its estimate is off in expectation "
                   "there, which does not say that its lower error comes from the bias (the check's share of the "
                   "MSE does); the comparison counts it as any other.")
    out += ["\n| sampler | " + " | ".join(f"{c}: met" for c in CRITERIA) + " |", "|---|" + "---|" * len(CRITERIA)]
    for v in dict.fromkeys(r["sampler"] for r in rows):
        cells = []
        for c in CRITERIA:
            rs = [r for r in rows if r["criterion"] == c and r["sampler"] == v and r.get("scene") != "all scenes"]
            cells.append(f"{sum(r['met'] for r in rs)} of {len(rs)}")
        out.append(f"| {v} | " + " | ".join(cells) + " |")
    return out


def bias_results(data) -> dict:
    """The bias check (:func:`.bias.check_cells`) of every cell of ``data`` that has its renders' block means
    and a scene reference to test against: ``{(scene, sampler, spp): result or None}``."""
    blocks, refs = data.get("blocks") or {}, data.get("reference_blocks") or {}
    cells = {k: b for k, b in blocks.items() if b is not None and refs.get(k[0]) is not None}
    return bias.check_cells(cells, refs)


def _bias_section(data, cfg, samplers, results, summary=None) -> list[str]:
    blocks, refs = data.get("blocks") or {}, data.get("reference_blocks") or {}
    out = ["\n## Bias check\n",
           f"Is a sampler's mean over its seeds off the reference by more than the noise of both? Welch's t test "
           f"of the mean luminance error over the seeds, on the whole image and on each of {bias.GRID}x"
           f"{bias.GRID} blocks (against the reference's own error, from its batches), Bonferroni over those "
           f"tests and Holm over the {sum(r is not None for r in results.values())} cells checked; a cell is "
           f"biased when its corrected p-value is below {bias.ALPHA} (module `vcsampler.harness.bias`). "
           "Relative bias: the mean error of the image over the reference's mean luminance, ± its 95 % "
           "interval; block: the block with the smallest p (row, column), its mean error over the reference's "
           "mean there; share of the MSE: the squared bias of the block means (less their noise) over the "
           "cell's MSE, a lower bound of what the bias contributes (its variation inside a block is not "
           "counted) -- at higher counts the variance falls and the bias stays.\n"]
    flagged = sorted(k for k, r in results.items() if r is not None and r["biased"])
    if flagged:
        out += ["| scene | sampler | spp | relative bias | block | its relative bias | share of the MSE | p (Holm) |",
                "|---|---|---|---|---|---|---|---|"]
        for k in flagged:
            r = results[k]
            mse = (summary or {}).get(k, {}).get("mse", (float("nan"),))[0]
            share = f"{r['bias_sq'] / mse:.1%}" if mse > 0 else "n/a"
            out.append(f"| {k[0]} | {k[1]} | {k[2]} | {r['rel_bias']:+.2%} ± {r['rel_bias_ci']:.2%} | "
                       f"{r['block'][0]}, {r['block'][1]} | {r['block_rel_bias']:+.1%} | {share} | {r['p_holm']:.1e} |")
        out.append("")
    elif any(r is not None for r in results.values()):
        out.append("No cell is biased at this level.\n")
    else:
        out.append("No cell could be checked.\n")
    out += ["| sampler | cells checked | biased |", "|---|---|---|"]
    for s in samplers:
        rs = [r for k, r in results.items() if k[1] == s and r is not None]
        out.append(f"| {s} | {len(rs)} | {sum(r['biased'] for r in rs)} |")
    unchecked = sorted(k for k in blocks if results.get(k) is None)
    if unchecked:
        out.append(f"\nNot checked: {len(unchecked)} cells (renders cached by a version that kept no block means, "
                   f"a render with NaN pixels, fewer than {bias.MIN_SEEDS} seeds or a film under {bias.GRID} px; "
                   "a fresh `--cache` checks the first).")
    unknown = [s for s in cfg["scenes"] if refs.get(s) is not None and refs[s]["var"] is None]
    if unknown:
        out.append(f"\nThe reference's own error is unknown for {', '.join(unknown)} (the user's file, or its batches "
                   "are no longer in the cache) and taken as zero there: an inexact reference makes every "
                   "sampler look biased on that scene.")
    return out


def _ranking_section(cfg, summary, samplers) -> list[str]:
    if "independent" not in samplers:
        return []
    out = ["\n## Overall ranking\n",
           "Geometric mean of the value over `independent`'s, over the (scene, requested count) points "
           "at which every sampler has a value (`ldsampler` and `orthogonal` have none at 1 and 2 spp); "
           "lower is better; the number of points in brackets, with `*k` where k of them are interpolated "
           "on the sampler's log-log curve (a count it does not render). This is how the default options of "
           "`vcsampler` are chosen.\n",
           "| sampler | blurred MSE σ=1, 1-16 spp | MSE, >= 4 spp |", "|---|---|---|"]

    def points(r, tag):
        k = r.get(tag + "_interpolated", 0)
        return f"{r[tag + '_n']}{f' *{k}' if k else ''}"
    for r in sorted(ranking(summary, cfg, samplers), key=lambda r: r["blur_low"]):
        out.append(f"| {r['sampler']} | {_g(r['blur_low'])} ({points(r, 'blur_low')}) | "
                   f"{_g(r['mse_4up'])} ({points(r, 'mse_4up')}) |")
    return out


def _scene_section(data, cfg, summary, samplers, scene, out_dir: Path) -> list[str]:
    """One scene: description, convergence / spectrum / crop plots (written here), the measures table."""
    out = [f"\n## Scene `{scene}`\n", (data.get("sources") or {}).get(scene, {}).get("description", "") + "\n"]
    import warnings
    with warnings.catch_warnings():  # a scene without error (all zero) has nothing to draw on log axes
        warnings.filterwarnings("ignore", message="Data has no positive values", category=UserWarning)
        plot_convergence(summary, scene, samplers, out_dir / f"convergence_{scene}.png")
    out.append(f"![convergence {scene}](convergence_{scene}.png)\n")
    spec_spp = [n for n in CROP_SPP if any((scene, s, n) in data["spectra"] for s in samplers)]
    if spec_spp:
        plot_spectra(data["spectra"], summary, scene, samplers, spec_spp, cfg["size"],
                     out_dir / f"spectrum_{scene}.png")
        out.append(f"![error spectra {scene}](spectrum_{scene}.png)\n")
    plot_crops(data["images"], data["references"][scene][0], scene, samplers, list(CROP_SPP),
               out_dir / f"crops_{scene}.png")
    dn = denoised(summary)
    out += [f"![crops {scene}](crops_{scene}.png)\n",
            "| sampler | spp | MSE ± 95% | relMSE | blur σ1 | gain σ1 | gain σ2 | low-freq | tiling max |"
            + (" OIDN ± 95% | OIDN+aux ± 95% |" if dn else ""),
            "|---|---|---|---|---|---|---|---|---|" + ("---|---|" if dn else "")]
    for s in samplers:
        for k in sorted(k for k in summary if k[0] == scene and k[1] == s):
            v = summary[k]
            tiles = [v[t][0] for t in v if t.startswith("tiling") and math.isfinite(v[t][0])]
            row = (f"| {s} | {k[2]} | {_g(v['mse'][0])} ± {_g(v['mse'][1], 2)} | {_g(v['rel_mse'][0])} | "
                   f"{_g(v['mse_blur1'][0])} | {_g(v['gain_blur1'][0])} | {_g(v['gain_blur2'][0])} | "
                   f"{_g(v['lowfreq'][0])} | {_g(max(tiles)) if tiles else 'n/a'} |")
            if dn:
                row += "".join(f" {_g(v[m][0])} ± {_g(v[m][1], 2)} |" for m in DENOISE_METRICS)
            out.append(row)
    out.append("\nFitted log-log slopes of MSE (all rendered counts): " + ", ".join(
        f"{s} {_g(metrics.loglog_slope(*curve(summary, scene, s, 'mse')))}" for s in samplers) + ".")
    return out


def denoiser_rows(records, config, samplers) -> list[dict]:
    """For every ``vcsampler`` entry, scene and real count that ``independent`` rendered too: the ratio
    independent / ours of the mean MSE before the denoiser and after it (colour only, and with the
    AOVs), each with its 95 % interval (:func:`metrics.ratio_ci`: the seeds of two samplers are
    independent renders); the ratio ours / independent's of the mean *denoiser gain* (MSE before over
    MSE after OIDN+aux, per render), whose interval answers whether the denoiser removes more of the
    blue-noise error than of white-noise error (``verdict``: ``"helps"`` above 1, ``"hurts"`` below);
    and the best other sampler after OIDN+aux at that count."""
    groups = defaultdict(list)
    for r in records:
        groups[(r["scene"], r["sampler"], int(r["spp"]))].append(r)

    def vals(key, m):
        return [r.get(m, float("nan")) for r in groups.get(key, [])]
    ours = [s for s in samplers if s.split(":")[0] == "vcsampler"]
    rows = []
    for scene in config["scenes"]:
        for v in ours:
            for n in sorted(k[2] for k in groups if k[0] == scene and k[1] == v):
                ind = (scene, "independent", n)
                if ind not in groups:
                    continue
                row = {"scene": scene, "sampler": v, "spp": n}
                for m in ("mse", *DENOISE_METRICS):
                    row[m] = metrics.ratio_ci(vals(ind, m), vals((scene, v, n), m))

                def gain(key):
                    return [r["mse"] / r["mse_oidn_aux"] if r.get("mse_oidn_aux", 0) > 0 else float("nan")
                            for r in groups[key]]
                row["gain"] = metrics.ratio_ci(gain((scene, v, n)), gain(ind))
                others = {s: np.mean(vals((scene, s, n), "mse_oidn_aux")) for s in samplers
                          if s not in ours and (scene, s, n) in groups}
                if others:
                    best = min(others, key=others.get)
                    row["best_other"] = best
                    row["best_other_ratio"] = metrics.ratio_ci(vals((scene, best, n), "mse_oidn_aux"),
                                                               vals((scene, v, n), "mse_oidn_aux"))
                lo, hi = row["gain"][1:]
                row["verdict"] = "helps" if lo > 1 else "hurts" if hi < 1 else "no significant difference"
                lo, hi = row["mse_oidn_aux"][1:]
                row["after"] = "lower" if lo > 1 else "higher" if hi < 1 else "no significant difference"
                rows.append(row)
    return rows


def _no_denoiser(cfg) -> str:
    if cfg.get("extra", {}).get("denoise_off"):
        return "No denoiser measures in this run: they were switched off (`--no-denoise`)."
    return ("No denoiser measures in this run: pyoidn is not installed. To add the MSE after Intel Open Image "
            f"Denoise to every table, plot and CSV: {denoise.INSTALL_HINT}.")


def _geomean(xs) -> float:
    return math.exp(float(np.mean(np.log(xs)))) if xs else float("nan")


def _ci_text(r) -> str:
    return "n/a" if not math.isfinite(r[0]) else f"{r[0]:.2f} [{r[1]:.2f}, {r[2]:.2f}]"


def _denoiser_section(records, cfg, samplers) -> list[str]:
    head = ["\n## Does blue-noise error help the denoiser?\n"]
    if not denoised(records):
        return head + [_no_denoiser(cfg)]
    rows = denoiser_rows(records, cfg, samplers)
    if not rows:
        return head + ["Needs a `vcsampler` entry and `independent` in the run: not answered here."]
    out = head + [
        "Does the denoiser remove more of the dither-array sampler's (blue-noise) error than of white-noise "
        "error? Per scene, `vcsampler` entry and real sample count: the ratio of the mean MSE of `independent` "
        "over ours (above 1: ours is lower) before the denoiser and after Intel Open Image Denoise (colour "
        "alone; with the albedo + normal AOVs), and the ratio of the mean *denoiser gain* (a render's MSE "
        "before over its MSE after OIDN+aux), ours over independent's, each with its 95 % interval (delta "
        "method on the log ratio, Welch degrees of freedom; every seed is an independent render). **Helps**: "
        "the gain ratio's interval lies above 1 (the denoiser removes more of our error); **hurts**: below 1 "
        "(the denoiser narrows the gap, or reverses it). The last column: the best other sampler after "
        "OIDN+aux at that count, its MSE over ours.\n",
        "| scene | sampler | spp | indep / ours before | after OIDN | after OIDN+aux | gain ours / indep | "
        "blue noise helps the denoiser? | best other after OIDN+aux |",
        "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        other = f"{r['best_other']} {_ci_text(r['best_other_ratio'])}" if r.get("best_other") else "n/a"
        out.append(f"| {r['scene']} | {r['sampler']} | {r['spp']} | {_ci_text(r['mse'])} | "
                   f"{_ci_text(r['mse_oidn'])} | {_ci_text(r['mse_oidn_aux'])} | {_ci_text(r['gain'])} | "
                   f"**{r['verdict']}** | {other} |")
    out.append("")
    for scene in cfg["scenes"]:
        for v in dict.fromkeys(r["sampler"] for r in rows):
            rs = [r for r in rows if r["scene"] == scene and r["sampler"] == v]
            if not rs:
                continue
            said = "; ".join(f"{k} at {'/'.join(ns)} spp" for k, ns in _by(rs, "verdict").items())
            after = "; ".join(f"{k} at {'/'.join(ns)} spp" for k, ns in _by(rs, "after").items())
            ratios = [r["mse_oidn_aux"][0] for r in rs if math.isfinite(r["mse_oidn_aux"][0])]
            raw = [r["mse"][0] for r in rs if math.isfinite(r["mse"][0])]
            out.append(f"* `{scene}`, `{v}`: does blue-noise error help the denoiser? **{said}** (denoiser "
                       f"gain against `independent`'s). Its MSE after OIDN+aux against `independent`'s: {after} "
                       f"(independent / ours {_g(_geomean(ratios))}x on geometric mean over the counts, "
                       f"{_g(_geomean(raw))}x before the denoiser).")
    return out


def _by(rows, key) -> dict:
    """``{value: [spp, ...]}`` of ``rows`` grouped by ``row[key]`` (in order of first appearance)."""
    out: dict = {}
    for r in rows:
        out.setdefault(r[key], []).append(str(r["spp"]))
    return out


def _extra_sections(data) -> list[str]:
    """The sections of :mod:`.sections` (after the scenes, which the env-lighting section cites)."""
    extra = data.get("sections") or {}
    out = []
    if extra.get("envlights"):
        out.append("\n" + sections.envlights_markdown(extra["envlights"]))
    if extra.get("battery"):
        out.append("\n" + sections.battery_markdown(extra["battery"]))
    return out


def _timing_section(summary, samplers) -> list[str]:
    out = ["\n## Render time\n",
           "Median seconds per render (seeds >= 1; seed 0 pays the kernel compilation), over all scenes, "
           "by real sample count. Timings taken on a shared machine are indicative only.\n"]
    counts = sorted({k[2] for k in summary})
    out += ["| sampler | " + " | ".join(str(c) for c in counts) + " |", "|---|" + "---|" * len(counts)]
    for s in samplers:
        cells = []
        for c in counts:
            ts = [v["time_s"] for k, v in summary.items() if k[1] == s and k[2] == c]
            cells.append(_g(float(np.median(ts)), 2) if ts else "")
        out.append(f"| {s} | " + " | ".join(cells) + " |")
    out.append("\nTiling check: `tiling max` is the largest, over the periods 16/32/64/128 px smaller than the "
               "film, of the mean error power on that period's frequency lattice over the power off it "
               "(1 = no periodic component).\n")
    return out


def write_report(data: dict, out, progress: bool = False, checked: dict | None = None) -> Path:
    """Write ``report.md``, ``measurements.csv``, ``summary.csv`` and the PNGs into ``out``
    (``progress``: a progress bar over the scenes' plots; ``checked``: :func:`bias_results` of ``data``
    where the caller has it, computed otherwise).  ``report.md`` comes last, and an old one is
    removed first: a run killed while writing leaves no report that the CSVs beside it contradict."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = data["config"]
    records = data["records"]
    samplers = list(cfg["samplers"])
    summary = summarize(records)
    checked = bias_results(data) if checked is None else checked
    biased = frozenset(k for k, r in checked.items() if r is not None and r["biased"])
    # a report of an earlier run must not stand beside this run's CSVs if this one is killed half-way
    (out / "report.md").unlink(missing_ok=True)
    write_text(out / "measurements.csv", records_csv(records))
    write_text(out / "summary.csv", summary_csv(summary, checked))
    lines = [*_header(data, cfg, samplers, records),
             *_references_section(data, cfg, summary),
             *_verdict_section(cfg, summary, samplers),
             *_criteria_section(cfg, summary, samplers, biased),
             *_ranking_section(cfg, summary, samplers),
             *_bias_section(data, cfg, samplers, checked, summary),
             *_denoiser_section(records, cfg, samplers)]
    from tqdm import tqdm
    for scene in tqdm(cfg["scenes"], desc="report plots", unit="scene", disable=not progress, dynamic_ncols=True):
        lines += _scene_section(data, cfg, summary, samplers, scene, out)
    lines += [*_extra_sections(data), *_timing_section(summary, samplers)]
    return write_text(out / "report.md", "\n".join(lines) + "\n")
