"""Reproduce the paper's evidence: Table 1 and Figures 1-5, as PNGs plus a markdown report.

Entry point :func:`reproduce` (CLI ``vcsampler paper -o DIR [--quick]``, script ``eval/paper.py``).
Everything in the report is computed here except the paper's own Table 1 values, shown for
comparison (:data:`PAPER_TABLE1`).

* Table 1 -- relative radius ``rho`` (min nearest-neighbour distance / d_max) of best candidate (BC),
  void-and-cluster thresholding (VC, Eq. 5) and BC binned to the mask grid, at the paper's five
  counts (the same densities for other mask sizes), over ``instances`` instances: VC instance ``s``
  is the mask of seed ``s`` (the paper built ten masks from different initial patterns), BC
  instance ``s`` is :func:`vcsampler.best_candidate` with seed ``s`` (prefixes of one progressive
  run give all five counts).
* Figure 1 -- per count: a 196 x 196 crop of the dot pattern, RAPS and anisotropy, VC beside BC
  (BC spectra from the points binned to the grid, as in the paper, plus the exact continuous
  periodogram for the smaller counts).
* Figure 2 -- per sigma in 0.75 ... 24: filter cross-section, 4,096-point pattern, RAPS.
* Figure 3 -- a grey ramp thresholded at full scale, /32 and /64 (Eq. 6).
* Figures 4-5 -- Balzer's density on [-1, 1]^2 at the mask size, its sample set (Eq. 6) and a
  diagonal cross-section against the selected samples.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import analysis as A
from .mask import _atomic_write, cache_dir, cached_mask
from .pointsets import DEFAULT_CANDIDATES, adaptive_threshold, best_candidate, bin_points, threshold, white_noise

#: point counts of Table 1 / Figure 1 on the paper's 512 x 512 grid (0.5 %, ... 20 %; 1,035 ~ 0.4 %)
PAPER_COUNTS = (1035, 4096, 13108, 26215, 52429)
PAPER_SIZE = 512
#: the paper's Table 1 (relative radius), typed in from the paper for comparison only ("075" = 0.75)
PAPER_TABLE1 = {
    "BC": (0.72, 0.73, 0.74, 0.74, 0.75),
    "VC": (0.64, 0.65, 0.58, 0.42, 0.42),
    "binned BC": (0.68, 0.63, 0.58, 0.41, 0.41),
}
FIG2_SIGMAS = (0.75, 1.5, 3.0, 6.0, 12.0, 24.0)
#: version of the cached best-candidate point sets (bump when best_candidate's output changes)
BC_CACHE_VERSION = 2


@dataclass(frozen=True)
class PaperConfig:
    """What :func:`reproduce` computes.  ``PaperConfig.quick()`` is the ``--quick`` variant."""

    size: int = PAPER_SIZE                 # mask side (the paper: 512)
    instances: int = 10                    # Table 1 / Figure 1 instances (masks, BC runs)
    sigma: float = 1.5                     # filter of Table 1 / Figure 1
    initial_density: float = 0.1           # of the masks' initial pattern (the paper: 0.2)
    candidates: float = DEFAULT_CANDIDATES  # best-candidate factor m: ceil(m k) candidates
    sigmas: tuple = FIG2_SIGMAS            # Figure 2
    fig2_instances: int = 3                # masks per sigma averaged in Figure 2's RAPS
    crop: int | None = None                # side of the dot-pattern crops (196 at 512)
    exact_max_count: int = 13108           # exact continuous BC spectra up to this count (at 512^2)
    exact_instances: int = 4
    jobs: int = 1                          # processes generating best-candidate sets
    quick_mode: bool = False

    @classmethod
    def quick(cls, **kw) -> "PaperConfig":
        base = dict(instances=2, fig2_instances=1, exact_max_count=1035, exact_instances=1, quick_mode=True)
        base.update(kw)
        return cls(**base)

    def counts(self) -> tuple[int, ...]:
        """The paper's counts scaled to this mask size (same densities)."""
        if self.size == PAPER_SIZE:
            return PAPER_COUNTS
        scale = (self.size / PAPER_SIZE) ** 2
        return tuple(max(2, int(round(c * scale))) for c in PAPER_COUNTS)

    def check(self) -> "PaperConfig":
        if not isinstance(self.size, int) or self.size < 16:
            raise ValueError(f"size must be an integer >= 16, got {self.size!r}")
        if not isinstance(self.instances, int) or self.instances < 1:
            raise ValueError(f"instances must be an integer >= 1, got {self.instances!r}")
        if not isinstance(self.jobs, int) or self.jobs < 1:
            raise ValueError(f"jobs must be an integer >= 1, got {self.jobs!r}")
        if not isinstance(self.fig2_instances, int) or self.fig2_instances < 1:
            raise ValueError(f"fig2_instances must be an integer >= 1, got {self.fig2_instances!r}")
        if not 0 < self.initial_density < 0.5:
            raise ValueError(f"initial_density must be in (0, 0.5), got {self.initial_density!r}")
        if not (math.isfinite(self.candidates) and self.candidates >= 0):
            raise ValueError(f"candidates must be a finite number >= 0, got {self.candidates!r}")
        if self.crop is None:
            return replace(self, crop=max(8, int(round(196 * self.size / PAPER_SIZE))))
        if not 8 <= self.crop <= self.size:
            raise ValueError(f"crop must be in [8, size], got {self.crop!r}")
        return self


