"""Bias check: does a sampler's mean over seeds miss the reference by more than both their noises allow?

A sampler whose samples are not jointly uniform over the sample space -- each coordinate uniform, but
two coordinates of one sample dependent -- still integrates separable integrands exactly in
expectation, and misses the others: its estimate is biased, and a low MSE over a few renders can
hide that (the bias is an error a lower variance does not show, and more samples do not remove).
Mitsuba 3.9.1's ``stratified`` shuffles the strata of dimension ``d`` with a Kensler permutation
(Kensler 2013, "Correlated Multi-Jittered Sampling") seeded with ``seed + d``, and at 4 spp the strata
of dimensions ``d`` and ``d + 2`` of one sample coincide 1.6 % as often as for independent ones; its
``ldsampler`` scrambles all dimensions of a pixel with one key, so two dimensions of a sample are
the same number about ``1 / spp`` of the time (``eval/joint_strata.py``; what this check finds on
scenes: docs/harness.md, "Bias check").

The test.  Every render of a cell -- one (scene, sampler entry, sample count) -- is an independent
draw of the sampler's estimator (each seed a new randomisation), and the reference ``R`` is the mean
of ``B`` independent batches.  For the signed luminance error ``e = Y(render) - Y(R)`` averaged over
each of ``GRID x GRID`` blocks of the image (:func:`block_means`) and over the whole image, the mean
over the ``K`` seeds has, over the renders and the reference's batches together, expectation ``bias``
and variance ``s^2 / K + v_R``, ``s^2`` the sample variance over the seeds and ``v_R`` that of the
reference's block mean over its batches divided by ``B`` (:func:`reference_blocks`).  Each of the
``GRID^2 + 1`` means gets Welch's t test (Welch-Satterthwaite degrees of freedom) of expectation 0;
the cell's p-value is the smallest of them times their number (Bonferroni, valid whatever the
blocks' dependence), and the cells of a run are corrected together by Holm's (1979) step-down method
(:func:`check_cells`): a cell is *biased* when its corrected p-value is below :data:`ALPHA`
(family-wise, over the whole report).  Blocks catch
a bias that changes sign over the image, the whole image one too small for any block.  (Mitsuba's own
samplers alias seeds ``k`` and ``k + spp`` -- docs/check.md -- so their renders are not quite
independent; docs/harness.md shows that the flags stand with seeds that do not alias.)

Floors on the variance.  Heavy-tailed error (rare paths of large contribution: caustics, small
bright lights) makes the t test liberal when none of the ``K`` renders drew the tail: their mean
misses its share and their spread is small, which reads as bias.  So the variance of a render's
block mean is taken as at least (:func:`floors`)

* the *reference's*, per sample: the variance of one batch's block mean (``B`` batches of ``m``
  samples, thousands in all, so the tail is drawn) times ``m / n`` at ``n`` spp -- what a render of
  ``n`` samples carries of that tail, which stratification does not remove;
* ``independent``'s at the count nearest ``n`` on the same scene (when the run has it), times its
  count over ``n``.

And the variance of each mean gets the float rounding of :func:`resolution` (``(m + n) 2^-24``
relative, at least :data:`RESOLUTION`), squared, as an error that more seeds do not shrink: a block
without noise (a background every sampler renders exactly) differs from the reference by the
single-precision sums of its samples only.

A floor makes the test conservative for a sampler whose variance is really lower; a bias is found
where it exceeds the noise of the floors.  A user's reference file has no batches: its error is taken
as zero (``v_R = 0``) and its floor is not there, so a poor reference makes every sampler look
biased -- the report says so.

Pure numpy / scipy; :mod:`.runner` stores each render's :func:`block_means`, :mod:`.report` prints
the check.
"""
from __future__ import annotations

import math

import numpy as np

from ..check.battery import holm
from . import metrics

#: blocks per side of the image for the block means
GRID = 8
#: family-wise level of the check over the cells of one report (after Holm's correction)
ALPHA = 0.01
#: fewest seeds a cell needs for a variance over its renders
MIN_SEEDS = 3
#: the sampler whose variance is a floor of every cell's (:func:`floors`)
FLOOR_SAMPLER = "independent"
#: the smallest relative standard error of a cell's mean error (:func:`resolution`)
RESOLUTION = 1e-4
#: the spacing of single-precision floats near 1 (relative)
FLOAT_EPS = 2.0 ** -24


def _edges(n: int, grid: int) -> np.ndarray:
    """Block boundaries along a side of ``n`` pixels: ``grid`` blocks whose sizes differ by one at most."""
    return np.linspace(0, n, grid + 1).round().astype(int)


def block_means(err, grid: int = GRID) -> np.ndarray:
    """``(grid, grid)`` means of the (H, W) image ``err`` over ``grid x grid`` blocks (sizes differing by
    one pixel at most where ``grid`` does not divide a side); ValueError for a side under ``grid``."""
    e = np.asarray(err, dtype=np.float64)
    if e.ndim != 2 or min(e.shape) < grid:
        raise ValueError(f"err must be an (H, W) image with sides >= {grid}, got shape {e.shape}")
    ys, xs = _edges(e.shape[0], grid), _edges(e.shape[1], grid)
    sums = np.add.reduceat(np.add.reduceat(e, ys[:-1], axis=0), xs[:-1], axis=1)
    return sums / np.outer(np.diff(ys), np.diff(xs))


