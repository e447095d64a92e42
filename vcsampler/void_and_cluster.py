"""Fast void-and-cluster ranking (Ulichney 1993), numba kernels.

The algorithm (paper Section 3.3; Ulichney 1993) ranks every cell of an ``M x N`` torus.  The
*energy* of a cell is the sum, over the minority cells other than itself, of the Gaussian filter of
Eq. 4, ``exp(-r^2 / (2 sigma^2))`` with toroidal (minimum-image) distance ``r``:

* phase 0 -- swap the tightest cluster (highest energy among the 1s) with the largest void (lowest
  energy among the 0s) until the 1 just removed is the void just found;
* phase 1 -- from that pattern (``n0`` ones) remove tightest clusters, ranking ``n0-1`` down to 0;
* phase 2 -- from it again add largest voids, ranking up to ``M N / 2``;
* phase 3 -- with the 0s the minority, rank the tightest cluster of 0s up to ``M N - 1``.

How the filter is evaluated (the two regimes)
---------------------------------------------
*Dense regime* (minority density above :data:`SPARSE_DENSITY`, 2.5 %): the energy of every cell is
kept in a float64 image and updated by scattering the filter over a disc of radius ``R`` around each
changed cell (see :func:`filter_radius`: the disc holds every neighbour that decides a choice at
that density plus a tail below ``1e-6`` of the filter at 1.5 spacings, and covers the whole torus on small masks, where
the result is exact).  On a torus ``energy-from-0s = const - energy-from-1s``, so phases 2 and 3 both
take the lowest-energy 0.  The extrema are found with a tournament tree over 8x8 tiles; a tile is
rescanned only when its extremal cell got worse, so one step costs ``O(R^2 + log)`` instead of
``O(M N)``.

*Sparse regime* (the lowest ranks, phase 1 below 2.5 %, and the highest, phase 3 above 97.5 %):
here the voids are wide, a truncated filter sees nothing and ties break arbitrarily (truncating at
3-4 sigma drops a 128^2 mask's 0.4 % profile from rho 0.66 to 0.36).  The energies of the minority
points are computed exactly -- every pair on the torus, self term excluded, float64 -- and kept
exact: once subtractions have cost an energy more than 20 bits since it was last summed (the
removed points dominated its sum), that point's energy is summed afresh, and when the largest energy falls below 1e-200 all energies are rescaled
by ``exp(d_min^2 / (2 sigma^2))`` (``d_min`` the closest remaining pair, which never shrinks as points
are removed), so even the last few points, hundreds of sigma apart, are ranked by their true energies.

Determinism and shift invariance
--------------------------------
Every energy is summed in an order that depends only on relative offsets (by filter offset in the
dense regime, by toroidal row then cyclic column from the point in the sparse one), and every later
change happens in the (shift-invariant) order of the algorithm's own choices, so the same input gives
the same bits and rolling the initial pattern rolls the ranks exactly.  Exact ties break by (energy,
energy at the start of the sparse phase, raster index); only the last comparison is not shift
invariant, and it is reached only in exactly symmetric configurations.
"""
from __future__ import annotations

import math

import numba
import numpy as np

#: minority density below which energies are exact sums over all pairs (the sparse regime)
SPARSE_DENSITY = 0.025
#: tile side of the tournament tree over the energy image
TILE = 8
#: relative size of the filter tail neglected in the dense regime
TAIL = 1e-6
#: in the removal phases, energies are summed afresh when the selected one fell by this factor
REFRESH = 1e-4

_INF = np.inf


def filter_radius(sigma: float, sparse_density: float = SPARSE_DENSITY, tail: float = TAIL) -> float:
    """Radius of the dense-regime filter disc.

    ``R^2 = (1.5 s)^2 + 2 sigma^2 ln(1/tail)``: ``s = 1/sqrt(sparse_density)`` is the mean spacing at
    the sparsest dense step, so the disc holds every point within 1.5 spacings of a candidate (the
    ones whose distances decide which void or cluster wins) and beyond that the filter is below
    ``tail`` times its value there.
    """
    s = 1.0 / math.sqrt(sparse_density)
    return math.sqrt((1.5 * s) ** 2 + 2.0 * sigma * sigma * math.log(1.0 / tail))


