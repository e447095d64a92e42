"""Figures 1-5 of the paper, as PNGs (matplotlib, written atomically).

* Figure 1 -- per count: a 196 x 196 crop of the dot pattern, RAPS and anisotropy, VC beside BC (BC
  spectra from the points binned to the grid, as in the paper, plus the exact continuous periodogram
  for the smaller counts).
* Figure 2 -- per sigma in 0.75 ... 24: filter cross-section, 4,096-point pattern, RAPS.
* Figure 3 -- a grey ramp thresholded at full scale, /32 and /64 (Eq. 6).
* Figures 4-5 -- Balzer's density on [-1, 1]^2 at the mask size, its sample set (Eq. 6) and a diagonal
  cross-section against the selected samples.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from ..io import save_figure
from ..masks import cached_mask
from ..points import adaptive_threshold, bin_points, threshold
from ..points import analysis as A
from .data import PAPER_SIZE, _spectra, balzer_density


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: Path, dpi: int = 150) -> Path:
    save_figure(fig, path, dpi=dpi)
    _plt().close(fig)
    return path


def _dots(ax, pts, size: int, crop: int, title: str = ""):
    """The points in [0, crop/size)^2 as black grid cells of the size grid (continuous points are
    shown in the cell that holds them), magnified: a crop x crop image."""
    cells = np.floor(np.asarray(pts) * size).astype(np.int64)
    sel = (cells[:, 0] < crop) & (cells[:, 1] < crop)
    img = np.ones((crop, crop))
    img[cells[sel, 1], cells[sel, 0]] = 0.0
    ax.imshow(img, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=8)


def figure1(cfg, masks, bcs, out: Path, log) -> tuple[Path, dict]:
    plt = _plt()
    counts = cfg.counts()
    rows = len(counts)
    fig, axes = plt.subplots(rows, 6, figsize=(16, 2.6 * rows))
    stats = {}
    K = cfg.instances
    for j, c in enumerate(counts):
        fu = A.frequency_unit(c)
        vc_sets = [threshold(m, c) for m in masks]
        bc_sets = [bc[:c] for bc in bcs]
        binned = [bin_points(p, cfg.size) for p in bc_sets]
        fv, pv, av, nv = _spectra(vc_sets, cfg.size, cfg.size)
        fb, pb, ab, nb = _spectra(binned, cfg.size, cfg.size)
        row = {"VC": (fv, pv, av), "BC (binned)": (fb, pb, ab)}
        exact = None
        if c <= cfg.exact_max_count * (cfg.size / PAPER_SIZE) ** 2:
            ke = min(cfg.exact_instances, K)
            esize = int(min(cfg.size, 2 * math.ceil(4 * fu) + 2))
            t0 = time.perf_counter()
            exact = _spectra(bc_sets[:ke], esize, None)
            log(f"  exact BC periodogram, {c} points x {ke} sets at {esize}^2: {time.perf_counter() - t0:.1f} s")
            row["BC (exact)"] = exact[:3]
        stats[c] = {name: {"effective_nyquist": A.effective_nyquist(v[0], v[1], c),
                           "oscillation": A.oscillation(v[0], v[1], c)} for name, v in row.items()}
        _dots(axes[j, 0], vc_sets[0], cfg.size, cfg.crop, f"VC, {c} points ({c / cfg.size ** 2:.1%})")
        _dots(axes[j, 3], bc_sets[0], cfg.size, cfg.crop, f"BC, {c} points")
        for col, (f, p, a, label) in ((1, (fv, pv, av, "VC")), (4, (fb, pb, ab, "BC binned"))):
            axes[j, col].plot(f / fu, p, lw=0.8, label=label)
            axes[j, col + 1].plot(f / fu, a, lw=0.8, label=label)
        if exact is not None:
            axes[j, 4].plot(exact[0] / fu, exact[1], lw=0.8, ls="--", color="C3", label=f"BC exact ({ke} sets)")
            axes[j, 5].plot(exact[0] / fu, exact[2], lw=0.8, ls="--", color="C3", label=f"BC exact ({ke} sets)")
        for col in (1, 4):
            ax = axes[j, col]
            ax.axhline(1.0, color="0.6", lw=0.5)
            ax.set_xlim(0, min(4.0, fv[-1] / fu))
            ax.set_ylim(0, 4)
            ax.set_title(f"RAPS, {K} instance{'s' * (K > 1)}", fontsize=8)
            ax.legend(fontsize=6, loc="upper right")
        for col in (2, 5):
            ax = axes[j, col]
            ax.axhline(-10 * math.log10(K), color="0.6", lw=0.5)
            ax.set_xlim(0, min(4.0, fv[-1] / fu))
            ax.set_ylim(-20, 10)
            ax.set_title("anisotropy (dB)", fontsize=8)
        if j == rows - 1:
            for col in (1, 2, 4, 5):
                axes[j, col].set_xlabel(r"frequency / ($\sqrt{n}/2$)", fontsize=8)
    fig.suptitle(f"Figure 1: void-and-cluster (sigma {cfg.sigma}, {cfg.size}x{cfg.size}) vs best candidate "
                 f"(m = {cfg.candidates:g})", fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "figure1.png"), stats


def figure2(cfg, out: Path, log) -> tuple[Path, dict]:
    plt = _plt()
    count = 4096 if cfg.size == PAPER_SIZE else max(2, int(round(4096 * (cfg.size / PAPER_SIZE) ** 2)))
    fu = A.frequency_unit(count)
    fig, axes = plt.subplots(len(cfg.sigmas), 3, figsize=(9, 2.6 * len(cfg.sigmas)))
    axes = np.atleast_2d(axes)
    stats = {}
    for i, sigma in enumerate(cfg.sigmas):
        t0 = time.perf_counter()
        masks = [cached_mask(cfg.size, sigma, s, cfg.initial_density) for s in range(cfg.fig2_instances)]
        log(f"  sigma {sigma}: {cfg.fig2_instances} mask(s) in {time.perf_counter() - t0:.1f} s")
        sets = [threshold(m, count) for m in masks]
        f, p, a, _ = _spectra(sets, cfg.size, cfg.size)
        stats[sigma] = {"rho": float(np.mean([A.relative_radius(s) for s in sets])),
                        "raps_peak_freq": float(f[np.argmax(p)] / fu),
                        "effective_nyquist": A.effective_nyquist(f, p, count)}
        r = np.linspace(0, 4 * max(cfg.sigmas), 400)
        axes[i, 0].plot(r, np.exp(-r ** 2 / (2 * sigma ** 2)), lw=1)
        axes[i, 0].set_title(f"filter exp(-r^2 / 2 sigma^2), sigma = {sigma}", fontsize=8)
        axes[i, 0].set_xlabel("r (pixels)", fontsize=7)
        _dots(axes[i, 1], sets[0], cfg.size, cfg.crop, f"{count} points, sigma {sigma}")
        axes[i, 2].plot(f / fu, p, lw=0.8)
        axes[i, 2].axhline(1.0, color="0.6", lw=0.5)
        axes[i, 2].set_xlim(0, f[-1] / fu)
        axes[i, 2].set_title(f"RAPS ({cfg.fig2_instances} mask{'s' * (cfg.fig2_instances > 1)})", fontsize=8)
        axes[i, 2].set_xlabel(r"frequency / ($\sqrt{n}/2$)", fontsize=7)
    fig.suptitle("Figure 2: varying the filter sigma", fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "figure2.png"), stats


def figure3(cfg, mask, out: Path) -> tuple[Path, dict]:
    plt = _plt()
    h, w = cfg.size // 4, cfg.size
    ramp = np.tile((np.arange(w) + 0.5) / w, (h, 1))
    scales = (1.0, 1 / 32, 1 / 64)
    fig, axes = plt.subplots(len(scales) + 1, 1, figsize=(10, 1.9 * (len(scales) + 1)))
    axes[0].imshow(ramp, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    axes[0].set_title("importance: grey ramp (white = 1)", fontsize=8)
    stats = {}
    for ax, scale in zip(axes[1:], scales):
        pts, cells = adaptive_threshold(ramp, mask, scale)
        img = np.ones((h, w))
        img[cells[:, 0], cells[:, 1]] = 0.0
        ax.imshow(img, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
        stats[scale] = {"count": int(len(cells)), "expected": float(np.minimum(scale * ramp, 1).sum())}
        ax.set_title(f"scale 1/{round(1 / scale)}: {len(cells)} samples "
                     f"(sum of scaled importance {stats[scale]['expected']:.0f})" if scale < 1 else
                     f"full scale: {len(cells)} samples", fontsize=8)
    for ax in axes:
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle("Figure 3: thresholding a grey ramp (Eq. 6)", fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "figure3.png"), stats


def figures45(cfg, mask, out: Path) -> tuple[list[Path], dict]:
    plt = _plt()
    n = cfg.size
    f = balzer_density(n)
    scales = (1.0, 1 / 16)
    fig, axes = plt.subplots(1, 1 + len(scales), figsize=(5 * (1 + len(scales)), 5))
    axes[0].imshow(f, cmap="gray", vmin=0, vmax=1, extent=(-1, 1, 1, -1))
    axes[0].set_title("importance rho (white = max)", fontsize=9)
    stats = {"max": float(f.max()), "sum": float(f.sum())}
    samples = {}
    for ax, scale in zip(axes[1:], scales):
        pts, cells = adaptive_threshold(f, mask, scale)
        samples[scale] = cells
        img = np.ones((n, n))
        img[cells[:, 0], cells[:, 1]] = 0.0  # black dot = selected cell
        ax.imshow(img, cmap="gray", vmin=0, vmax=1, interpolation="nearest", extent=(-1, 1, 1, -1))
        stats[scale] = {"count": int(len(cells)), "expected": float(np.minimum(scale * f, 1).sum())}
        ax.set_title(f"samples, scale {'1' if scale == 1 else '1/16'}: {len(cells)} "
                     f"(sum of scaled rho {stats[scale]['expected']:.0f})", fontsize=9)
    fig.suptitle("Figure 4: rho = exp(-20x^2-20y^2) + 0.2 sin^2(pi x) sin^2(pi y) on [-1,1]^2, "
                 f"{n}x{n}, thresholded with the {mask.shape[0]}^2 mask", fontsize=10)
    fig.tight_layout()
    p4 = _save(fig, out / "figure4.png")

    # Figure 5: the main diagonal x = y; samples (scale 1/4) in the band of cells |row - col| <= 4
    scale, half = 0.25, 4
    pts5, cells = adaptive_threshold(f, mask, scale)
    t = (np.arange(n) + 0.5) / n * 2 - 1
    diag = np.exp(-40 * t * t) + 0.2 * np.sin(np.pi * t) ** 4
    band = np.abs(cells[:, 0] - cells[:, 1]) <= half
    pos = ((cells[band, 0] + cells[band, 1]) / 2 + 0.5) / n * 2 - 1
    rr, cc = np.nonzero(np.abs(np.arange(n)[:, None] - np.arange(n)[None, :]) <= half)
    allpos = ((rr + cc) / 2 + 0.5) / n * 2 - 1
    nb = 64
    edges = np.linspace(-1, 1, nb + 1)
    hist, _ = np.histogram(pos, bins=edges)
    band_cells = np.histogram(allpos, bins=edges)[0]
    frac = hist / np.maximum(band_cells, 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    # the band's cells are off the diagonal by up to half * sqrt(2) / n: compare with the mean of
    # min(scale * rho, 1) over the band's cells in each bin
    fb = np.minimum(scale * f[rr, cc], 1.0)
    model = np.histogram(allpos, bins=edges, weights=fb)[0] / np.maximum(band_cells, 1)
    fig, axes = plt.subplots(2, 1, figsize=(10, 4.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    axes[0].plot(t, diag, lw=1, label="rho on the diagonal")
    axes[0].step(centres, frac / scale, where="mid", color="C3", lw=1,
                 label=f"selected fraction of the band / scale ({nb} bins)")
    axes[0].step(centres, model / scale, where="mid", color="0.5", lw=0.7, ls=":",
                 label="mean rho over the band's cells")
    axes[0].set_ylabel("rho")
    axes[0].legend(fontsize=8)
    axes[1].vlines(pos, 0, 1, lw=0.5, color="k")
    axes[1].set_yticks([])
    axes[1].set_xlabel("position along the diagonal (x = y)")
    axes[1].set_title(f"samples within {half} cells of the diagonal (scale 1/4): {int(band.sum())}", fontsize=8)
    fig.suptitle("Figure 5: diagonal cross-section of rho and the selected samples", fontsize=10)
    fig.tight_layout()
    p5 = _save(fig, out / "figure5.png")
    ok = band_cells > 0
    stats["diagonal"] = {"band_samples": int(band.sum()),
                         "max_abs_fraction_error": float(np.max(np.abs(frac[ok] - model[ok]))),
                         "correlation": float(np.corrcoef(frac[ok], model[ok])[0, 1])}
    return [p4, p5], stats
