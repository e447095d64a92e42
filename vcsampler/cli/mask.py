"""``vcsampler mask``: generate a void-and-cluster rank mask, save it, optionally plot it."""
from __future__ import annotations

import time
from pathlib import Path

from . import add_output

HELP = "generate a void-and-cluster rank mask (.exr or .npy), optionally with a PNG of its dot profiles"
DESCRIPTION = (
    "Generate a void-and-cluster rank mask (Ulichney 1993) of the given size and filter sigma and write "
    "it as OpenEXR (one UINT channel 'rank', parameters in the header) or .npy (+ .json). With --plot, "
    "also write a PNG of the mask, its dot profiles at a few densities and their radially averaged "
    "power spectra.")

PLOT_DENSITIES = (0.01, 0.05, 0.10, 0.20, 0.50)


def add_arguments(p):
    p.add_argument("--size", type=int, nargs="+", default=[128], metavar="N",
                   help="mask size: N for N x N, or M N for M rows and N columns (each >= 2)")
    p.add_argument("--sigma", type=float, default=1.5, help="std. dev. of the Gaussian filter of Eq. 4 (> 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random initial pattern (>= 0)")
    p.add_argument("--initial-density", type=float, default=0.1,
                   help="density of the initial binary pattern, in (0, 0.5)")
    add_output(p, "output file, .exr or .npy", default="mask.exr")
    p.add_argument("--plot", nargs="?", const="", default=None, metavar="PNG",
                   help="also write a PNG (default: the output path with .png)")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def run(args) -> int:
    from ..io import check_output
    from ..masks import RankMask, normalize_shape, save_mask

    if len(args.size) not in (1, 2):
        raise ValueError(f"--size takes one or two integers, got {len(args.size)}")
    shape = normalize_shape(args.size[0] if len(args.size) == 1 else tuple(args.size))
    out = check_output(args.output, "-o/--output", (".exr", ".npy"))
    png = None if args.plot is None else Path(args.plot) if args.plot else out.with_suffix(".png")
    if png is not None:
        check_output(png, "--plot", (".png",))
    t0 = time.perf_counter()
    mask = RankMask.generate(shape, args.sigma, args.seed, args.initial_density,
                             progress=not args.no_progress and shape[0] * shape[1] >= 256 * 256)
    elapsed = time.perf_counter() - t0
    save_mask(mask, out)
    print(f"wrote {out} ({shape[0]}x{shape[1]}, sigma={args.sigma:g}, seed={args.seed}) in {elapsed:.2f} s")
    if png is not None:
        plot_mask(mask, png)
        print(f"wrote {png}")
    return 0


def profile_spectrum(profile):
    """Radially averaged power spectrum of a binary dot profile, in cycles per pixel.

    P(k) = |DFT(g - d)|^2 / (M N d (1 - d)) (1 for white noise at every k != 0), averaged over rings
    of width 1 / min(M, N) cycles/pixel; returns (ring centre frequencies, mean power).
    """
    import numpy as np
    g = np.asarray(profile, dtype=np.float64)
    m, n = g.shape
    d = g.mean()
    p = np.abs(np.fft.fft2(g - d)) ** 2 / (m * n * d * (1 - d))
    f = np.hypot(np.fft.fftfreq(m)[:, None], np.fft.fftfreq(n)[None, :])
    width = 1.0 / min(m, n)
    ring = np.rint(f / width).astype(np.int64)
    keep = (ring > 0) & (f <= 0.5)
    sums = np.bincount(ring[keep], weights=p[keep])
    counts = np.bincount(ring[keep])
    ok = counts > 0
    return np.flatnonzero(ok) * width, sums[ok] / counts[ok]


def plot_mask(mask, path) -> None:
    """PNG: the normalised mask, dot profiles at PLOT_DENSITIES (crop <= 128^2) and their spectra."""
    import matplotlib
    matplotlib.use("Agg")
    import math

    import matplotlib.pyplot as plt
    import numpy as np

    from ..io import save_figure

    k = len(PLOT_DENSITIES)
    fig, axes = plt.subplots(2, k + 1, figsize=(3.0 * (k + 1), 6.2))
    ax = axes[0, 0]
    ax.imshow(mask.thresholds(), cmap="gray", interpolation="nearest")
    ax.set_title(f"mask {mask.shape[0]}x{mask.shape[1]}, $\\sigma$={mask.sigma:g}")
    ax.axis("off")
    axes[1, 0].axis("off")
    m, n = mask.shape
    for i, d in enumerate(PLOT_DENSITIES):
        profile = mask.dot_profile(max(1, round(d * mask.size)))
        ax = axes[0, i + 1]
        ax.imshow(~profile[: min(m, 128), : min(n, 128)], cmap="gray", interpolation="nearest")
        ax.set_title(f"{100 * d:g} % dots")
        ax.axis("off")
        f, p = profile_spectrum(profile)
        ax = axes[1, i + 1]
        ax.plot(f, p, lw=0.8)
        ax.axhline(1.0, color="0.6", lw=0.6, ls="--")
        ax.axvline(math.sqrt(min(d, 1 - d)), color="C3", lw=0.6, ls=":")
        ax.set_xlabel("frequency (cycles/pixel)")
        ax.set_ylim(0, max(2.5, float(np.percentile(p, 99.5))))
        if i == 0:
            ax.set_ylabel("RAPS (white noise = 1)")
    fig.suptitle("void-and-cluster rank mask: dot profiles and radially averaged power spectra "
                 "(dotted: principal frequency $\\sqrt{d}$)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, Path(path), dpi=110)
    plt.close(fig)