# ----------------------------------------------------------------------------------------------
# filter tables

@numba.njit(cache=True)
def _footprint(m, n, sigma, radius):
    """Residue offsets (ry, rx) != (0, 0) with minimum-image length <= radius, raster order, and weights."""
    r2max = radius * radius
    inv = 1.0 / (2.0 * sigma * sigma)
    cnt = 0
    for ry in range(m):
        sy = ry if ry <= m // 2 else ry - m
        for rx in range(n):
            sx = rx if rx <= n // 2 else rx - n
            d2 = sy * sy + sx * sx
            if d2 != 0 and d2 <= r2max:
                cnt += 1
    fy = np.empty(cnt, np.int64)
    fx = np.empty(cnt, np.int64)
    fk = np.empty(cnt, np.float64)
    i = 0
    for ry in range(m):
        sy = ry if ry <= m // 2 else ry - m
        for rx in range(n):
            sx = rx if rx <= n // 2 else rx - n
            d2 = sy * sy + sx * sx
            if d2 != 0 and d2 <= r2max:
                fy[i] = ry
                fx[i] = rx
                fk[i] = math.exp(-d2 * inv)
                i += 1
    return fy, fx, fk


@numba.njit(cache=True)
def _kernel_table(m, n, sigma, shift):
    """K[ry * n + rx] = exp(shift - d^2 / (2 sigma^2)) for every residue, capped at 1e300."""
    inv = 1.0 / (2.0 * sigma * sigma)
    k = np.empty(m * n, np.float64)
    for ry in range(m):
        sy = ry if ry <= m // 2 else ry - m
        for rx in range(n):
            sx = rx if rx <= n // 2 else rx - n
            e = shift - (sy * sy + sx * sx) * inv
            k[ry * n + rx] = math.exp(e) if e < 690.0 else 1e300
    return k


# ----------------------------------------------------------------------------------------------
# dense regime: energy image + tournament trees over tiles

@numba.njit(cache=True)
def _dense_energy(state, m, n, fy, fx, fk):
    """Energy image from the 1s, summed offset by offset (so each cell's sum order is shift invariant)."""
    e = np.zeros(m * n, np.float64)
    ones = np.nonzero(state)[0]
    py = ones // n
    px = ones % n
    for o in range(fk.shape[0]):
        ry, rx, k = fy[o], fx[o], fk[o]
        for j in range(ones.shape[0]):
            y = py[j] + ry
            if y >= m:
                y -= m
            x = px[j] + rx
            if x >= n:
                x -= n
            e[y * n + x] += k
    return e


# A "selector" finds the extremal cell among the cells of one state: the lowest energy among the 0s
# (voids; sgn = +1) or the highest among the 1s (clusters; sgn = -1), always as the minimum of the key
# (sgn * energy, cell index).  It keeps one key per 8x8 tile in a tournament tree.  A tile's key is
# exact when the tile is clean and a lower bound when it is dirty: a cell whose key *falls* updates its
# tile at once; a key that *rises* only marks the tile dirty when the tile's best cell is the one that
# rose.  The query rescans the tree's winner while it is dirty, so only tiles that could win are ever
# rescanned (lazy evaluation of Ulichney's global extremum search).

_EMPTY = 1 << 62


@numba.njit(cache=True, inline="always")
def _key_lt(va, ia, vb, ib):
    return va < vb or (va == vb and ia < ib)


@numba.njit(cache=True)
def _rescan(t, want, sgn, state, e, m, n, tiles_x):
    ty = t // tiles_x
    tx = t - ty * tiles_x
    y0 = ty * TILE
    x0 = tx * TILE
    y1 = min(m, y0 + TILE)
    x1 = min(n, x0 + TILE)
    bv = np.inf
    bi = _EMPTY
    for y in range(y0, y1):
        for x in range(x0, x1):
            c = y * n + x
            if state[c] == want:
                v = sgn * e[c]
                if _key_lt(v, c, bv, bi):
                    bv = v
                    bi = c
    return bv, bi


