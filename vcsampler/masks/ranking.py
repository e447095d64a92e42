"""Fast void-and-cluster ranking (Ulichney 1993), numba kernels.

The algorithm (paper Section 3.3; Ulichney 1993) ranks every cell of an ``M x N`` torus.  The
*energy* of a cell is the sum, over the minority cells other than itself, of the Gaussian filter of
Eq. 4, ``exp(-r^2 / (2 sigma^2))`` with toroidal (minimum-image) distance ``r``:

* phase 0 -- swap the tightest cluster (highest energy among the 1s) with the largest void (lowest
  energy among the 0s) until the 1 just removed is the void just found;
* phase 1 -- from that pattern (``n0`` ones) remove tightest clusters, ranking ``n0-1`` down to 0;
* phase 2 -- from it again add largest voids, ranking up to ``M N / 2``;
* phase 3 -- with the 0s the minority, rank the tightest cluster of 0s up to ``M N - 1``.

How the filter is evaluated (two regimes)
----------------------------------------
*Dense regime* (minority density above :data:`SPARSE_DENSITY`, 2.5 %): the energy of every cell is
kept in a float64 image.  The filter is cut to a box of half-width ``R`` (:func:`filter_radius`:
every point within 1.5 mean spacings of a candidate at the sparsest dense step, plus a tail below
``1e-6`` of the filter there; cut at 4 sigma for sigma > 4; the box covers the whole torus on small
masks, where nothing is cut).  The weights are separable, ``gy[dy] * gx[dx]``, so the image is first
summed as two 1D gathers, and each step adds or subtracts the box around the changed cell as
vectorised row segments.  The extremum is found by a *selector*: one key per 8x8 tile in a tournament
tree, a key being exact for a clean tile and a bound for a dirty one; energies that move a key the
wrong way only mark its tile dirty, and a tile is rescanned only when it wins the tree while dirty
(lazy), so a step costs ``O(R^2)`` vector adds plus a few tile scans, not ``O(M N)``.  Phase 2 adds
voids (energies only rise); phase 3 sums the energies *of the 0s* and removes their tightest clusters
(energies only fall) -- the complement identity ``E0 = const - E1`` would cancel every digit of a
small ``E0``.  In the removal phases, once the selected energy has fallen by :data:`REFRESH` the image
is summed afresh, so subtractions never leave a value dominated by old rounding errors.

*Sparse regime* (phase 1 below 2.5 %, phase 3 above 97.5 %): here the voids are wide, a truncated
filter sees nothing and ties break arbitrarily (truncating at 3-4 sigma drops a 128^2 mask's 0.4 %
profile from rho 0.66 to 0.36).  The energies of the minority points are exact -- every pair on the
torus, self term excluded, float64 -- and kept exact: once subtractions have cost an energy more
than 20 bits since it was last summed (the removed points dominated its sum), it is summed afresh;
when the largest energy falls below 1e-200 every energy is rescaled by ``exp(d_min^2 / (2 sigma^2))``
(``d_min`` the closest remaining pair, which never shrinks as points are removed), so even the last
few points, hundreds of sigma apart, are ranked by their true energies.  A fresh sum stops once the
rest of the torus cannot change its bits (every remaining term below half an ulp).

The test suite replays whole rankings with energies summed directly over all pairs and finds every
choice optimal to 1e-9 relative (32^2 and 24x40 at sigma 0.75-3, 64^2 at sigma 1.5, all with the box
smaller than the torus).  The 4-sigma cut of wide filters is not exact: on a 64^2 mask at sigma 6,
3.4 % of the choices differ from the exact optimum, all near-ties within 3.5e-5 relative energy
(tests/test_mask.py).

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
#: filters wider than this are cut at 4 sigma in the dense regime (see :func:`filter_radius`)
WIDE_SIGMA = 4.0
#: in the removal phases, energies are summed afresh when the selected one fell by this factor
REFRESH = 1e-4

_INF = np.inf


def filter_radius(sigma: float, sparse_density: float = SPARSE_DENSITY, tail: float = TAIL) -> float:
    """Half-width of the dense-regime filter box.

    ``R^2 = (1.5 s)^2 + 2 sigma^2 ln(1/tail)``: ``s = 1/sqrt(sparse_density)`` is the mean spacing at
    the sparsest dense step, so the box holds every point within 1.5 spacings of a candidate (the
    ones whose distances decide which void or cluster wins) and beyond that the filter is below
    ``tail`` times its value there.  For wide filters (sigma > :data:`WIDE_SIGMA`) the box is cut at
    ``max(1.5 s, 4 sigma)``: the neglected tail is below exp(-8) = 3.4e-4 of the peak and spread
    nearly evenly over the cells, while the cost per step stays ``O((8 sigma)^2)``.
    """
    s = 1.0 / math.sqrt(sparse_density)
    r = math.sqrt((1.5 * s) ** 2 + 2.0 * sigma * sigma * math.log(1.0 / tail))
    if sigma > WIDE_SIGMA:
        r = min(r, max(1.5 * s, 4.0 * sigma))
    return r


# ----------------------------------------------------------------------------------------------
# filter tables

@numba.njit(cache=True)
def _axis(size, sigma, radius):
    """1D filter exp(-s^2 / (2 sigma^2)) per residue s (minimum image), and the box's residues along the axis.

    The box spans the signed offsets -w..w, w = floor(radius), as the cyclic range of residues
    ``start, start + 1, ...`` of length ``length`` (every residue once when 2 w + 1 >= size).
    """
    g = _axis_filter(size, sigma)
    w = int(math.floor(radius))
    if 2 * w + 1 >= size:
        start, length = 0, size
    else:
        start, length = size - w, 2 * w + 1
    inside = np.zeros(size, np.bool_)
    for j in range(length):
        inside[(start + j) % size] = True
    return g, start, length, inside


@numba.njit(cache=True)
def _box(m, n, sigma, radius):
    """The dense-regime filter: a (2w+1)^2 box of separable weights gy[ry] * gx[rx], self weight 0.

    Returns (gy, gx, ystart, ylen, xstart, xlen, inrow, incol, w2, fy, fx, fk, trows, tcols):
    ``w2[i, j]`` is the weight of the residue (ystart + i, xstart + j); ``fy, fx, fk`` list the same
    cells (self excluded) one by one in raster order of the box; ``trows[y]`` (``tcols[x]``) lists the
    tile rows (columns) the box meets when centred on row y (column x), -1 padded.
    """
    gy, ystart, ylen, inrow = _axis(m, sigma, radius)
    gx, xstart, xlen, incol = _axis(n, sigma, radius)
    w2 = np.empty((ylen, xlen), np.float64)
    cnt = ylen * xlen - 1
    fy = np.empty(cnt, np.int64)
    fx = np.empty(cnt, np.int64)
    fk = np.empty(cnt, np.float64)
    q = 0
    for i in range(ylen):
        ry = (ystart + i) % m
        for j in range(xlen):
            rx = (xstart + j) % n
            if ry == 0 and rx == 0:
                w2[i, j] = 0.0
                continue
            w2[i, j] = gy[ry] * gx[rx]
            fy[q] = ry
            fx[q] = rx
            fk[q] = w2[i, j]
            q += 1
    trows = _tiles_met_table(m, ystart, ylen)
    tcols = _tiles_met_table(n, xstart, xlen)
    return gy, gx, ystart, ylen, xstart, xlen, inrow, incol, w2, fy, fx, fk, trows, tcols


@numba.njit(cache=True)
def _axis_filter(size, sigma):
    inv = 1.0 / (2.0 * sigma * sigma)
    g = np.empty(size, np.float64)
    for r in range(size):
        sv = r if r <= size // 2 else r - size
        g[r] = math.exp(-sv * sv * inv)
    return g


@numba.njit(cache=True, inline="always")
def _kval(ry, rx, m, n, gy, gx, shift, inv):
    """Filter value of residue offset (ry, rx), scaled by exp(shift): ``gy[ry] * gx[rx]`` unshifted
    (two cache-resident 1D tables), a direct ``exp`` (capped at 1e300) once rescaled."""
    if shift == 0.0:
        return gy[ry] * gx[rx]
    sy = ry if ry <= m // 2 else ry - m
    sx = rx if rx <= n // 2 else rx - n
    v = shift - (sy * sy + sx * sx) * inv
    return math.exp(v) if v < 690.0 else 1e300


# ----------------------------------------------------------------------------------------------
# dense regime: energy image + tournament trees over tiles

@numba.njit(cache=True)
def _dense_energy(state, m, n, box):
    """Energy image from the 1s (self excluded) as two 1D gathers over the box.

    ``E[y, x] = gy[0] * T0[y, x] + sum_{dy != 0 in box} gy[dy] * T[y - dy, x]`` with the row sums
    ``T[y, x] = sum_{dx in box} gx[dx] s[y, x - dx]`` and ``T0`` the same without ``dx = 0`` (so the
    self term is left out exactly, never subtracted).  Each sum runs over offsets in a fixed order,
    hence the same bits for a rolled pattern.
    """
    gy, gx, ystart, ylen, xstart, xlen = box[0], box[1], box[2], box[3], box[4], box[5]
    s = state.reshape(m, n)
    t = np.zeros((m, n), np.float64)
    t0 = np.zeros((m, n), np.float64)
    for y in range(m):
        for x in range(n):
            acc = 0.0
            acc0 = 0.0
            for j in range(xlen):
                rx = xstart + j
                if rx >= n:
                    rx -= n
                xs = x - rx
                if xs < 0:
                    xs += n
                if s[y, xs]:
                    acc += gx[rx]
                    if rx != 0:
                        acc0 += gx[rx]
            t[y, x] = acc
            t0[y, x] = acc0
    e = np.zeros((m, n), np.float64)
    for y in range(m):
        for i in range(ylen):
            ry = ystart + i
            if ry >= m:
                ry -= m
            ys = y - ry
            if ys < 0:
                ys += m
            g = gy[ry]
            if ry == 0:
                for x in range(n):
                    e[y, x] += g * t0[ys, x]
            else:
                for x in range(n):
                    e[y, x] += g * t[ys, x]
    return e.ravel()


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
    """Best key (sgn * energy, index) in tile t among cells with ``state == want``.

    ``want = -1``: the energy image is *masked* (non-members hold +inf keys), so every cell is
    compared without looking at the state (the monotone phases use this; it is a plain min scan).
    """
    ty = t // tiles_x
    tx = t - ty * tiles_x
    y0 = ty * TILE
    x0 = tx * TILE
    y1 = min(m, y0 + TILE)
    x1 = min(n, x0 + TILE)
    bv = np.inf
    bi = _EMPTY
    for y in range(y0, y1):
        row = y * n
        for x in range(x0, x1):
            c = row + x
            if want < 0 or state[c] == want:
                v = sgn * e[c]
                if v < bv or (v == bv and c < bi):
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


@numba.njit(cache=True)
def _scatter_box(p, sign, e, m, n, box):
    """Add (sign > 0) or subtract the box filter centred on cell p, row segment by row segment.

    Written as slice updates so that numba emits vector loops (5x faster than an indexed loop).
    """
    ystart, ylen, xstart, xlen, w2 = box[2], box[3], box[4], box[5], box[8]
    py = p // n
    px = p - py * n
    x0 = px + xstart
    if x0 >= n:
        x0 -= n
    first = min(xlen, n - x0)  # the row segment up to the torus edge, then the wrapped rest
    y = py + ystart
    while y >= m:
        y -= m
    if xlen < 64:  # narrow box: plain loops beat slice set-up
        for i in range(ylen):
            base = y * n + x0
            if sign > 0:
                for j in range(first):
                    e[base + j] += w2[i, j]
                for j in range(first, xlen):
                    e[base + j - n] += w2[i, j]
            else:
                for j in range(first):
                    e[base + j] -= w2[i, j]
                for j in range(first, xlen):
                    e[base + j - n] -= w2[i, j]
            y += 1
            if y >= m:
                y -= m
        return
    for i in range(ylen):
        row = y * n
        seg = e[row + x0: row + x0 + first]
        if sign > 0:
            seg += w2[i, :first]
        else:
            seg -= w2[i, :first]
        if first < xlen:
            seg2 = e[row: row + xlen - first]
            if sign > 0:
                seg2 += w2[i, first:]
            else:
                seg2 -= w2[i, first:]
        y += 1
        if y >= m:
            y -= m


@numba.njit(cache=True)
def _tiles_met_table(size, start, length):
    """For every centre c, the distinct tiles (along one axis) met by the cyclic cell range
    [c + start, c + start + length): row c of the result, padded with -1."""
    ntile = -(-size // TILE)
    width = min(ntile, length // TILE + 2)
    out = np.full((size, width), -1, np.int64)
    seen = np.zeros(ntile, np.int64) - 1
    for c in range(size):
        cnt = 0
        for k in range(min(length, size)):
            v = (c + start + k) % size
            t = v // TILE
            if seen[t] != c:
                seen[t] = c
                out[c, cnt] = t
                cnt += 1
    return out


@numba.njit(cache=True)
def _mark_box(p, m, n, box, tiles_x, tiles_y, ki, dirty):
    """Mark dirty every tile whose best cell lies in the box around p (its energy just changed)."""
    inrow, incol, trows, tcols = box[6], box[7], box[12], box[13]
    py = p // n
    px = p - py * n
    rows = trows[py]
    cols = tcols[px]
    for a in range(rows.shape[0]):
        ty = rows[a]
        if ty < 0:
            break
        for b in range(cols.shape[0]):
            tx = cols[b]
            if tx < 0:
                break
            t = ty * tiles_x + tx
            c = ki[t]
            if c == _EMPTY:
                continue
            cy = c // n
            dy = cy - py
            if dy < 0:
                dy += m
            dx = c - cy * n - px
            if dx < 0:
                dx += n
            if inrow[dy] and incol[dx]:
                dirty[t] = True


@numba.njit(cache=True, nogil=True)
def _dense_remove(state, e, m, n, box, tiles_x, tiles_y, leaves, ranks, rank, rank_step, stop_count):
    """Remove tightest clusters of the 1s of ``state`` until ``stop_count`` remain.

    Phase 1 (ranks ``rank, rank - 1, ...``) and, run on the complement pattern, the dense part of
    phase 3 (ranks upward).  Energies only fall here, so cluster keys only rise: tiles are just marked
    dirty (lazy).  A value left after many subtractions keeps the absolute error of the large values it
    came from, and narrow filters fall by orders of magnitude; so whenever the selected energy has
    fallen below :data:`REFRESH` times its value at the last refresh, the energy image is summed afresh.
    """
    ntiles = tiles_x * tiles_y
    e[state == 0] = -np.inf  # masked: only the 1s compete
    kv, ki, dirty, tree = _selector(-1, -1.0, state, e, m, n, tiles_x, ntiles, leaves)
    count = int(state.sum())
    ref = -1.0
    while count > stop_count:
        c = _select(-1, -1.0, state, e, m, n, tiles_x, leaves, kv, ki, dirty, tree)
        if e[c] < REFRESH * ref:
            e[:] = _dense_energy(state, m, n, box)
            e[state == 0] = -np.inf
            kv, ki, dirty, tree = _selector(-1, -1.0, state, e, m, n, tiles_x, ntiles, leaves)
            c = _select(-1, -1.0, state, e, m, n, tiles_x, leaves, kv, ki, dirty, tree)
            ref = e[c]
        elif ref < 0:
            ref = e[c]
        ranks[c] = rank
        rank += rank_step
        state[c] = 0
        e[c] = -np.inf
        _mark_box(c, m, n, box, tiles_x, tiles_y, ki, dirty)
        dirty[(c // n // TILE) * tiles_x + (c % n) // TILE] = True
        _scatter_box(c, -1.0, e, m, n, box)
        count -= 1
    return rank


@numba.njit(cache=True, nogil=True)
def _dense_add(state, e, m, n, box, tiles_x, tiles_y, leaves, kv, ki, dirty, tree, ranks, rank, stop_rank):
    """Phase 2, dense: rank the lowest-energy 0 and set it, until ``rank == stop_rank``.

    Energies only rise, so void keys only rise: tiles are just marked dirty (lazy).  The selector is
    masked (:func:`_rescan`): the caller has set the energies of the 1s to +inf.
    """
    while rank < stop_rank:
        v = _select(-1, 1.0, state, e, m, n, tiles_x, leaves, kv, ki, dirty, tree)
        ranks[v] = rank
        rank += 1
        state[v] = 1
        e[v] = np.inf
        _mark_box(v, m, n, box, tiles_x, tiles_y, ki, dirty)
        dirty[(v // n // TILE) * tiles_x + (v % n) // TILE] = True
        _scatter_box(v, 1.0, e, m, n, box)
    return rank


# ----------------------------------------------------------------------------------------------
# sparse regime: exact energies among the minority points

@numba.njit(cache=True)
def _point_energy(i, ys, xs, alive, live, row_start, gy, gx, shift, inv, m, n):
    """Exact energy of point i from the other live points (``live`` of them in all).

    Rows are visited by toroidal row offset 0, +1, -1, +2, -2, ... and each row's points cyclically
    from column ``xs[i]``: an order fixed by relative offsets alone, so a rolled point set gives the same
    bits.  The loop stops once the largest possible rest, ``live * K(next row offset, 0)``, is below
    2^-54 of the sum: each remaining term is then under half an ulp and cannot change the result.
    """
    yi = ys[i]
    xi = xs[i]
    s = 0.0
    for k in range(m):
        if k == 0:
            dr = 0
        elif k & 1:
            dr = (k + 1) >> 1
        else:
            dr = m - (k >> 1)
        row = yi + dr
        if row >= m:
            row -= m
        a = row_start[row]
        b = row_start[row + 1]
        cnt = b - a
        if cnt > 0:
            lo = a  # first point of the row with x >= xi (binary search), then cyclically
            hi = b
            while lo < hi:
                mid = (lo + hi) >> 1
                if xs[mid] < xi:
                    lo = mid + 1
                else:
                    hi = mid
            j = lo
            for _ in range(cnt):
                if j >= b:
                    j -= cnt
                if alive[j] and j != i:
                    dx = xs[j] - xi
                    if dx < 0:
                        dx += n
                    s += _kval(dr, dx, m, n, gy, gx, shift, inv)
                j += 1
        nxt = (k + 2) >> 1  # |row offset| of every row still to visit is >= nxt
        if nxt <= m // 2 and live * _kval(nxt, 0, m, n, gy, gx, shift, inv) < s * 2.0 ** -54:
            break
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
    gy = _axis_filter(m, sigma)
    gx = _axis_filter(n, sigma)
    e = np.empty(cnt, np.float64)
    for i in range(cnt):
        e[i] = _point_energy(i, ys, xs, alive, cnt, row_start, gy, gx, shift, inv, m, n)
    e0 = e.copy()
    fresh = e.copy()  # each energy's value when last summed afresh: the scale of its rounding error
    best = -1
    for i in range(cnt):
        if _better_sparse(e, e0, cells, i, best):
            best = i
    recompute = np.empty(cnt, np.int64)
    act = np.arange(cnt)  # compact list of the live points, and each point's place in it
    pos = np.arange(cnt)
    nact = cnt
    lost = 2.0 ** -20
    for step in range(cnt):
        if cnt - step >= 2 and e[best] < 1e-200:
            # rescale so the closest remaining pair has filter value 1 (nothing is closer)
            shift = _min_sq_distance(ys, xs, alive, m, n) * inv
            best = -1
            for j in range(cnt):
                if alive[j]:
                    e[j] = _point_energy(j, ys, xs, alive, cnt - step, row_start, gy, gx, shift, inv, m, n)
                    fresh[j] = e[j]
                    if _better_sparse(e, e0, cells, j, best):
                        best = j
        i = best
        ranks[cells[i]] = rank_start + step * rank_step
        alive[i] = False
        # drop i from the compact list of live points (the scan order below does not affect any
        # result: the best point is the maximum of a total order, recomputes are independent)
        q = pos[i]
        last = act[nact - 1]
        act[q] = last
        pos[last] = q
        nact -= 1
        yi = ys[i]
        xi = xs[i]
        best = -1
        nrec = 0
        for q in range(nact):
            j = act[q]
            dy = ys[j] - yi
            if dy < 0:
                dy += m
            dx = xs[j] - xi
            if dx < 0:
                dx += n
            new = e[j] - _kval(dy, dx, m, n, gy, gx, shift, inv)
            e[j] = new
            if new < fresh[j] * lost:
                recompute[nrec] = j
                nrec += 1
            elif _better_sparse(e, e0, cells, j, best):
                best = j
        for q in range(nrec):
            j = recompute[q]
            e[j] = _point_energy(j, ys, xs, alive, cnt - step, row_start, gy, gx, shift, inv, m, n)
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
    box = _box(m, n, sigma, filter_radius(sigma, sparse_density))
    fy, fx, fk = box[9], box[10], box[11]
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
    e = _dense_energy(state, m, n, box)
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
            rank = _dense_remove(state, e, m, n, box, tiles_x, tiles_y, leaves, ranks, rank, -1, n_sparse)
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
    e[state == 1] = np.inf  # masked selector: only the 0s compete
    kv0, ki0, d0, tr0 = _selector(-1, 1.0, state, e, m, n, tiles_x, ntiles, leaves)
    rank = n0
    half = size // 2
    while rank < half:
        stop = min(rank + 16384, half)
        if bar is not None:
            bar.update(stop - rank)
        rank = _dense_add(state, e, m, n, box, tiles_x, tiles_y, leaves, kv0, ki0, d0, tr0, ranks, rank, stop)
    # phase 3: the 0s are the minority; their energies are summed from the 0s themselves (the
    # complement identity E0 = const - E1 would lose every digit of a small E0), tightest clusters
    # of 0s first, dense until n_sparse 0s remain, then exact
    zeros = (1 - state).astype(np.uint8)
    e0 = _dense_energy(zeros, m, n, box)
    if size - half > n_sparse:
        rank = _dense_remove(zeros, e0, m, n, box, tiles_x, tiles_y, leaves, ranks, rank, 1, n_sparse)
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