def block_weights(shape, grid: int = GRID) -> np.ndarray:
    """``(grid, grid)`` pixel counts of the blocks of :func:`block_means` on an image of ``shape`` (H, W)."""
    return np.outer(np.diff(_edges(shape[0], grid)), np.diff(_edges(shape[1], grid))).astype(np.float64)


def _image_means(blocks, weights) -> np.ndarray:
    """The image means of (K, grid, grid) block means."""
    return (np.asarray(blocks, dtype=np.float64) * weights).sum(axis=(1, 2)) / weights.sum()


def render_variances(blocks, weights) -> dict:
    """Per-render sample variances over the seeds of ``blocks`` (K, grid, grid): of each block mean
    (``blocks``) and of the image mean (``whole``), weights :func:`block_weights`."""
    x = np.asarray(blocks, dtype=np.float64)
    return {"blocks": x.var(axis=0, ddof=1), "whole": float(_image_means(x, weights).var(ddof=1))}


def reference_blocks(reference, batches=None, batch_spp: int | None = None, grid: int = GRID) -> dict:
    """What the check needs of a reference: its luminance's block means, their pixel counts
    (``weights``, :func:`block_weights`) and its image mean, and, from its ``batches`` -- the ``B``
    independent (H, W, 3) renders of ``batch_spp`` samples it is the mean of, read one at a time; None
    for a user's file -- the variance of its block and image means (``var``, ``var_mean``: over the
    batches, divided by ``B``), their degrees of freedom ``B - 1`` and the per-render variances of one
    batch (``batch``: :func:`render_variances`, with ``spp``)."""
    y = metrics.luminance(reference)
    w = block_weights(y.shape, grid)
    out = {"blocks": block_means(y, grid), "weights": w, "mean": float(y.mean()), "var": None, "var_mean": 0.0,
           "dof": math.inf, "batch": None}
    if batches is None:
        return out
    if not isinstance(batch_spp, int) or batch_spp < 1:
        raise ValueError(f"batch_spp must be the batches' sample count (an integer >= 1), got {batch_spp!r}")
    bm = []
    for x in batches:
        yb = metrics.luminance(x)
        if yb.shape != y.shape:
            raise ValueError(f"batches must be renders of the reference's size {y.shape}, got {yb.shape}")
        bm.append(block_means(yb, grid))
    if len(bm) < 2:
        raise ValueError(f"batches must hold at least 2 renders (for a variance), got {len(bm)}")
    per = render_variances(np.stack(bm), w)
    out.update(var=per["blocks"] / len(bm), var_mean=per["whole"] / len(bm), dof=float(len(bm) - 1),
               batch={**per, "spp": batch_spp})
    return out


def resolution(ref: dict, spp: int) -> float:
    """The relative standard error below which no mean error of a cell at ``spp`` is read: Mitsuba's film
    sums a pixel's samples in single precision, so a pixel every sample of which has one value comes out
    off by up to ``samples * FLOAT_EPS`` relative (measured: 1.4e-5 on a constant background of 1024-sample
    batches), in the reference's batches and in the render alike; at least :data:`RESOLUTION`."""
    m = ref["batch"]["spp"] if ref["batch"] is not None else 0
    return max(RESOLUTION, (m + spp) * FLOAT_EPS)


def welch_p(mean, *terms):
    """Two-sided p-value of ``mean`` against 0 whose variance is the sum of the independent ``terms``,
    ``(variance, degrees of freedom)`` pairs (:func:`metrics.welch_dof`); arrays broadcast.  A mean of
    variance 0 has p 1 when it is 0, else 0."""
    from scipy import stats
    m = np.asarray(mean, dtype=np.float64)
    v = sum(np.asarray(var, dtype=np.float64) for var, _ in terms)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.abs(m) / np.sqrt(v)
        return np.where(v > 0, 2.0 * stats.t.sf(t, metrics.welch_dof(*terms)), np.where(m == 0, 1.0, 0.0))