@numba.njit(cache=True)
def _fix_path(tree, kv, ki, t, leaves):
    i = (leaves + t) >> 1
    while i >= 1:
        a = tree[2 * i]
        b = tree[2 * i + 1]
        w = b if _key_lt(kv[b], ki[b], kv[a], ki[a]) else a
        if tree[i] == w and w != t:
            break  # the rest of the path already holds this winner with unchanged keys
        tree[i] = w
        i >>= 1


@numba.njit(cache=True)
def _selector(want, sgn, state, e, m, n, tiles_x, ntiles, leaves):
    kv = np.full(leaves, np.inf)
    ki = np.full(leaves, _EMPTY, np.int64)
    for t in range(ntiles):
        kv[t], ki[t] = _rescan(t, want, sgn, state, e, m, n, tiles_x)
    dirty = np.zeros(leaves, np.bool_)
    tree = np.zeros(2 * leaves, np.int64)
    for t in range(leaves):
        tree[leaves + t] = t
    for i in range(leaves - 1, 0, -1):
        a = tree[2 * i]
        b = tree[2 * i + 1]
        tree[i] = b if _key_lt(kv[b], ki[b], kv[a], ki[a]) else a
    return kv, ki, dirty, tree


@numba.njit(cache=True)
def _select(want, sgn, state, e, m, n, tiles_x, leaves, kv, ki, dirty, tree):
    while True:
        t = tree[1]
        if not dirty[t]:
            return ki[t]
        kv[t], ki[t] = _rescan(t, want, sgn, state, e, m, n, tiles_x)
        dirty[t] = False
        i = (leaves + t) >> 1
        while i >= 1:  # full path: the winner's key rose
            a = tree[2 * i]
            b = tree[2 * i + 1]
            tree[i] = b if _key_lt(kv[b], ki[b], kv[a], ki[a]) else a
            i >>= 1


@numba.njit(cache=True, inline="always")
def _offer(c, t, v, kv, ki, tree, leaves):
    """Cell c (now a member, key v) may beat its tile's key: update the tile if so."""
    if _key_lt(v, c, kv[t], ki[t]):
        kv[t] = v
        ki[t] = c
        _fix_path(tree, kv, ki, t, leaves)


@numba.njit(cache=True)
def _toggle(p, add, state, e, m, n, fy, fx, fk, tile_of, leaves,
            use0, kv0, ki0, d0, tr0, use1, kv1, ki1, d1, tr1):
    """Set cell p to 1 (add) or 0, scatter the filter around it and keep the selectors valid.

    Selector 0 (voids) keys are +energy over the 0s, selector 1 (clusters) keys are -energy over the 1s.
    """
    tp = tile_of[p]
    if add:
        state[p] = 1
        if use0 and ki0[tp] == p:
            d0[tp] = True
        if use1:
            _offer(p, tp, -e[p], kv1, ki1, tr1, leaves)
        sign = 1.0
    else:
        state[p] = 0
        if use1 and ki1[tp] == p:
            d1[tp] = True
        if use0:
            _offer(p, tp, e[p], kv0, ki0, tr0, leaves)
        sign = -1.0
    py = p // n
    px = p - py * n
    for o in range(fk.shape[0]):
        y = py + fy[o]
        if y >= m:
            y -= m
        x = px + fx[o]
        if x >= n:
            x -= n
        c = y * n + x
        e[c] += sign * fk[o]
        t = tile_of[c]
        if add:  # energies rise: void keys rise (lazy), cluster keys fall (eager)
            if use0 and ki0[t] == c:
                d0[t] = True
            if use1 and state[c] == 1:
                _offer(c, t, -e[c], kv1, ki1, tr1, leaves)
        else:  # energies fall: cluster keys rise (lazy), void keys fall (eager)
            if use1 and ki1[t] == c:
                d1[t] = True
            if use0 and state[c] == 0:
                _offer(c, t, e[c], kv0, ki0, tr0, leaves)


