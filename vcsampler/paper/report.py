"""The reproduction's ``report.md`` (Table 1 against the paper, the figures and their statistics) and
``table1.csv`` (Table 1, one row per method and count)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..io import write_text
from ..points import analysis as A
from .data import PAPER_TABLE1, Table1

#: columns of ``table1.csv``
TABLE1_COLUMNS = ("method", "points", "instances", "rho_mean", "rho_sd", "rho_meannn_mean", "rho_meannn_sd",
                  "paper_rho")


def _fmt(a) -> str:
    return f"{np.mean(a):.3f} ± {_sd(a):.3f}"


def _sqrt_px(d2: int) -> str:
    r = math.isqrt(d2)
    return f"{r}" if r * r == d2 else f"√{d2}"


def _difference_sentences(t: Table1) -> list[str]:
    out = []
    for name in ("BC", "VC", "binned BC"):
        for j, c in enumerate(t.counts):
            paper = PAPER_TABLE1[name][j]
            got = float(np.mean(t.rho[name][:, j]))
            diff = got - paper
            dmax_px = A.max_spacing(c) * t.size
            s = f"- {name}, {c} points: measured {got:.3f} vs paper {paper:.2f} ({diff:+.3f}); "
            if name in t.grid_d2:
                d2 = t.grid_d2[name][:, j]
                vals, cnt = np.unique(d2, return_counts=True)
                common = vals[np.argmax(cnt)]
                s += (f"the closest pair is {_sqrt_px(int(common))} px apart in {cnt.max()} of {len(d2)} "
                      f"instances (d_max = {dmax_px:.2f} px, so rho = {math.sqrt(common) / dmax_px:.3f}); ")
                if abs(diff) <= 0.03:
                    s += "within 0.03 of the paper."
                else:
                    # which grid distance would give the paper's value?
                    target = paper * dmax_px
                    cand = sorted({a * a + b * b for a in range(12) for b in range(12) if a * a + b * b > 0},
                                  key=lambda v: abs(math.sqrt(v) - target))[0]
                    s += (f"the paper's value corresponds to a closest pair of {target:.2f} px, the nearest "
                          f"grid distance being {_sqrt_px(cand)} px: on a grid, rho takes only the values "
                          f"sqrt(a^2 + b^2) / d_max, so one pair one step closer or farther moves rho by "
                          f"a quantum of this size.")
            else:
                s += "within 0.03 of the paper." if abs(diff) <= 0.03 else \
                    "more than 0.03 from the paper (see the candidate rule in docs/pointsets.md)."
            out.append(s)
    return out


def _sd(a) -> float:
    return float(np.std(a, ddof=1)) if len(a) > 1 else 0.0


def write_table1_csv(out: Path, t: Table1) -> Path:
    """``out/table1.csv``: per method and point count, the mean and standard deviation of rho (min and
    mean nearest-neighbour versions) over the instances, and the paper's value (empty for the white-noise
    reference)."""
    import csv
    import io
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(TABLE1_COLUMNS)
    for name in ("BC", "VC", "binned BC", "white noise"):
        for j, c in enumerate(t.counts):
            rho, rho_mean = t.rho[name][:, j], t.rho_mean[name][:, j]
            paper = PAPER_TABLE1[name][j] if name in PAPER_TABLE1 else ""
            w.writerow([name, c, len(rho), f"{np.mean(rho):.6f}", f"{_sd(rho):.6f}", f"{np.mean(rho_mean):.6f}",
                        f"{_sd(rho_mean):.6f}", paper])
    return write_text(out / "table1.csv", buf.getvalue())


def write_report(cfg, out: Path, t: Table1, fig_stats: dict, timings: dict, files: list[Path],
                 command: str | None = None) -> Path:
    """``out/report.md``.  ``command``: the command line that ran the reproduction, recorded as is (the
    Python call and its configuration when ``None``)."""
    counts = t.counts
    L = []
    L.append("# Reproduction of Table 1 and Figures 1-5\n")
    ran = f"Command: `{command}`" if command else f"Run by `vcsampler.paper.reproduce` (Python), `{cfg!r}`"
    L.append(f"{ran} "
             f"(mask {cfg.size}x{cfg.size}, sigma {cfg.sigma}, initial density {cfg.initial_density}; "
             f"{cfg.instances} instances; best candidate with ceil({cfg.candidates:g} k) candidates for "
             f"the (k+1)-th point).  All numbers below are computed by `vcsampler.paper`, except the "
             f"paper's column values.\n")
    L.append("## Table 1: relative radius rho = d_min / d_max\n")
    L.append(f"Mean ± standard deviation over {cfg.instances} instances (VC: masks of seeds 0..{cfg.instances - 1}; "
             f"BC: best_candidate seeds 0..{cfg.instances - 1}; binned BC: the same BC sets snapped to the "
             f"{cfg.size} grid); paper's value in brackets.\n")
    L.append("| Method | " + " | ".join(f"{c:,}" for c in counts) + " |")
    L.append("|---|" + "---|" * len(counts))
    for name in ("BC", "VC", "binned BC"):
        cells = [f"{_fmt(t.rho[name][:, j])} [{PAPER_TABLE1[name][j]:.2f}]" for j in range(len(counts))]
        L.append(f"| {name} | " + " | ".join(cells) + " |")
    L.append("| white noise (reference) | "
             + " | ".join(_fmt(t.rho["white noise"][:, j]) for j in range(len(counts))) + " |")
    floor = [1.0 / cfg.size / A.max_spacing(c) for c in counts]
    L.append("| grid floor (1 px) | " + " | ".join(f"{v:.3f}" for v in floor) + " |")
    L.append("")
    L.append("The same numbers, and the mean nearest-neighbour version, are in `table1.csv`.\n")
    L.append("Mean nearest-neighbour version (PSA's second measure), mean ± sd:\n")
    L.append("| Method | " + " | ".join(f"{c:,}" for c in counts) + " |")
    L.append("|---|" + "---|" * len(counts))
    for name in ("BC", "VC", "binned BC"):
        L.append(f"| {name} | " + " | ".join(_fmt(t.rho_mean[name][:, j]) for j in range(len(counts))) + " |")
    L.append("")
    L.append("Differences from the paper:\n")
    L.extend(_difference_sentences(t))
    L.append("")
    L.append(f"The paper built its masks from a 20 % initial pattern; these use {cfg.initial_density:.0%} "
             "(`--initial-density` changes it).\n")
    L.append("## Figure 1: dot patterns, RAPS and anisotropy\n")
    L.append("![Figure 1](figure1.png)\n")
    L.append("Spectral statistics (PSA definitions; effective Nyquist in units of sqrt(n)/2, oscillation "
             "10 x rms(P - 1) above the first peak):\n")
    L.append("| points | set | effective Nyquist | oscillation |")
    L.append("|---|---|---|---|")
    for c, d in fig_stats["figure1"].items():
        for name, v in d.items():
            L.append(f"| {c:,} | {name} | {v['effective_nyquist']:.3f} | {v['oscillation']:.2f} |")
    L.append("")
    L.append("BC spectra are computed, as in the paper, from the points binned to the grid; for the "
             "smaller counts the exact periodogram of the continuous points (direct sum) is drawn dashed.\n")
    L.append("## Figure 2: varying sigma\n")
    L.append("![Figure 2](figure2.png)\n")
    L.append("| sigma | rho (4,096-point pattern) | RAPS peak (units of sqrt(n)/2) | effective Nyquist |")
    L.append("|---|---|---|---|")
    for sigma, v in fig_stats["figure2"].items():
        L.append(f"| {sigma} | {v['rho']:.3f} | {v['raps_peak_freq']:.2f} | {v['effective_nyquist']:.3f} |")
    L.append("")
    L.append("## Figure 3: grey ramp\n")
    L.append("![Figure 3](figure3.png)\n")
    for scale, v in fig_stats["figure3"].items():
        L.append(f"- scale {scale:g}: {v['count']} samples; sum of min(scale x importance, 1) = {v['expected']:.1f} "
                 f"(ratio {v['count'] / max(v['expected'], 1e-12):.4f})")
    L.append("")
    L.append("## Figures 4-5: Balzer's density\n")
    L.append("![Figure 4](figure4.png)\n")
    L.append("![Figure 5](figure5.png)\n")
    s45 = fig_stats["figures45"]
    for scale in (1.0, 1 / 16):
        v = s45[scale]
        L.append(f"- scale {scale:g}: {v['count']} samples; sum of min(scale x rho, 1) = {v['expected']:.1f} "
                 f"(ratio {v['count'] / v['expected']:.4f})")
    dg = s45["diagonal"]
    L.append(f"- diagonal band (|row - col| <= 4, scale 1/4): {dg['band_samples']} samples; the selected "
             f"fraction per bin follows the band's mean of min(scale x rho, 1) with correlation "
             f"{dg['correlation']:.3f} (largest deviation {dg['max_abs_fraction_error']:.3f}).")
    L.append("")
    L.append("Eq. 6 maps cell (i, j) to ((i - 256) / 512, (j - 256) / 512), i.e. [-0.5, 0.5); the figures "
             "place the samples on the density's own domain [-1, 1]^2 instead.\n")
    L.append("## Timings\n")
    for k, v in timings.items():
        L.append(f"- {k}: {v:.1f} s")
    L.append("")
    L.append("Files: " + ", ".join(p.name for p in files) + "\n")
    text = "\n".join(L)
    return write_text(out / "report.md", text)
