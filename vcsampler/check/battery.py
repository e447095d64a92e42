"""A statistical test battery for samplers (the numbers only; Mitsuba glue in :mod:`vcsampler.check.draw`).

The battery looks at raw sampler output, no rendering: an array ``samples[k, i, d]`` of the first ``D``
dimensions drawn for seed ``k`` (``K`` seeds) in wavefront lane ``i`` of a ``W x H`` film at ``S``
samples per pixel, laid out as Mitsuba's wavefront integrator does (lane ``i`` -> pixel ``i // S`` in
row-major order, sample ``i % S``).  :func:`run_battery` returns one :class:`TestResult` per
sub-test; :class:`BatteryReport` prints, tabulates and serialises them.

Statistical units.  Samples inside one seed are *not* independent (stratification makes them
negatively dependent inside a pixel, blue noise across pixels, a Sobol-like sampler everywhere), so no
test here treats lanes as independent draws.  Every p-value is computed from the spread *between
seeds*: for a statistic that is an average over lanes, its per-seed values ``m_1 .. m_K`` are
independent (different seeds are independent by the sampler's contract, checked by the ``seed-*``
families), so ``t = (mean(m) - expected) / (sd(m) / sqrt(K))`` follows Student's t with ``K - 1``
degrees of freedom whatever the dependence inside a seed.  Stratification then shows up as a small
between-seed spread (high power), never as a wrong null distribution.

Multiple testing and effect sizes.  All p-values of one run form one family, controlled with Holm's
step-down procedure at a family-wise ``alpha`` (default 0.001).  A sub-test FAILs only when it is
significant after Holm *and* its effect size exceeds a threshold of practical relevance, so a large run
(where any tiny deviation is significant) does not flag harmless deviations.  The effect sizes are
biases of a pixel estimate: when every lane is uniformly distributed (what an unbiased sampler must
give), the mean over lanes of an indicator function equals the measure of its region, so a pooled
deviation of that mean *is* the bias of the pixel estimator of that integrand.  Thresholds:

* ``EFFECT_MASS = 0.005``: largest tolerated bias for the integral of an indicator (half a percent of the
  unit mass; 2 % relative for a quadrant).  Used for 1D CDF deviations (Kolmogorov-Smirnov distance),
  for the quadrant test ``E[1(u_a < 1/2) 1(u_b < 1/2)] - 1/4``, and, through ``w / 2``, for the 4x4 table
  (Cohen's ``w`` bounds twice the total-variation distance, which is the largest bias over all unions of
  cells: ``sum |d_c| <= sqrt(16 sum d_c^2) = w``).
* ``EFFECT_RATIO = 1.1``: a per-pixel RMS L2-star discrepancy 10 % worse than independent points is
  clumping, a defect for any sampler (independent points sit at 1.00 +- 0.01 here).
* ``EFFECT_ALIGN = 1.02``: the lane groupings compared by the pixel-alignment test hold the same
  samples, so a sampler aligned with the integrator's pixels cannot gain by regrouping; a 2 % lower
  RMS diaphony at another lane offset flags a mapping error (one foreign sample among 16 of a
  jittered grid costs 4 %).
* ``EFFECT_SEED_R = 0.01``: averaging ``n`` renders whose seeds correlate by ``r`` inflates the variance
  by ``1 + (n - 1) r``; ``r = 0.01`` keeps that under 10 % up to ten renders.
  ``DUPLICATE_R = 0.5``: two seeds whose values correlate above this are (nearly) the same stream.

References: Warnock's formula for the L2-star discrepancy and its expectation ``(2^-d - 3^-d) / n`` for
independent uniform points (Niederreiter 1992, Random Number Generation and Quasi-Monte Carlo Methods);
Zinterhof 1976 (diaphony, ``E = 1/n`` for independent points); Holm 1979 (A simple sequentially
rejective multiple test procedure); Cohen 1988 (effect size ``w``).  The tests and their table:
``docs/check.md``.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
from collections.abc import Iterable, Sequence

import numpy as np

from ..points.analysis import diaphony_sq
from ..points.sobol import sobol_02
from ..validation import check_int

ALPHA = 0.001
EFFECT_MASS = 0.005
EFFECT_W = 2 * EFFECT_MASS
EFFECT_RATIO = 1.1
EFFECT_ALIGN = 1.02
EFFECT_SEED_R = 0.01
DUPLICATE_R = 0.5
EFFECT_NEIGHBOUR_R = 0.05
CDF_GRID = 64          # CDF tested at t = j / 64 for the seed-level uniformity p-value
TABLE_BINS = 4         # 4x4 contingency tables
REFERENCE_SETS = 512   # scrambled (0,2)-sequence sets averaged for the reference discrepancy
ALIGN_SEEDS = 64       # seeds used by the pixel-alignment test
STRAT_BUDGET = 1 << 27  # pair terms (n^2 per point set) the stratification test may evaluate

PASS, FAIL, INFO = "PASS", "FAIL", "INFO"

# family -> one-line description (also the order of the printed table)
FAMILIES = {
    "range": "every value finite and in [0, 1)",
    "uniformity": "per-dimension uniformity (KS distance of all draws, seed-level p)",
    "pair-quadrant": "E[1(u_a<1/2) 1(u_b<1/2)] = 1/4 for every pair of dimensions",
    "pair-table": "4x4 contingency table of (u_a, u_b) uniform for every pair (Cohen's w)",
    "stratification": "per-pixel L2-star discrepancy of each 2D draw vs independent and (0,2) points",
    "pixel-alignment": "lane grouping i // spp is the best-stratified grouping (no pixel offset)",
    "seed-correlation": "consecutive seeds uncorrelated (per dimension)",
    "seed-duplicates": "no two seeds give (nearly) the same values",
    "seed-aliasing": "seed k + spp at pixel p uncorrelated with seed k at pixel p + 1",
    "neighbours": "correlation between horizontal / vertical neighbour pixels at 1 spp",
    "replay": "the same seed gives the same bits",
    "clone": "clone() reproduces the sampler (fresh seed and mid-stream)",
    "recompile": "re-seeding does not compile a new kernel",
    "sample-count": "sample count used vs requested",
}


@dataclasses.dataclass
class TestResult:
    """One sub-test: ``family`` (a key of :data:`FAMILIES`), ``subject`` (e.g. ``"dims 0,2"``).

    ``statistic`` is the test's own number (named by ``stat_name``), ``effect`` the effect size compared
    with ``threshold`` (named by ``effect_name``), ``p`` the raw p-value and ``p_holm`` the Holm-adjusted
    one (``None`` for deterministic checks and information), ``status`` PASS / FAIL / INFO.
    """
    family: str
    subject: str
    status: str
    stat_name: str = ""
    statistic: float | None = None
    effect_name: str = ""
    effect: float | None = None
    threshold: float | None = None
    p: float | None = None
    p_holm: float | None = None
    note: str = ""
    details: dict = dataclasses.field(default_factory=dict)
    in_family: bool = True   # enters the Holm family (has a p-value that can fail the run)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        return _jsonable(d)


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else str(v)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


# --------------------------------------------------------------------------------------------------
# small statistics helpers
# --------------------------------------------------------------------------------------------------

def holm(pvalues: Sequence[float]) -> np.ndarray:
    """Holm (1979) step-down adjusted p-values: ``p_(i) * (m - i + 1)``, made monotone, capped at 1."""
    p = np.asarray(pvalues, dtype=np.float64)
    m = p.size
    if m == 0:
        return p
    order = np.argsort(p, kind="stable")
    adj = np.minimum(1.0, np.maximum.accumulate(p[order] * (m - np.arange(m))))
    out = np.empty(m)
    out[order] = adj
    return out


def seed_t_test(values: np.ndarray, expected: float | np.ndarray = 0.0, axis: int = 0,
                alternative: str = "two-sided", resolution: float = 0.0
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Student t-test of ``mean(values) == expected`` along ``axis`` (one value per seed).

    Returns ``(mean, t, p)``.  When the seeds agree exactly (zero spread) the p-value is 1 if the mean
    equals ``expected`` (to 1e-12) and 0 otherwise: a deterministic deviation is certainly real.
    ``resolution``: the quantum of a discrete per-seed statistic (``1/N`` for a proportion of ``N``
    lanes); the spread is floored at its rounding noise ``resolution / sqrt(12)``, so that a few seeds
    agreeing by chance on the same count are not mistaken for a deterministic deviation.
    ``alternative``: ``"two-sided"``, ``"greater"`` (mean > expected) or ``"less"``.
    """
    from scipy.special import stdtr  # Student t CDF (scipy.stats is slow to import)
    v = np.asarray(values, dtype=np.float64)
    k = v.shape[axis]
    mean = v.mean(axis=axis)
    diff = mean - expected
    if k < 2:
        nan = np.full_like(mean, np.nan)
        return mean, nan, np.ones_like(mean)
    sd = v.std(axis=axis, ddof=1)
    sd = np.where(sd > 1e-12 * (1.0 + np.abs(mean)), sd, 0.0)   # rounding noise of equal values is 0
    sd = np.maximum(sd, resolution / math.sqrt(12.0))
    se = sd / math.sqrt(k)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(se > 0, diff / np.where(se > 0, se, 1.0), np.where(np.abs(diff) > 1e-12,
                                                                        np.sign(diff) * np.inf, 0.0))
    if alternative == "two-sided":
        p = 2 * stdtr(k - 1, -np.abs(t))
    elif alternative == "greater":
        p = stdtr(k - 1, -t)
    elif alternative == "less":
        p = stdtr(k - 1, t)
    else:
        raise ValueError(f"alternative: {alternative!r} is not 'two-sided', 'greater' or 'less'")
    p = np.where(np.isnan(t), 1.0, p)
    return mean, t, np.minimum(1.0, p)