@numba.njit(cache=True)
def _phase0(state, e, m, n, fy, fx, fk, tile_of, tiles_x, ntiles, leaves, max_swaps):
    """Swap tightest cluster and largest void until they coincide; returns the number of swaps."""
    kv0, ki0, d0, tr0 = _selector(0, 1.0, state, e, m, n, tiles_x, ntiles, leaves)
    kv1, ki1, d1, tr1 = _selector(1, -1.0, state, e, m, n, tiles_x, ntiles, leaves)
    swaps = 0
    while swaps < max_swaps:
        c = _select(1, -1.0, state, e, m, n, tiles_x, leaves, kv1, ki1, d1, tr1)
        _toggle(c, False, state, e, m, n, fy, fx, fk, tile_of, leaves,
                True, kv0, ki0, d0, tr0, True, kv1, ki1, d1, tr1)
        v = _select(0, 1.0, state, e, m, n, tiles_x, leaves, kv0, ki0, d0, tr0)
        _toggle(v, True, state, e, m, n, fy, fx, fk, tile_of, leaves,
                True, kv0, ki0, d0, tr0, True, kv1, ki1, d1, tr1)
        if v == c:
            break
        swaps += 1
    return swaps


@numba.njit(cache=True, nogil=True)
def _dense_remove(state, e, m, n, fy, fx, fk, tile_of, tiles_x, ntiles, leaves, ranks, rank, rank_step,
                  stop_count):
    """Remove tightest clusters of the 1s of ``state`` until ``stop_count`` remain.

    Phase 1 (ranks ``rank, rank - 1, ...``) and, run on the complement pattern, the dense part of
    phase 3 (ranks upward).  Energies only fall here, by orders of magnitude for narrow filters, and a
    value left after many subtractions keeps the absolute error of the large values it came from; so
    whenever the selected energy has fallen below :data:`REFRESH` times its value at the last refresh,
    the energy image is summed afresh.
    """
    kv1, ki1, d1, tr1 = _selector(1, -1.0, state, e, m, n, tiles_x, ntiles, leaves)
    kv0 = np.zeros(1)
    ki0 = np.zeros(1, np.int64)
    d0 = np.zeros(1, np.bool_)
    count = int(state.sum())
    ref = -1.0
    while count > stop_count:
        c = _select(1, -1.0, state, e, m, n, tiles_x, leaves, kv1, ki1, d1, tr1)
        if e[c] < REFRESH * ref:
            e[:] = _dense_energy(state, m, n, fy, fx, fk)
            kv1, ki1, d1, tr1 = _selector(1, -1.0, state, e, m, n, tiles_x, ntiles, leaves)
            c = _select(1, -1.0, state, e, m, n, tiles_x, leaves, kv1, ki1, d1, tr1)
            ref = e[c]
        elif ref < 0:
            ref = e[c]
        ranks[c] = rank
        rank += rank_step
        _toggle(c, False, state, e, m, n, fy, fx, fk, tile_of, leaves,
                False, kv0, ki0, d0, ki0, True, kv1, ki1, d1, tr1)
        count -= 1
    return rank


@numba.njit(cache=True, nogil=True)
def _dense_add(state, e, m, n, fy, fx, fk, tile_of, tiles_x, leaves, kv0, ki0, d0, tr0, ranks, rank,
               stop_rank):
    """Phases 2 and 3, dense part: rank the lowest-energy 0 and set it, until ``rank == stop_rank``."""
    kv1 = np.zeros(1)
    ki1 = np.zeros(1, np.int64)
    d1 = np.zeros(1, np.bool_)
    while rank < stop_rank:
        v = _select(0, 1.0, state, e, m, n, tiles_x, leaves, kv0, ki0, d0, tr0)
        ranks[v] = rank
        rank += 1
        _toggle(v, True, state, e, m, n, fy, fx, fk, tile_of, leaves,
                True, kv0, ki0, d0, tr0, False, kv1, ki1, d1, ki1)
    return rank


# ----------------------------------------------------------------------------------------------
# sparse regime: exact energies among the minority points