# --------------------------------------------------------------------------------------------------
# data

def cached_best_candidate(n: int, seed: int, candidates: float = DEFAULT_CANDIDATES) -> np.ndarray:
    """:func:`best_candidate` with an on-disk cache beside the masks (``cache_dir()/pointsets``).

    A longer cached run serves shorter requests (the sets are progressive)."""
    folder = cache_dir() / "pointsets"
    stem = f"bc{BC_CACHE_VERSION}_seed{seed}_m{float(candidates)!r}_n"
    if folder.is_dir():
        for path in sorted(folder.glob(stem + "*.npy")):
            try:
                have = int(path.stem[len(stem):])
            except ValueError:
                continue
            if have >= n:
                try:
                    pts = np.load(path, allow_pickle=False)
                except Exception:
                    continue
                if pts.ndim == 2 and pts.shape == (have, 2) and pts.dtype == np.float64:
                    return pts[:n].copy()
    pts = best_candidate(n, seed=seed, candidates=candidates)
    try:
        def write(tmp):
            with open(tmp, "wb") as f:
                np.save(f, pts)
        _atomic_write(folder / f"{stem}{n}.npy", write)
    except OSError:
        pass
    return pts


def balzer_density(size: int) -> np.ndarray:
    """``rho = exp(-20 x^2 - 20 y^2) + 0.2 sin^2(pi x) sin^2(pi y)`` sampled at pixel centres on
    [-1, 1]^2 (Section 6, from Balzer et al. 2009); row index = y."""
    t = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    y, x = np.meshgrid(t, t, indexing="ij")
    return np.exp(-20 * x * x - 20 * y * y) + 0.2 * np.sin(np.pi * x) ** 2 * np.sin(np.pi * y) ** 2


def _grid_min_distance2(points: np.ndarray, size: int) -> int:
    """Squared minimum toroidal distance, in pixels^2 (an integer), of points on the size grid."""
    from scipy.spatial import cKDTree
    cells = np.rint(points * size) % size
    d, _ = cKDTree(cells, boxsize=float(size)).query(cells, k=2)
    return int(round(d[:, 1].min() ** 2))


@dataclass
class Table1:
    counts: tuple
    size: int
    rho: dict = field(default_factory=dict)        # method -> (instances, counts) array, min-NN rho
    rho_mean: dict = field(default_factory=dict)   # method -> same, mean-NN rho
    grid_d2: dict = field(default_factory=dict)    # method -> (instances, counts) squared px distance


def table1(cfg: PaperConfig, masks, bcs) -> Table1:
    counts = cfg.counts()
    t = Table1(counts, cfg.size)
    for name in ("BC", "VC", "binned BC", "white noise"):
        t.rho[name] = np.zeros((cfg.instances, len(counts)))
        t.rho_mean[name] = np.zeros((cfg.instances, len(counts)))
    t.grid_d2 = {"VC": np.zeros((cfg.instances, len(counts)), int),
                 "binned BC": np.zeros((cfg.instances, len(counts)), int)}
    for s in range(cfg.instances):
        for j, c in enumerate(counts):
            sets = {"BC": bcs[s][:c], "VC": threshold(masks[s], c), "binned BC": bin_points(bcs[s][:c], cfg.size),
                    "white noise": white_noise(c, s)}
            for name, p in sets.items():
                t.rho[name][s, j] = A.relative_radius(p)
                t.rho_mean[name][s, j] = A.relative_radius(p, kind="mean")
                if name in t.grid_d2:
                    t.grid_d2[name][s, j] = _grid_min_distance2(p, cfg.size)
    return t


def _spectra(point_sets, size: int, grid: int | None):
    P = A.periodogram(point_sets, size, grid=grid)
    f, mean, var, count = A.radial_stats(P)
    with np.errstate(divide="ignore", invalid="ignore"):
        aniso = 10 * np.log10(var / mean ** 2)
    return f, mean, aniso, count


# --------------------------------------------------------------------------------------------------
# figures

def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: Path, dpi: int = 150) -> Path:
    _atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=dpi))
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


# --------------------------------------------------------------------------------------------------
# report

def _fmt(a) -> str:
    return f"{np.mean(a):.3f} ± {np.std(a, ddof=1) if len(a) > 1 else 0.0:.3f}"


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