def ks_distance(x: np.ndarray) -> float:
    """Kolmogorov-Smirnov distance ``sup |F_n(t) - t|`` of the values ``x`` to the uniform law on [0, 1)."""
    s = np.sort(np.asarray(x, dtype=np.float64).ravel())
    n = s.size
    i = np.arange(1, n + 1)
    return float(max(np.max(i / n - s), np.max(s - (i - 1) / n)))


def l2_star_discrepancy_sq(points: np.ndarray, chunk: int = 1 << 22) -> np.ndarray:
    """Squared L2-star discrepancy of each point set, Warnock's formula.

    ``points``: ``(..., n, d)`` in [0, 1]; returns ``(...)`` (float64).  ``T^2 = 3^-d - 2^(1-d)/n sum_i
    prod_k (1 - x_ik^2) + 1/n^2 sum_ij prod_k (1 - max(x_ik, x_jk))``.  The pair sum is evaluated in
    float32 (its terms are in [0, 1]; the relative rounding of the sum, ~1e-7, is far below the
    discrepancies compared here), ``chunk`` bounds the number of pair terms held at once.
    """
    pts = np.asarray(points)
    lead = pts.shape[:-2]
    n, d = pts.shape[-2:]
    flat = pts.reshape(-1, n, d)
    out = np.empty(flat.shape[0])
    step = max(1, chunk // (n * n))
    for s in range(0, flat.shape[0], step):
        x = flat[s:s + step].astype(np.float64)
        term1 = np.prod(1.0 - x * x, axis=2).sum(axis=1)
        xf = x.astype(np.float32)
        prod = None
        for k in range(d):
            c = xf[:, :, k]
            f = 1.0 - np.maximum(c[:, :, None], c[:, None, :])
            prod = f if prod is None else prod * f
        pair = prod.sum(axis=(1, 2), dtype=np.float64)
        out[s:s + x.shape[0]] = 3.0 ** -d - 2.0 ** (1 - d) / n * term1 + pair / (n * n)
    return out.reshape(lead)


def _diaphony_sq(points: np.ndarray) -> np.ndarray:
    """:func:`vcsampler.points.analysis.diaphony_sq` in float32, as the battery evaluates it."""
    return diaphony_sq(points, dtype=np.float32)


def l2_star_iid_expectation(n: int, d: int = 2) -> float:
    """E[T^2] of ``n`` independent uniform points in ``[0,1]^d``: ``(2^-d - 3^-d) / n``."""
    return (2.0 ** -d - 3.0 ** -d) / n


@functools.lru_cache(maxsize=64)
def discrepancy_02_reference(n: int, sets: int = REFERENCE_SETS, seed: int = 12345) -> tuple[float, float]:
    """Mean squared L2-star discrepancy and diaphony of ``n`` points of a digitally shifted (0,2)-sequence.

    The first ``n`` points of the (0,2)-sequence (:func:`vcsampler.points.sobol.sobol_02`), XOR-ed with
    one random 32-bit shift per dimension
    (a digital shift keeps the (0,m,2)-net property, and is the randomisation of Mitsuba's
    ``ldsampler``), averaged over ``sets`` shifts drawn from a fixed ``seed`` (reproducible).
    """
    base = sobol_02(n)
    rng = np.random.default_rng(seed)
    shifts = rng.integers(0, 2 ** 32, size=(sets, 1, 2), dtype=np.uint64).astype(np.uint32)
    pts = (base[None] ^ shifts).astype(np.float64) / 2.0 ** 32
    return float(l2_star_discrepancy_sq(pts).mean()), float(_diaphony_sq(pts).mean())


def detection_power(delta: float, sd_seed: float, seeds: int, tests: int, alpha: float = ALPHA,
                    threshold: float = EFFECT_MASS) -> float:
    """Probability that a sub-test FAILs a deviation ``delta`` of a per-seed mean with spread ``sd_seed``.

    FAIL needs ``|t| > t_crit`` at the Bonferroni level ``alpha / tests`` (Holm's most stringent step,
    so this is a lower bound) and ``|estimate| > threshold``.  With ``SE = sd_seed / sqrt(seeds)``:
    ``P(t > t_crit) ~ 1 - F_t(t_crit - delta / SE)`` and ``P(estimate > threshold) = Phi((delta -
    threshold) / SE)``; the power is at least ``P1 + P2 - 1`` (returned, clipped to [0, 1]).
    """
    from scipy.special import ndtr, stdtr, stdtrit
    if seeds < 2 or sd_seed <= 0:
        raise ValueError(f"seeds, sd_seed: need seeds >= 2 and sd_seed > 0, got {seeds}, {sd_seed}")
    se = sd_seed / math.sqrt(seeds)
    df = seeds - 1
    t_crit = float(stdtrit(df, 1 - alpha / tests / 2))
    p1 = 1 - float(stdtr(df, t_crit - abs(delta) / se))
    p2 = float(ndtr((abs(delta) - threshold) / se))
    return max(0.0, min(1.0, p1 + p2 - 1))


# --------------------------------------------------------------------------------------------------
# the battery
# --------------------------------------------------------------------------------------------------

def pairs_of_pattern(pattern: Sequence[int]) -> list[tuple[int, int]]:
    """The dimension pairs ``(d, d + 1)`` that come from one ``next_2d`` call of a draw ``pattern``.

    ``pattern``: sizes of the successive calls, 1 (``next_1d``) or 2 (``next_2d``).
    """
    out, d = [], 0
    for size in pattern:
        if size not in (1, 2):
            raise ValueError(f"pattern: call sizes must be 1 (next_1d) or 2 (next_2d), got {size!r}")
        if size == 2:
            out.append((d, d + 1))
        d += size
    return out


def _validate(samples, width, height, spp):
    x = np.asarray(samples)
    if x.ndim != 3:
        raise ValueError(f"samples: expected an array of shape (seeds, width*height*spp, dims), got shape {x.shape}")
    for name, v in (("width", width), ("height", height), ("spp", spp)):
        check_int(v, name, 1)
    if x.shape[1] != width * height * spp:
        raise ValueError(f"samples: axis 1 has {x.shape[1]} lanes, expected width*height*spp = "
                         f"{width}*{height}*{spp} = {width * height * spp}")
    if x.shape[0] < 1 or x.shape[2] < 1:
        raise ValueError(f"samples: needs at least one seed and one dimension, got shape {x.shape}")
    return x


def run_battery(samples: np.ndarray, width: int, height: int, spp: int, *,
                pattern: Sequence[int] | None = None,
                neighbour_samples: np.ndarray | None = None,
                expect_neighbours: str | None = None,
                alpha: float = ALPHA,
                extra: Iterable[TestResult] = ()) -> list[TestResult]:
    """Run every statistical test on ``samples[k, i, d]`` (seed ``k``, lane ``i``, dimension ``d``).

    ``pattern``: sizes of the draw calls that produced the dimensions (1 = ``next_1d``, 2 = ``next_2d``);
    its 2D calls are the pairs tested for per-pixel stratification (default: ``(0,1), (2,3), ...``).
    ``neighbour_samples``: ``(K, width*height, D')`` values drawn at 1 spp for the neighbour test (by
    default the samples themselves when ``spp == 1``, else sample 0 of every pixel).
    ``expect_neighbours``: ``None`` (report only), ``"white"`` (fail on a correlation) or ``"blue"``
    (fail unless neighbours are anti-correlated).
    ``extra``: results of deterministic checks made elsewhere (contract tests); they are appended.
    Holm's procedure at ``alpha`` is applied over all sub-tests with a p-value.
    """
    x = _validate(samples, width, height, spp)
    if not (0 < alpha < 1):
        raise ValueError(f"alpha: must be in (0, 1), got {alpha!r}")
    if expect_neighbours not in (None, "white", "blue"):
        raise ValueError(f"expect_neighbours: must be None, 'white' or 'blue', got {expect_neighbours!r}")
    K, N, D = x.shape
    if pattern is not None:
        if sum(pattern) < D:
            raise ValueError(f"pattern: covers {sum(pattern)} dimensions, samples have {D}")
        pairs2d = [p for p in pairs_of_pattern(pattern) if p[1] < D]
    else:
        pairs2d = [(d, d + 1) for d in range(0, D - 1, 2)]

    results: list[TestResult] = []
    results += _range_test(x)
    finite = np.where(np.isfinite(x), x, 0.5)
    xs = np.clip(finite, 0.0, np.nextafter(np.float32(1), np.float32(0))).astype(np.float32)
    results += _uniformity_tests(xs)
    if D >= 2:
        results += _pair_tests(xs)
    if pairs2d and spp >= 2:
        results += _stratification_tests(xs, width, height, spp, pairs2d)
        results += _alignment_test(xs, width, height, spp, pairs2d[0])
    results += _seed_tests(xs)
    results += _seed_aliasing_tests(xs, spp)
    if neighbour_samples is None:
        nb = xs if spp == 1 else xs[:, ::spp, :]
        nb_note = "" if spp == 1 else f"sample 0 of each pixel at {spp} spp (no 1-spp draw given)"
    else:
        nb = np.asarray(neighbour_samples, dtype=np.float32)
        if nb.ndim != 3 or nb.shape[1] != width * height:
            raise ValueError(f"neighbour_samples: expected shape (seeds, width*height={width * height}, dims), "
                             f"got {nb.shape}")
        nb_note = ""
    if width >= 2 or height >= 2:
        results += _neighbour_tests(nb, width, height, expect_neighbours, nb_note)
    results += list(extra)
    return finalize(results, alpha)


def finalize(results: list[TestResult], alpha: float = ALPHA) -> list[TestResult]:
    """Holm-adjust the family's p-values and set each sub-test's PASS / FAIL status.

    A sub-test in the family FAILs when ``p_holm < alpha`` and its effect exceeds its threshold.
    Deterministic checks keep the status they were given.
    """
    fam = [r for r in results if r.in_family and r.p is not None]
    adj = holm([r.p for r in fam])
    for r, pa in zip(fam, adj):
        r.p_holm = float(pa)
        big = True if (r.effect is None or r.threshold is None) else r.effect > r.threshold
        r.status = FAIL if (pa < alpha and big) else (r.status if r.status == INFO else PASS)
    return results


def _range_test(x):
    bad = ~(np.isfinite(x) & (x >= 0) & (x < 1))
    n_bad = int(bad.sum())
    res = TestResult("range", "all dims", FAIL if n_bad else PASS, "values outside [0,1)", n_bad,
                     in_family=False, details={"count": int(x.size)})
    if n_bad:
        res.note = f"first bad value {x[bad].ravel()[0]!r}"
    return [res]


def _uniformity_tests(x):
    K, N, D = x.shape
    out = []
    bins = np.minimum((x * CDF_GRID).astype(np.int64), CDF_GRID - 1)            # (K, N, D)
    idx = (np.arange(K)[:, None, None] * D + np.arange(D)[None, None, :]) * CDF_GRID + bins
    hist = np.bincount(idx.ravel(), minlength=K * D * CDF_GRID).reshape(K, D, CDF_GRID) / N
    cdf = np.cumsum(hist, axis=2)[:, :, :-1]                                   # F_k(j/64), j = 1..63
    grid = np.arange(1, CDF_GRID) / CDF_GRID
    _, _, p_grid = seed_t_test(cdf, grid[None, :], axis=0, resolution=1.0 / N)  # (D, 63)
    for d in range(D):
        ks = ks_distance(x[:, :, d])
        p = min(1.0, float(p_grid[d].min()) * (CDF_GRID - 1))                 # Bonferroni over the grid
        out.append(TestResult("uniformity", f"dim {d}", PASS, "KS D", ks, "KS D", ks, EFFECT_MASS, p,
                              details={"worst_t": float(grid[np.argmin(p_grid[d])])}))
    return out


def pair_tables(x: np.ndarray, bins: int = TABLE_BINS, chunk: int = 16) -> np.ndarray:
    """Per-seed ``bins x bins`` contingency tables of every dimension pair: ``(K, D, D, bins, bins)`` counts.

    ``tables[k, a, b, i, j]`` = number of lanes of seed ``k`` with ``floor(bins u_a) = i`` and
    ``floor(bins u_b) = j`` (computed as a Gram matrix of one-hot codes).
    """
    K, N, D = x.shape
    code = np.minimum((x * bins).astype(np.int64), bins - 1)
    out = np.empty((K, D, D, bins, bins), dtype=np.float64)
    eye = np.eye(bins, dtype=np.float32)
    for s in range(0, K, chunk):
        onehot = eye[code[s:s + chunk]].reshape(-1, N, D * bins)           # (k, N, D*bins)
        g = np.matmul(onehot.transpose(0, 2, 1), onehot)                    # exact: counts < 2^24
        out[s:s + chunk] = g.reshape(-1, D, bins, D, bins).transpose(0, 1, 3, 2, 4)
    return out


def _pair_tests(x):
    K, N, D = x.shape
    tab = pair_tables(x) / N                                                   # proportions
    a_idx, b_idx = np.triu_indices(D, 1)
    t = tab[:, a_idx, b_idx]                                                   # (K, P, 4, 4)
    quad = t[:, :, :2, :2].sum(axis=(2, 3))                                    # (K, P)
    qmean, qz, qp = seed_t_test(quad, 0.25, axis=0, resolution=1.0 / N)
    qsd = quad.std(axis=0, ddof=1) if K > 1 else np.zeros(quad.shape[1])
    cells = t.reshape(K, -1, TABLE_BINS ** 2)
    cmean, _, cp = seed_t_test(cells, 1.0 / TABLE_BINS ** 2, axis=0, resolution=1.0 / N)  # (P, 16)
    var = cells.var(axis=0, ddof=1) if K > 1 else np.zeros_like(cmean)
    e = 1.0 / TABLE_BINS ** 2
    w2 = ((cmean - e) ** 2).sum(axis=1) / e
    w2_noise = (var / K).sum(axis=1) / e                                       # E[w^2] under no effect
    w = np.sqrt(np.maximum(0.0, w2 - w2_noise))
    n_total = K * N
    out = []
    for j, (a, b) in enumerate(zip(a_idx, b_idx)):
        subj = f"dims {a},{b}"
        out.append(TestResult("pair-quadrant", subj, PASS, "E", float(qmean[j]), "|E-1/4|",
                              abs(float(qmean[j]) - 0.25), EFFECT_MASS, float(qp[j]),
                              details={"z": float(qz[j]), "sd_seed": float(qsd[j]), "seeds": K}))
        chi2 = float(n_total * w2[j])
        out.append(TestResult("pair-table", subj, PASS, "chi2(iid)", chi2, "w", float(w[j]), EFFECT_W,
                              min(1.0, float(cp[j].min()) * TABLE_BINS ** 2),
                              details={"table": cmean[j].reshape(TABLE_BINS, TABLE_BINS)}))
    return out


def _pixel_sets(x, spp, a, b, offset=0, pixels=None):
    K, N, _ = x.shape
    P = N // spp if pixels is None else pixels
    sel = x[:, offset:offset + P * spp][:, :, [a, b]]
    return sel.reshape(K, P, spp, 2)


def _stratification_tests(x, width, height, spp, pairs2d):
    # cost: 2 measures x pairs x seeds x pixels x spp^2 pair terms; keep under STRAT_BUDGET seeds-wise
    P = x.shape[1] // spp
    k_max = max(16, STRAT_BUDGET // (2 * len(pairs2d) * P * spp * spp))
    x = x[:k_max]
    iid = l2_star_iid_expectation(spp)
    ref02, dia02 = discrepancy_02_reference(spp)
    out = []
    for a, b in pairs2d:
        sets = _pixel_sets(x, spp, a, b)
        disc2 = l2_star_discrepancy_sq(sets).mean(axis=1)                         # per seed (K,)
        f2 = float(_diaphony_sq(sets).mean())
        mean, _, p = seed_t_test(disc2, iid, alternative="greater")
        ratio = math.sqrt(max(float(mean), 0.0) / iid)
        r02 = math.sqrt(max(float(mean), 0.0) / ref02)
        dia = math.sqrt(max(f2, 0.0) * spp)                                    # ratio to iid (E = 1/n)
        kind = ("(0,2)-like" if r02 < 1.15 else "stratified" if ratio < 0.8 else
                "partly stratified" if ratio < 0.95 else "like independent" if ratio < EFFECT_RATIO else
                "clumped")
        out.append(TestResult("stratification", f"dims {a},{b}", PASS, "RMS L2* disc.",
                              math.sqrt(max(float(mean), 0.0)), "ratio to iid", ratio, EFFECT_RATIO,
                              float(p), note=f"{kind}; x{r02:.2f} of (0,2); diaphony x{dia:.2f} of iid",
                              details={"kind": kind, "ratio_to_02": r02, "iid_rms": math.sqrt(iid),
                                       "ref02_rms": math.sqrt(ref02), "diaphony_ratio_to_iid": dia,
                                       "diaphony_ratio_to_02": math.sqrt(max(f2, 0.0) / dia02),
                                       "seeds_used": int(x.shape[0])}))
    return out


def alignment_offsets(spp: int) -> list[int]:
    """Lane offsets tried by the pixel-alignment test: all of ``1 .. spp-1`` up to 16 spp, else the
    likely mapping errors ``1, 2, spp/4, spp/2, 3 spp/4, spp-2, spp-1``."""
    if spp <= 16:
        return list(range(1, spp))
    return sorted({o for o in (1, 2, spp // 4, spp // 2, 3 * spp // 4, spp - 2, spp - 1) if 0 < o < spp})


def _alignment_test(x, width, height, spp, pair):
    """Is the integrator's grouping (lanes ``[p*spp, (p+1)*spp)``) the best-stratified one?

    For each lane offset ``o`` of :func:`alignment_offsets` the mean per-pixel diaphony (shift invariant, so a
    Cranley-Patterson rotated set is not penalised) of the groups
    ``[o + p*spp, o + (p+1)*spp)`` is compared with offset 0 on the same number of groups, by a paired
    one-sided t-test over seeds (Bonferroni over the offsets).  A sampler that maps lanes to pixels one
    lane off shows its stratification at a non-zero offset.  At most ``ALIGN_SEEDS`` seeds are used
    (the cost grows as spp^2 per offset).
    """
    a, b = pair
    K, N, _ = x.shape
    P = N // spp - 1
    if P < 1:
        return []
    x = x[:ALIGN_SEEDS]
    offsets = alignment_offsets(spp)
    base = _diaphony_sq(_pixel_sets(x, spp, a, b, 0, P)).mean(axis=1)
    best_o, best_p, best_ratio = 0, 1.0, 1.0
    ps = []
    for o in offsets:
        shifted = _diaphony_sq(_pixel_sets(x, spp, a, b, o, P)).mean(axis=1)
        _, _, p = seed_t_test(base - shifted, 0.0, alternative="greater")
        ps.append(float(p))
        ratio = math.sqrt(max(float(base.mean()), 0.0) / max(float(shifted.mean()), 1e-300))
        if ratio > best_ratio:
            best_o, best_ratio = o, ratio
    best_p = min(1.0, min(ps) * len(offsets)) if ps else 1.0
    note = "offset 0 is best" if best_o == 0 else f"best is offset {best_o}"
    return [TestResult("pixel-alignment", f"dims {a},{b}", PASS, "best offset", best_o,
                       "diaphony ratio 0/best", best_ratio, EFFECT_ALIGN, best_p, note=note)]


def seed_correlations(x: np.ndarray) -> np.ndarray:
    """``r[k, l]``: correlation between seeds ``k`` and ``l`` over all their values, about 1/2.

    ``x``: ``(K, ...)``; ``r = sum (u_k - 1/2)(u_l - 1/2) / sqrt(sum (u_k - 1/2)^2 sum (u_l - 1/2)^2)``
    over every lane and dimension.
    """
    c = np.ascontiguousarray(np.asarray(x, dtype=np.float64).reshape(len(x), -1) - 0.5)
    g = c @ c.T
    nrm = np.sqrt(np.diag(g))
    with np.errstate(divide="ignore", invalid="ignore"):
        r = g / (nrm[:, None] * nrm[None, :])
    return np.nan_to_num(r, nan=1.0)


def consecutive_seed_correlations(x: np.ndarray) -> np.ndarray:
    """``r[j, d]``: correlation of dimension ``d`` between seeds ``2j`` and ``2j + 1`` (about 1/2)."""
    c = np.asarray(x, dtype=np.float64) - 0.5
    a, b = c[0:len(c) - 1:2], c[1::2][: (len(c)) // 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        r = (a * b).sum(axis=1) / np.sqrt((a * a).sum(axis=1) * (b * b).sum(axis=1))
    return np.nan_to_num(r, nan=1.0)


def _seed_tests(x):
    K, N, D = x.shape
    out = []
    if K < 2:
        return [TestResult("seed-correlation", "all dims", INFO, note="needs at least 2 seeds", in_family=False)]
    off = ~np.eye(K, dtype=bool)
    # duplicates: bit-identical seeds, or values correlated beyond DUPLICATE_R
    flat = np.ascontiguousarray(x.reshape(K, -1))
    digests = [hashlib.sha1(flat[k].tobytes()).hexdigest() for k in range(K)]
    same = K - len(set(digests))                       # seeds whose bits repeat an earlier seed's
    rall = seed_correlations(flat)                     # over all lanes and dimensions at once
    maxr = float(np.abs(rall[off]).max())
    k1, k2 = np.unravel_index(np.argmax(np.where(off, np.abs(rall), -1)), rall.shape)
    # 6 standard errors of a correlation of n independent pairs: never reached by noise
    thr = max(DUPLICATE_R, 6 / math.sqrt(flat.shape[1]))
    out.append(TestResult("seed-duplicates", "all seed pairs", FAIL if (same or maxr > thr) else PASS,
                          "repeated seeds", same, "max |r|", maxr, thr, in_family=False,
                          note=f"max at seeds {k1},{k2}"))
    # consecutive disjoint pairs (0,1), (2,3), ...: independent units for a t-test
    rc = consecutive_seed_correlations(x).T                                     # (D, K//2)
    if rc.shape[1] >= 2:
        mean, t, p = seed_t_test(rc, 0.0, axis=1)
        for d in range(D):
            out.append(TestResult("seed-correlation", f"dim {d}", PASS, "mean r(k,k+1)", float(mean[d]),
                                  "|mean r|", abs(float(mean[d])), EFFECT_SEED_R, float(p[d]),
                                  details={"t": float(t[d]), "pairs": int(rc.shape[1])}))
    else:
        out.append(TestResult("seed-correlation", "all dims", INFO, "mean r(0,1)", float(rc.mean()),
                              note="needs at least 4 seeds for a test", in_family=False))
    return out


def _seed_aliasing_tests(x, spp):
    """Seed ``k + spp`` at pixel ``p`` vs seed ``k`` at pixel ``p + 1`` (lanes shifted by ``spp``).

    Catches per-pixel seeds built as ``seed + first lane of the pixel`` (Mitsuba 3.9's
    ``compute_per_sequence_seed`` hashes ``sequence_index + seed``): the render with seed ``k + spp``
    then repeats, one pixel over, the sequences of seed ``k``.  Per dimension, the correlation (about
    1/2) over the shared lanes of disjoint seed pairs ``(k, k + spp)``, t-test over the pairs.
    """
    K, N, D = x.shape
    if N <= spp:
        return []
    ks = np.array([k for k in range(K - spp) if (k // spp) % 2 == 0], dtype=np.int64)
    if ks.size < 2:
        return [TestResult("seed-aliasing", "all dims", INFO, note=f"needs at least {spp + 2} seeds",
                           in_family=False)]
    a = x[ks + spp, : N - spp].astype(np.float64) - 0.5                       # (pairs, lanes, D)
    b = x[ks, spp:].astype(np.float64) - 0.5
    with np.errstate(divide="ignore", invalid="ignore"):
        r = (a * b).sum(axis=1) / np.sqrt((a * a).sum(axis=1) * (b * b).sum(axis=1))
    r = np.nan_to_num(r, nan=1.0)
    mean, t, p = seed_t_test(r, 0.0, axis=0)
    return [TestResult("seed-aliasing", f"dim {d}", PASS, "mean r", float(mean[d]), "|mean r|",
                       abs(float(mean[d])), EFFECT_SEED_R, float(p[d]),
                       details={"t": float(t[d]), "pairs": int(ks.size)}) for d in range(D)]


def neighbour_correlations(nb: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-seed correlation of each dimension between horizontal and vertical neighbour pixels.

    ``nb``: ``(K, width*height, D)`` values at 1 spp (row-major pixels).  Returns ``(r_h, r_v)`` of shape
    ``(K, D)``: ``12 * mean((u(x,y) - 1/2)(u(x+1,y) - 1/2))`` (and ``(x, y+1)``), i.e. the correlation
    with the uniform law's mean 1/2 and variance 1/12 (unbiased under independence; NaN without pairs).
    """
    K, P, D = nb.shape
    g = np.asarray(nb, dtype=np.float64).reshape(K, height, width, D) - 0.5
    with np.errstate(invalid="ignore"):
        rh = 12 * (g[:, :, :-1] * g[:, :, 1:]).mean(axis=(1, 2)) if width > 1 else np.full((K, D), np.nan)
        rv = 12 * (g[:, :-1] * g[:, 1:]).mean(axis=(1, 2)) if height > 1 else np.full((K, D), np.nan)
    return rh, rv


def _neighbour_tests(nb, width, height, expect, note):
    K, P, D = nb.shape
    rh, rv = neighbour_correlations(nb, width, height)
    out = []
    for d in range(D):
        both = np.nanmean(np.stack([rh[:, d], rv[:, d]]), axis=0)              # (K,)
        mean, t, p = seed_t_test(both, 0.0)
        mh, mv = float(np.nanmean(rh[:, d])), float(np.nanmean(rv[:, d]))
        sig = float(p) < ALPHA / max(1, D)
        kind = "white" if not sig else ("blue (anti-correlated)" if mean < 0 else "positively correlated")
        res = TestResult("neighbours", f"dim {d}", INFO, "r (h, v mean)", float(mean), "r", float(mean),
                         None, float(p), note=kind if not note else f"{kind}; {note}", in_family=False,
                         details={"r_h": mh, "r_v": mv, "t": float(t)})
        if expect == "white":
            res.in_family, res.threshold, res.effect = True, EFFECT_NEIGHBOUR_R, abs(float(mean))
            res.status = PASS
        elif expect == "blue":
            # blue noise expected: PASS only when the mean is significantly below -EFFECT_NEIGHBOUR_R
            # (one-sided t-test over seeds, Bonferroni over the dimensions); no Holm family needed
            _, _, p_blue = seed_t_test(both, -EFFECT_NEIGHBOUR_R, alternative="less")
            ok = float(p_blue) * D < ALPHA
            res.status = PASS if ok else FAIL
            res.effect, res.threshold = float(mean), -EFFECT_NEIGHBOUR_R
            res.details["p_below_threshold"] = float(p_blue)
        out.append(res)
    return out


# --------------------------------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------------------------------

def _fmt(v, digits=4):
    if v is None:
        return ""
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    v = float(v)
    if not math.isfinite(v):
        return str(v)
    if v != 0 and (abs(v) < 10 ** -(digits - 1) or abs(v) >= 10 ** 5):
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}f}".rstrip("0").rstrip(".") if "." in f"{v:.{digits}f}" else f"{v}"


@dataclasses.dataclass
class BatteryReport:
    """The battery's results for one sampler (``sampler``: its name), with the run's parameters."""
    sampler: str
    results: list[TestResult]
    params: dict = dataclasses.field(default_factory=dict)
    alpha: float = ALPHA
    timings: dict = dataclasses.field(default_factory=dict)

    @property
    def failed(self) -> list[TestResult]:
        return [r for r in self.results if r.status == FAIL]

    @property
    def passed(self) -> bool:
        return not self.failed

    @property
    def family_size(self) -> int:
        return sum(1 for r in self.results if r.in_family and r.p is not None)

    def summary(self) -> dict[str, TestResult | None]:
        """family -> its worst sub-test (a failing one with the largest effect, else the smallest p)."""
        out = {}
        for fam in FAMILIES:
            rs = [r for r in self.results if r.family == fam]
            if not rs:
                continue
            fails = [r for r in rs if r.status == FAIL]
            pool = fails or rs

            def key(r, failing=bool(fails)):
                pv = r.p_holm if r.p_holm is not None else (r.p if r.p is not None else 1.0)
                eff = abs(r.effect) if r.effect is not None else 0.0
                return (-eff, pv) if failing else (pv, -eff)
            out[fam] = (min(pool, key=key), len(fails), len(rs))
        return out

    def to_rows(self, all_subtests: bool = False) -> list[dict]:
        """Table rows (dicts): one per family (its worst sub-test) plus one per failing sub-test.

        With ``all_subtests`` every sub-test gets a row.
        """
        rows = []
        if all_subtests:
            for r in self.results:
                rows.append(self._row(r, r.family, 1 if r.status == FAIL else 0, 1))
            return rows
        for fam, (worst, nfail, n) in self.summary().items():
            rows.append(self._row(worst, fam, nfail, n))
            for r in [r for r in self.results if r.family == fam and r.status == FAIL and r is not worst][:8]:
                rows.append(self._row(r, "  " + fam, 1, 1))
        return rows

    def _row(self, r, fam, nfail, n):
        status = r.status if n == 1 else (f"FAIL {nfail}/{n}" if nfail else
                                          (INFO if r.status == INFO else f"PASS {n}"))
        return {"sampler": self.sampler, "test": fam, "subject": r.subject, "status": status,
                "statistic": f"{r.stat_name} = {_fmt(r.statistic)}" if r.stat_name else "",
                "effect": (f"{r.effect_name} = {_fmt(r.effect)}" + (f" (thr {_fmt(r.threshold)})"
                           if r.threshold is not None else "")) if r.effect_name else "",
                "p_holm": _fmt(r.p_holm, 3) if r.p_holm is not None else (_fmt(r.p, 3) + " (raw)"
                                                                          if r.p is not None else ""),
                "note": r.note}

    def header(self) -> str:
        p = self.params
        m = self.family_size
        bonf = self.alpha / m if m else float("nan")
        return (f"sampler {self.sampler}: {p.get('width', '?')}x{p.get('height', '?')} px, "
                f"{p.get('spp', '?')} spp, {p.get('dims', '?')} dims, {p.get('seeds', '?')} seeds; "
                f"family-wise alpha {self.alpha:g} over {m} tests (Holm; Bonferroni per-test "
                f"threshold {bonf:.2e}); FAIL = significant and effect above threshold")

    def to_markdown(self, all_subtests: bool = False) -> str:
        cols = ["test", "subject", "status", "statistic", "effect", "p_holm", "note"]
        lines = [f"**{self.header()}**", "", "| " + " | ".join(cols) + " |",
                 "|" + "|".join("---" for _ in cols) + "|"]
        for row in self.to_rows(all_subtests):
            lines.append("| " + " | ".join(str(row[c]).replace("|", "/") for c in cols) + " |")
        lines.append("")
        lines.append(f"verdict: {'PASS' if self.passed else 'FAIL'} ({len(self.failed)} failing sub-tests)")
        return "\n".join(lines)

    def format_table(self, all_subtests: bool = False) -> str:
        """Plain-text table for a terminal."""
        cols = ["test", "subject", "status", "statistic", "effect", "p_holm", "note"]
        rows = self.to_rows(all_subtests)
        width = {c: max(len(c), *(len(str(r[c])) for r in rows)) for c in cols}
        out = [self.header(), "  ".join(c.ljust(width[c]) for c in cols),
               "  ".join("-" * width[c] for c in cols)]
        out += ["  ".join(str(r[c]).ljust(width[c]) for c in cols).rstrip() for r in rows]
        out.append(f"verdict: {'PASS' if self.passed else 'FAIL'} ({len(self.failed)} failing sub-tests)"
                   + (f"; {', '.join(f'{k} {v:.2f} s' for k, v in self.timings.items())}" if self.timings else ""))
        return "\n".join(out)

    def to_dict(self) -> dict:
        return _jsonable({"sampler": self.sampler, "params": self.params, "alpha": self.alpha,
                          "family_size": self.family_size, "passed": self.passed,
                          "timings": self.timings, "results": [r.to_dict() for r in self.results]})

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1)

    @classmethod
    def from_dict(cls, d: dict) -> BatteryReport:
        """Rebuild a report from :meth:`to_dict` output (e.g. JSON written by ``vcsampler check --json``)."""
        fields = {f.name for f in dataclasses.fields(TestResult)}
        results = [TestResult(**{k: v for k, v in r.items() if k in fields}) for r in d["results"]]
        return cls(d["sampler"], results, d.get("params", {}), d.get("alpha", ALPHA), d.get("timings", {}))


def summary_markdown(reports: Sequence[BatteryReport]) -> str:
    """One markdown table with every sampler's results: a row per test family, a column per sampler.

    A cell reads ``PASS``/``FAIL n/m``/``INFO`` and the worst sub-test's effect (and subject when
    failing).
    """
    fams = [f for f in FAMILIES if any(f in rep.summary() for rep in reports)]
    head = ["test"] + [rep.sampler for rep in reports]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    sums = [rep.summary() for rep in reports]
    for fam in fams:
        cells = [fam]
        for s in sums:
            if fam not in s:
                cells.append("")
                continue
            worst, nfail, n = s[fam]
            status = f"FAIL {nfail}/{n}" if nfail else (INFO if worst.status == INFO else "PASS")
            val = worst.effect if worst.effect is not None else worst.statistic
            name = worst.effect_name or worst.stat_name
            txt = f"{status}: {name} {_fmt(val)}" if name else status
            if nfail or worst.status == INFO:
                txt += f" ({worst.subject})"
            cells.append(txt.replace("|", "/"))
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("| verdict | " + " | ".join("PASS" if r.passed else "FAIL" for r in reports) + " |")
    return "\n".join(lines)