@numba.njit(cache=True)
def _point_energy(i, ys, xs, alive, row_start, ktab, m, n):
    """Exact energy of point i from the other live points, summed row by row outward (shift invariant)."""
    yi = ys[i]
    xi = xs[i]
    s = 0.0
    for dr in range(m):
        row = yi + dr
        if row >= m:
            row -= m
        a = row_start[row]
        b = row_start[row + 1]
        cnt = b - a
        if cnt == 0:
            continue
        # first point of the row with x >= xi (binary search), then cyclically
        lo = a
        hi = b
        while lo < hi:
            mid = (lo + hi) >> 1
            if xs[mid] < xi:
                lo = mid + 1
            else:
                hi = mid
        j = lo
        base = dr * n
        for _ in range(cnt):
            if j >= b:
                j -= cnt
            if alive[j] and j != i:
                dx = xs[j] - xi
                if dx < 0:
                    dx += n
                s += ktab[base + dx]
            j += 1
    return s


@numba.njit(cache=True)
def _min_sq_distance(ys, xs, alive, m, n):
    best = 1 << 62
    cnt = ys.shape[0]
    for i in range(cnt):
        if not alive[i]:
            continue
        for j in range(i + 1, cnt):
            if not alive[j]:
                continue
            dy = abs(ys[j] - ys[i])
            dy = min(dy, m - dy)
            dx = abs(xs[j] - xs[i])
            dx = min(dx, n - dx)
            d2 = dy * dy + dx * dx
            if d2 < best:
                best = d2
    return best


@numba.njit(cache=True, inline="always")
def _better_sparse(e, e0, cells, a, b):
    if b < 0:
        return True
    if e[a] != e[b]:
        return e[a] > e[b]
    if e0[a] != e0[b]:
        return e0[a] > e0[b]
    return cells[a] < cells[b]


@numba.njit(cache=True, nogil=True)
def _sparse_rank(cells, m, n, sigma, ranks, rank_start, rank_step):
    """Rank the points ``cells`` (sorted raster indices) by repeatedly taking the tightest cluster.

    The k-th point taken gets rank ``rank_start + k * rank_step``.  Energies are exact (see module
    docstring): fresh sums after catastrophic cancellation, rescaling before underflow.
    """
    cnt = cells.shape[0]
    if cnt == 0:
        return
    ys = cells // n
    xs = cells % n
    row_start = np.zeros(m + 1, np.int64)
    for i in range(cnt):
        row_start[ys[i] + 1] += 1
    for r in range(m):
        row_start[r + 1] += row_start[r]
    alive = np.ones(cnt, np.bool_)
    inv = 1.0 / (2.0 * sigma * sigma)
    shift = 0.0
    ktab = _kernel_table(m, n, sigma, shift)
    e = np.empty(cnt, np.float64)
    for i in range(cnt):
        e[i] = _point_energy(i, ys, xs, alive, row_start, ktab, m, n)
    e0 = e.copy()
    fresh = e.copy()  # each energy's value when last summed afresh: the scale of its rounding error
    best = -1
    for i in range(cnt):
        if _better_sparse(e, e0, cells, i, best):
            best = i
    recompute = np.empty(cnt, np.int64)
    lost = 2.0 ** -20
    for step in range(cnt):
        if cnt - step >= 2 and e[best] < 1e-200:
            # rescale so the closest remaining pair has filter value 1 (nothing is closer)
            shift = _min_sq_distance(ys, xs, alive, m, n) * inv
            ktab = _kernel_table(m, n, sigma, shift)
            best = -1
            for j in range(cnt):
                if alive[j]:
                    e[j] = _point_energy(j, ys, xs, alive, row_start, ktab, m, n)
                    fresh[j] = e[j]
                    if _better_sparse(e, e0, cells, j, best):
                        best = j
        i = best
        ranks[cells[i]] = rank_start + step * rank_step
        alive[i] = False
        yi = ys[i]
        xi = xs[i]
        best = -1
        nrec = 0
        for j in range(cnt):
            if not alive[j]:
                continue
            dy = ys[j] - yi
            if dy < 0:
                dy += m
            dx = xs[j] - xi
            if dx < 0:
                dx += n
            new = e[j] - ktab[dy * n + dx]
            e[j] = new
            if new < fresh[j] * lost:
                recompute[nrec] = j
                nrec += 1
            elif _better_sparse(e, e0, cells, j, best):
                best = j
        for q in range(nrec):
            j = recompute[q]
            e[j] = _point_energy(j, ys, xs, alive, row_start, ktab, m, n)
            fresh[j] = e[j]
            if _better_sparse(e, e0, cells, j, best):
                best = j