def cell_test(blocks, ref: dict, floor: dict | None = None, spp: int = 1) -> dict | None:
    """The test of one cell at ``spp`` from the ``(K, grid, grid)`` block means of its renders' errors and
    its scene's :func:`reference_blocks` ``ref``.  None with fewer than :data:`MIN_SEEDS` renders or a
    value that is not finite.

    ``floor``: per-render variances (:func:`render_variances`) below which the cell's own are not
    taken (:func:`floors` in :func:`check_cells`), so that a cell whose seeds missed the rare large
    samples of a heavy-tailed error does not pass for biased.  The variance of each mean also gets the
    float rounding of :func:`resolution`, squared, as an error known exactly.

    Returns ``p`` (Bonferroni over the image mean and the blocks), ``rel_bias`` (the mean error of the
    image over the reference's mean luminance) with ``rel_bias_ci`` (the half-width of its 95 % Welch
    interval, from the cell's own variance), ``block`` (row, column of the block with the smallest p),
    its ``block_rel_bias`` (over the reference's mean there), ``bias_sq`` (the pixel mean of the
    squared bias of the block means, estimated without bias -- each squared mean less its noise, ``E m^2
    = b^2 + v`` -- and floored at 0: what the bias adds to the MSE, counting its variation between blocks
    but not inside them, which only adds), and ``seeds``."""
    from scipy import stats
    x = np.asarray(blocks, dtype=np.float64)
    k = x.shape[0]
    if k < MIN_SEEDS or not np.isfinite(x).all():
        return None
    w = ref["weights"]
    whole = _image_means(x, w)
    own_b, own_w = x.var(axis=0, ddof=1), float(whole.var(ddof=1))  # render_variances, the image means kept
    vb, vw = own_b, own_w
    if floor is not None:
        vb, vw = np.maximum(vb, floor["blocks"]), max(vw, floor["whole"])
    vr = ref["var"] if ref["var"] is not None else np.zeros(x.shape[1:])
    res = resolution(ref, spp)
    pb = welch_p(x.mean(axis=0), (vb / k, k - 1), (vr, ref["dof"]), ((res * ref["blocks"]) ** 2, math.inf))
    pg = float(welch_p(whole.mean(), (vw / k, k - 1), (ref["var_mean"], ref["dof"]),
                       ((res * ref["mean"]) ** 2, math.inf)))
    i = np.unravel_index(int(np.argmin(pb)), pb.shape)
    bias_sq = max(0.0, float(((x.mean(axis=0) ** 2 - own_b / k - vr) * w).sum() / w.sum()))
    va = own_w / k
    dof = float(metrics.welch_dof((va, k - 1), (ref["var_mean"], ref["dof"])))
    half = float(stats.t.ppf(0.975, dof)) * math.sqrt(va + ref["var_mean"])
    scale, bscale = ref["mean"], ref["blocks"][i]
    return {"p": min(1.0, (pb.size + 1) * min(float(pb.min()), pg)),
            "rel_bias": float(whole.mean()) / scale if scale != 0 else float("nan"),
            "rel_bias_ci": half / abs(scale) if scale != 0 else float("nan"), "block": (int(i[0]), int(i[1])),
            "block_rel_bias": float(x[:, i[0], i[1]].mean() / bscale) if bscale != 0 else float("nan"),
            "bias_sq": bias_sq, "seeds": int(k)}


def _scaled(var: dict, factor: float) -> dict:
    return {"blocks": var["blocks"] * factor, "whole": var["whole"] * factor}


def floors(ref: dict, n: int, independent=()) -> dict | None:
    """The variance floor of a cell at ``n`` spp on the scene of :func:`reference_blocks` ``ref`` (the
    module docstring): per-render variances (:func:`render_variances`), elementwise the larger of the
    reference's per batch times ``batch spp / n`` and of ``independent``'s at the count nearest ``n`` in
    log scale times ``count / n`` (``independent``: its ``(count, (K, grid, grid) block means)`` on the
    scene, those with :data:`MIN_SEEDS` seeds or more and finite values used); None without either."""
    parts = []
    if ref["batch"] is not None:
        parts.append(_scaled(ref["batch"], ref["batch"]["spp"] / n))
    mine = [(c, b) for c, b in independent if len(b) >= MIN_SEEDS and np.isfinite(b).all()]
    if mine:
        c, b = min(mine, key=lambda cb: (abs(math.log(cb[0] / n)), cb[0]))
        parts.append(_scaled(render_variances(b, ref["weights"]), c / n))
    if not parts:
        return None
    return {"blocks": np.maximum.reduce([p["blocks"] for p in parts]), "whole": max(p["whole"] for p in parts)}


def check_cells(cells: dict, refs: dict, alpha: float = ALPHA) -> dict:
    """``{cell: result}`` for ``cells`` ``{(scene, sampler, spp): (K, grid, grid) block means}`` and
    ``refs`` ``{scene: reference_blocks(...)}``: each :func:`cell_test`, with the variance floor of
    :func:`floors`, ``p_holm`` (Holm over every tested cell) and ``biased`` (``p_holm < alpha``);
    a cell with too few seeds or a value that is not finite maps to None."""
    independent: dict = {}
    for (scene, entry, n), b in cells.items():
        if entry == FLOOR_SAMPLER:
            independent.setdefault(scene, []).append((n, b))
    out = {(scene, e, n): cell_test(b, refs[scene], floors(refs[scene], n, independent.get(scene, ())), n)
           for (scene, e, n), b in cells.items()}
    tested = [k for k, r in out.items() if r is not None]
    for k, p in zip(tested, holm([out[k]["p"] for k in tested])):
        out[k]["p_holm"] = float(p)
        out[k]["biased"] = bool(p < alpha)
    return out