def write_report(cfg, out: Path, t: Table1, fig_stats: dict, timings: dict, files: list[Path]) -> Path:
    counts = t.counts
    L = []
    L.append("# Reproduction of Table 1 and Figures 1-5\n")
    L.append(f"Command: `vcsampler paper -o {out}{' --quick' if cfg.quick_mode else ''}` "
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
    L.append("| white noise (reference) | " + " | ".join(_fmt(t.rho["white noise"][:, j]) for j in range(len(counts))) + " |")
    floor = [1.0 / cfg.size / A.max_spacing(c) for c in counts]
    L.append("| grid floor (1 px) | " + " | ".join(f"{v:.3f}" for v in floor) + " |")
    L.append("")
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
    L.append(f"- diagonal band (|row - col| <= 4, scale 1/4): {dg['band_samples']} samples; the selected fraction per bin "
             f"follows the band's mean of min(scale x rho, 1) with correlation {dg['correlation']:.3f} (largest deviation "
             f"{dg['max_abs_fraction_error']:.3f}).")
    L.append("")
    L.append("Eq. 6 maps cell (i, j) to ((i - 256) / 512, (j - 256) / 512), i.e. [-0.5, 0.5); the figures "
             "place the samples on the density's own domain [-1, 1]^2 instead.\n")
    L.append("## Timings\n")
    for k, v in timings.items():
        L.append(f"- {k}: {v:.1f} s")
    L.append("")
    L.append("Files: " + ", ".join(p.name for p in files) + "\n")
    text = "\n".join(L)
    path = out / "report.md"
    _atomic_write(path, lambda tmp: Path(tmp).write_text(text))
    return path


# --------------------------------------------------------------------------------------------------

def reproduce(out_dir, cfg: PaperConfig | None = None, *, quick: bool = False, log=print) -> dict:
    """Compute Table 1 and Figures 1-5 into ``out_dir`` (PNGs + ``report.md``); returns the numbers."""
    if cfg is None:
        cfg = PaperConfig.quick() if quick else PaperConfig()
    elif quick and not cfg.quick_mode:
        cfg = replace(cfg, **{k: v for k, v in PaperConfig.quick().__dict__.items()
                              if k in ("instances", "fig2_instances", "exact_max_count", "exact_instances", "quick_mode")})
    cfg = cfg.check()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    timings = {}
    t_all = time.perf_counter()
    counts = cfg.counts()

    t0 = time.perf_counter()
    masks = [cached_mask(cfg.size, cfg.sigma, s, cfg.initial_density) for s in range(cfg.instances)]
    timings["masks (sigma %.2g, %d)" % (cfg.sigma, cfg.instances)] = time.perf_counter() - t0
    log(f"masks: {timings[list(timings)[-1]]:.1f} s")

    t0 = time.perf_counter()
    if cfg.jobs > 1 and cfg.instances > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor
        with ProcessPoolExecutor(max_workers=min(cfg.jobs, cfg.instances),
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            bcs = list(pool.map(cached_best_candidate, [max(counts)] * cfg.instances, range(cfg.instances),
                                [cfg.candidates] * cfg.instances))
    else:
        bcs = [cached_best_candidate(max(counts), s, cfg.candidates) for s in range(cfg.instances)]
    timings[f"best candidate ({cfg.instances} x {max(counts)} points; generated on first use, then cached)"] = time.perf_counter() - t0
    log(f"best candidate: {timings[list(timings)[-1]]:.1f} s")

    t0 = time.perf_counter()
    t = table1(cfg, masks, bcs)
    timings["Table 1"] = time.perf_counter() - t0
    log(f"table 1: {timings['Table 1']:.1f} s")

    files = []
    fig_stats = {}
    t0 = time.perf_counter()
    p, fig_stats["figure1"] = figure1(cfg, masks, bcs, out, log)
    files.append(p)
    timings["Figure 1"] = time.perf_counter() - t0
    log(f"figure 1: {timings['Figure 1']:.1f} s")
    t0 = time.perf_counter()
    p, fig_stats["figure2"] = figure2(cfg, out, log)
    files.append(p)
    timings["Figure 2 (incl. masks)"] = time.perf_counter() - t0
    log(f"figure 2: {timings['Figure 2 (incl. masks)']:.1f} s")
    t0 = time.perf_counter()
    p, fig_stats["figure3"] = figure3(cfg, masks[0], out)
    files.append(p)
    ps, fig_stats["figures45"] = figures45(cfg, masks[0], out)
    files.extend(ps)
    timings["Figures 3-5"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - t_all
    report = write_report(cfg, out, t, fig_stats, timings, files)
    log(f"wrote {report} ({timings['total']:.1f} s)")
    return {"config": cfg, "table1": t, "figures": fig_stats, "timings": timings,
            "files": files + [report]}