# ----------------------------------------------------------------------------------------------
# driver

def rank_cells(pattern: np.ndarray, sigma: float, *, progress: bool = False,
               sparse_density: float = SPARSE_DENSITY) -> np.ndarray:
    """Void-and-cluster ranks (uint32, shape of ``pattern``) starting from the binary ``pattern``.

    Phase 1 (ranks below the initial count) and phases 2-3 (ranks above) depend only on the pattern
    phase 0 converges to, so they run in two threads (the numba kernels release the GIL).
    """
    import threading

    pattern = np.asarray(pattern, dtype=bool)
    m, n = pattern.shape
    size = m * n
    sigma = float(sigma)
    fy, fx, fk = _footprint(m, n, sigma, filter_radius(sigma, sparse_density))
    tiles_y = -(-m // TILE)
    tiles_x = -(-n // TILE)
    ntiles = tiles_y * tiles_x
    leaves = 1
    while leaves < ntiles:
        leaves *= 2
    yy, xx = np.divmod(np.arange(size, dtype=np.int64), n)
    tile_of = (yy // TILE) * tiles_x + xx // TILE

    n_sparse = max(1, int(math.floor(sparse_density * size)))
    state = pattern.ravel().astype(np.uint8)
    e = _dense_energy(state, m, n, fy, fx, fk)
    _phase0(state, e, m, n, fy, fx, fk, tile_of, tiles_x, ntiles, leaves, 4 * size + 16)
    n0 = int(state.sum())
    ranks = np.full(size, -1, dtype=np.int64)

    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=size, desc=f"void-and-cluster {m}x{n} sigma={sigma:g}", unit="rank")

    def low_ranks(state, e):  # phase 1: dense down to n_sparse ones, then exact
        rank = n0 - 1
        if n0 > n_sparse:
            rank = _dense_remove(state, e, m, n, fy, fx, fk, tile_of, tiles_x, ntiles, leaves, ranks, rank, -1,
                                 n_sparse)
        _sparse_rank(np.flatnonzero(state).astype(np.int64), m, n, sigma, ranks, rank, -1)
        if bar is not None:
            bar.update(n0)

    errors = []
    low_state, low_e = state.copy(), e.copy()  # copied before this thread changes them

    def low_ranks_guarded():
        try:
            low_ranks(low_state, low_e)
        except BaseException as exc:  # pragma: no cover - re-raised below
            errors.append(exc)

    worker = threading.Thread(target=low_ranks_guarded, daemon=True)
    worker.start()
    # phase 2 (this thread): add the largest voids of the 1s up to half
    kv0, ki0, d0, tr0 = _selector(0, 1.0, state, e, m, n, tiles_x, ntiles, leaves)
    rank = n0
    half = size // 2
    while rank < half:
        stop = min(rank + 16384, half)
        if bar is not None:
            bar.update(stop - rank)
        rank = _dense_add(state, e, m, n, fy, fx, fk, tile_of, tiles_x, leaves, kv0, ki0, d0, tr0, ranks, rank,
                          stop)
    # phase 3: the 0s are the minority; their energies are summed from the 0s themselves (the
    # complement identity E0 = const - E1 would lose every digit of a small E0), tightest clusters
    # of 0s first, dense until n_sparse 0s remain, then exact
    zeros = (1 - state).astype(np.uint8)
    e0 = _dense_energy(zeros, m, n, fy, fx, fk)
    if size - half > n_sparse:
        rank = _dense_remove(zeros, e0, m, n, fy, fx, fk, tile_of, tiles_x, ntiles, leaves, ranks, rank, 1,
                             n_sparse)
    if bar is not None:
        bar.update(size - half - n_sparse)
    _sparse_rank(np.flatnonzero(zeros).astype(np.int64), m, n, sigma, ranks, rank, 1)
    worker.join()
    if bar is not None:
        bar.update(n_sparse)
        bar.close()
    if errors:  # pragma: no cover
        raise errors[0]
    if ranks.min() < 0:  # pragma: no cover - would be a bug
        raise RuntimeError("void_and_cluster: some cells were not ranked")
    return ranks.reshape(m, n).astype(np.uint32)
