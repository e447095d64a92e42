"""Why ``vcsampler`` misses its issue-5 targets at >= 4 spp: a numpy study of its mask rotation.

Run: ``python eval/harness_rotation_study.py`` (~1 min).  Three measurements on a 64x64 screen:

1. The effective rotation of a stratified base.  A 1D base ``k/n`` rotated by ``u`` (mod 1) is the
   same set as rotated by ``frac(n u) / n``; the screen image ``frac(n u)`` of a blue-noise mask ``u``
   loses its blue noise as ``n`` grows (low-frequency fraction and blur gain -> white values).
2. Two coordinates of a 2D dimension taken from two toroidal shifts of one scalar mask: a 2D
   integrand's error keeps only part of the blue-noise benefit of a 1D one.
3. Current rotation ``(base + u) mod 1`` of the (0,2)-net vs the proposed
   ``((stratum(base) XOR r) + u) / n`` -- a random digital shift of the strata (r hashed per
   pixel) with the mask value as the common offset *inside* the stratum.  The proposal keeps the
   net property (every point stays in its elementary interval), each sample stays uniform, and the
   in-stratum offset -- what a smooth integrand's error depends on -- is the mask itself at every n.
"""
import numpy as np

from vcsampler import cached_mask
from vcsampler.harness import metrics
from vcsampler.samplers import patterns

MASK = cached_mask(64)
U = MASK.thresholds()


def study_effective_rotation():
    print("1. frac(n u) of the mask: low-frequency fraction / blur gain (white: 0.196 / 1)")
    for n in (1, 2, 4, 16, 64):
        e = (n * U) % 1.0 - 0.5
        print(f"   n={n:3d}  {metrics.low_frequency_fraction(e):.3f} / {metrics.blur_gain(e, 1.0):.3f}")


def study_2d_pairs(rng):
    print("2. integrand of (u, v), v = u shifted by (17, 29): blur gain, mask vs white")
    v = np.roll(U, (17, 29), axis=(0, 1))
    w1, w2 = rng.random(U.shape), rng.random(U.shape)
    for name, f in {"1D u^2": lambda a, b: a ** 2, "1D step u<0.3": lambda a, b: (a < .3) * 1.0,
                    "2D u*v": lambda a, b: a * b, "2D step u+v<0.8": lambda a, b: (a + b < .8) * 1.0}.items():
        e, ew = f(U, v), f(w1, w2)
        print(f"   {name:16s} mask {metrics.blur_gain(e - e.mean(), 1.0):.3f}   white {metrics.blur_gain(ew - ew.mean(), 1.0):.3f}")


def study_proposal(rng, trials=16):
    print("3. per-pixel n-sample estimates on the screen: MSE / blurred MSE (sigma 1) / blur gain")
    fs = {"disc (step)": lambda x, y: ((x - .5) ** 2 + (y - .5) ** 2 < .35 ** 2) * 1.0,
          "half-plane (step)": lambda x, y: (x + y < 0.9) * 1.0,
          "smooth exp(-x-y)": lambda x, y: np.exp(-x - y)}
    g = (np.arange(4096) + 0.5) / 4096
    gx, gy = np.meshgrid(g, g)
    truth = {k: f(gx, gy).mean() for k, f in fs.items()}
    h, w = MASK.shape

    def mask_u(shift):
        r = np.roll(MASK.ranks.astype(np.float64), shift, axis=(0, 1))
        return ((r + rng.random(r.shape)) / r.size)[..., None]   # uniform, blue noise over the screen

    for n in (4, 16):
        base = patterns.sobol_02(n) / 2.0 ** 32          # (n, 2): multiples of 1/n (a (0,m,2)-net)
        strata = np.rint(base * n).astype(np.int64)
        acc = {k: {m: [] for m in ("current", "proposed", "digital shift (white)")} for k in fs}
        for _ in range(trials):
            ux, uy = mask_u(tuple(rng.integers(0, 64, 2))), mask_u(tuple(rng.integers(0, 64, 2)))
            r = rng.integers(0, n, size=(h, w, 2))
            pts = {"current": ((base[:, 0] + ux) % 1.0, (base[:, 1] + uy) % 1.0),
                   "proposed": (((strata[:, 0] ^ r[..., :1]) + ux) / n, ((strata[:, 1] ^ r[..., 1:]) + uy) / n),
                   "digital shift (white)": (((strata[:, 0] ^ r[..., :1]) + rng.random((h, w, 1))) / n,
                                             ((strata[:, 1] ^ r[..., 1:]) + rng.random((h, w, 1))) / n)}
            for k, f in fs.items():
                for m, (x, y) in pts.items():
                    acc[k][m].append(f(x, y).mean(axis=-1) - truth[k])
        for k in fs:
            cells = [f"{m}: {np.mean([metrics.mse(e) for e in es]):.3g} / "
                     f"{np.mean([metrics.blurred_mse(e, 1.0) for e in es]):.3g} / "
                     f"{np.mean([metrics.blur_gain(e, 1.0) for e in es]):.2f}" for m, es in acc[k].items()]
            print(f"   n={n:2d} {k:18s} " + " | ".join(cells))


if __name__ == "__main__":
    rng = np.random.default_rng(0)
    study_effective_rotation()
    study_2d_pairs(rng)
    study_proposal(rng)
