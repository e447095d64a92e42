"""Numba kernel of Mitchell's progressive best-candidate dart throwing on the unit torus.

Used by :func:`vcsampler.points.best_candidate` (which validates the arguments and documents the
rule).  The kernel draws, for the ``k``-th new point (``k`` points already placed), ``c(k)``
independent uniform candidates and keeps the one whose toroidal distance to its nearest placed point
is largest (Mitchell 1991).  With ``c(k) = m k`` that is ``O(m n^2)`` candidates, far too many to
draw one by one, so the kernel draws only the candidates that could win, without changing the
distribution of the result:

* The torus is cut into ``L x L`` equal *leaves* (about ``leaves_per_point`` per placed point).  For
  every leaf we keep ``ub``, an upper bound of ``f``, the distance to the nearest placed point, over
  the leaf.  A bound is made tight (to within ``eps``, a small fraction of the point spacing) by
  branch and bound: ``f`` is 1-Lipschitz, so a sub-square of side ``s`` whose centre has
  ``f(c) + s / sqrt(2) <= best_so_far + eps`` cannot hold a larger value and is not split further.
* The ``c`` candidates are multinomially spread over the leaves.  We visit leaves in decreasing
  ``ub`` (a binary max-heap) and draw the number of candidates of each visited leaf from the
  conditional binomial ``Binomial(c_left, 1 / leaves_left)``, then the candidates themselves,
  uniformly in the leaf.  As soon as the next leaf's ``ub`` is at most the best distance found, no
  candidate of any leaf not yet visited can beat it, so they are never drawn.  The winner is therefore
  distributed exactly as for ``c`` candidates drawn one by one.
* Inserting the winner lowers ``f`` only near it: leaves closer to it than their ``ub`` are marked
  *dirty* (their ``ub`` stays a valid, possibly loose, bound) and are re-tightened lazily, only when
  they reach the top of the heap.  Leaves are split in four (children inherit the parent's bound,
  dirty) and the point grid used for nearest-neighbour queries is rebuilt finer as the count grows.

Random numbers come from numba's own Mersenne Twister, seeded once per call, so the same seed gives
the same bits.
"""
from __future__ import annotations

import numpy as np
from numba import njit

_SQRT_HALF = 0.7071067811865476


@njit(cache=True, inline="always")
def _cell_of(x, g):
    c = int(x * g)
    if c >= g:
        c = g - 1
    return c


@njit(cache=True)
def _grid_rebuild(px, py, k, g, head, nxt):
    for c in range(g * g):
        head[c] = -1
    for i in range(k):
        c = _cell_of(py[i], g) * g + _cell_of(px[i], g)
        nxt[i] = head[c]
        head[c] = i


@njit(cache=True)
def _nearest2(qx, qy, px, py, k, g, head, nxt, stop2):
    """Squared toroidal distance from (qx, qy) to its nearest placed point.

    Searches the point grid (``g x g`` cells) ring by ring; returns early, with a value <= ``stop2``,
    as soon as the distance is known to be <= ``stop2`` (the candidate cannot win then)."""
    d2 = 1e300
    if g <= 4:
        for i in range(k):
            dx = abs(qx - px[i])
            dx = min(dx, 1.0 - dx)
            dy = abs(qy - py[i])
            dy = min(dy, 1.0 - dy)
            e = dx * dx + dy * dy
            if e < d2:
                d2 = e
        return d2
    h = 1.0 / g
    cx = _cell_of(qx, g)
    cy = _cell_of(qy, g)
    rmax = g // 2
    r = 0
    while True:
        for oy in range(-r, r + 1):
            step = 1 if (oy == -r or oy == r) else 2 * r
            ox = -r
            while ox <= r:
                c = ((cy + oy) % g) * g + ((cx + ox) % g)
                i = head[c]
                while i >= 0:
                    dx = abs(qx - px[i])
                    dx = min(dx, 1.0 - dx)
                    dy = abs(qy - py[i])
                    dy = min(dy, 1.0 - dy)
                    e = dx * dx + dy * dy
                    if e < d2:
                        d2 = e
                    i = nxt[i]
                if step == 0:
                    break
                ox += step
        if d2 <= stop2:
            return d2
        lim = r * h  # every point in ring r + 1 or beyond is at least this far
        if d2 <= lim * lim or r >= rmax:
            return d2
        r += 1


# ---- a binary max-heap of (key, leaf, version) held in three arrays --------------------------------

@njit(cache=True)
def _heap_push(hk, hl, hv, size, key, leaf, ver):
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if hk[p] >= key:
            break
        hk[i] = hk[p]
        hl[i] = hl[p]
        hv[i] = hv[p]
        i = p
    hk[i] = key
    hl[i] = leaf
    hv[i] = ver
    return size + 1


@njit(cache=True)
def _heap_pop(hk, hl, hv, size):
    """Remove the top; returns the new size (the caller read the top first)."""
    size -= 1
    key = hk[size]
    leaf = hl[size]
    ver = hv[size]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and hk[c + 1] > hk[c]:
            c += 1
        if hk[c] <= key:
            break
        hk[i] = hk[c]
        hl[i] = hl[c]
        hv[i] = hv[c]
        i = c
    if size > 0:
        hk[i] = key
        hl[i] = leaf
        hv[i] = ver
    return size



# ---- an indexed binary max-heap over the leaves: key hk[i] of leaf hl[i], where[leaf] = i -----------

@njit(cache=True)
def _sift_down(hk, hl, where, size, i):
    key = hk[i]
    leaf = hl[i]
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and hk[c + 1] > hk[c]:
            c += 1
        if hk[c] <= key:
            break
        hk[i] = hk[c]
        hl[i] = hl[c]
        where[hl[i]] = i
        i = c
    hk[i] = key
    hl[i] = leaf
    where[leaf] = i


@njit(cache=True)
def _build_heap(ub, nleaf, hk, hl, where):
    for leaf in range(nleaf):
        hk[leaf] = ub[leaf]
        hl[leaf] = leaf
        where[leaf] = leaf
    for i in range(nleaf // 2 - 1, -1, -1):
        _sift_down(hk, hl, where, nleaf, i)


@njit(cache=True)
def _leaf_max(x0, y0, h, eps, px, py, k, g, head, nxt, sk, sx, sy, ss, sxf, syf):
    """Upper bound, within ``eps`` of the truth, of the nearest-point distance ``f`` over a square.

    Best-first branch and bound: a square of side ``s`` with centre value ``f(c)`` is bounded by
    ``f(c) + s / sqrt(2)`` (``f`` is 1-Lipschitz); the most promising square is split in four until
    the best bound left is within ``eps`` of the best value seen.  Returns ``max(best value, best
    bound left)``, a valid upper bound."""
    fc = np.sqrt(_nearest2(x0 + 0.5 * h, y0 + 0.5 * h, px, py, k, g, head, nxt, -1.0))
    lb = fc
    size = _heap_push(sk, sx, sy, 0, fc + h * _SQRT_HALF, 0, 0)  # square ids: (sx, sy) cell at ss[...]
    ss[0] = h
    cap = sk.shape[0]
    nsq = 1
    sxf[0] = x0
    syf[0] = y0
    while size > 0:
        key = sk[0]
        if key <= lb + eps:
            return key if key > lb else lb
        sid = sx[0]
        size = _heap_pop(sk, sx, sy, size)
        if nsq + 4 > cap:
            return key  # (only for absurd eps) the bound of the square just popped is still valid
        s = 0.5 * ss[sid]
        bx0 = sxf[sid]
        by0 = syf[sid]
        for j in range(4):
            qx = bx0 + s * (j & 1)
            qy = by0 + s * (j >> 1)
            f = np.sqrt(_nearest2(qx + 0.5 * s, qy + 0.5 * s, px, py, k, g, head, nxt, -1.0))
            if f > lb:
                lb = f
            sxf[nsq] = qx
            syf[nsq] = qy
            ss[nsq] = s
            size = _heap_push(sk, sx, sy, size, f + s * _SQRT_HALF, nsq, 0)
            nsq += 1
    return lb


@njit(cache=True, nogil=True)
def best_candidate_kernel(n, seed, mult, const, leaves_per_point, eps_rel, direct_max, out, stats):
    """Fill ``out`` (n, 2) with progressive best-candidate points; candidates for the new point when
    ``k`` points are placed: ``max(const, ceil(mult * k))``.  While that is at most ``direct_max``
    the candidates are drawn one by one over the whole torus (cheaper for small sets).  ``stats``
    (4 int64) accumulates leaves visited, bounds tightened, candidates evaluated and leaves marked dirty."""
    np.random.seed(seed)
    px = np.empty(n)
    py = np.empty(n)
    px[0] = np.random.random()
    py[0] = np.random.random()
    out[0, 0] = px[0]
    out[0, 1] = py[0]
    if n == 1:
        return
    gmax = max(1, int(np.sqrt(n)))
    head = np.full(gmax * gmax, -1, np.int64)
    nxt = np.full(n, -1, np.int64)
    g = 1
    _grid_rebuild(px, py, 1, g, head, nxt)
    lfinal = 1  # the leaves never outgrow lfinal x lfinal
    while lfinal * lfinal < leaves_per_point * n:
        lfinal *= 2
    nmax = lfinal * lfinal
    L = 1
    ub = np.empty(nmax)
    ub2 = np.empty(nmax)
    dirty = np.ones(nmax, np.bool_)
    hk = np.empty(nmax)
    hl = np.empty(nmax, np.int64)
    where = np.empty(nmax, np.int64)
    pend = np.empty(nmax, np.int64)
    fk = np.empty(nmax + 2)  # frontier of the best-first walk (heap positions)
    fi = np.empty(nmax + 2, np.int64)
    fj = np.empty(nmax + 2, np.int64)
    bk = np.empty(4096)      # scratch of _leaf_max
    bi = np.empty(4096, np.int64)
    bj = np.empty(4096, np.int64)
    bs = np.empty(4096)
    bxf = np.empty(4096)
    byf = np.empty(4096)
    tx = np.empty(256)       # scratch of the hierarchical candidate draw
    ty = np.empty(256)
    ts = np.empty(256)
    tc = np.empty(256, np.int64)
    built = False
    nleaf = 0
    for k in range(1, n):
        nc = int(np.ceil(mult * k))
        if nc < const:
            nc = const
        gt = int(np.sqrt(k))
        if gt >= 2 * g:
            g = gt
            _grid_rebuild(px, py, k, g, head, nxt)
        best2 = -1.0
        best = -1.0
        bx = 0.0
        by = 0.0
        if nc <= direct_max and not built:  # few candidates: draw them one by one
            for _ in range(nc):
                qx = np.random.random()
                qy = np.random.random()
                d2 = _nearest2(qx, qy, px, py, k, g, head, nxt, best2)
                if d2 > best2:
                    best2 = d2
                    bx = qx
                    by = qy
        else:
            if not built:
                while L * L < leaves_per_point * k:
                    L *= 2
                nleaf = L * L
                for leaf in range(nleaf):
                    ub[leaf] = 2.0  # more than any torus distance; dirty, so tightened when visited
                    dirty[leaf] = True
                _build_heap(ub, nleaf, hk, hl, where)
                built = True
            elif (2 * L) * (2 * L) <= leaves_per_point * k:  # split every leaf in four
                L2 = 2 * L
                for leaf in range(L2 * L2):
                    ub2[leaf] = ub[((leaf // L2) >> 1) * L + ((leaf % L2) >> 1)]
                L = L2
                nleaf = L * L
                for leaf in range(nleaf):
                    ub[leaf] = ub2[leaf]
                    dirty[leaf] = True
                _build_heap(ub, nleaf, hk, hl, where)
            h = 1.0 / L
            eps = eps_rel / np.sqrt(k)
            c_left = nc
            leaves_left = nleaf
            # Visit, in decreasing order of their bound, every leaf whose bound beats the best
            # candidate so far: a best-first walk of the heap array with a small frontier heap (a
            # heap subtree whose root key is <= best holds nothing better).  The big heap is not
            # modified during the walk; tightened bounds are applied afterwards.
            fsize = _heap_push(fk, fi, fj, 0, hk[0], 0, 0)
            npend = 0
            while fsize > 0 and c_left > 0:
                if fk[0] <= best:
                    break
                i = fi[0]
                fsize = _heap_pop(fk, fi, fj, fsize)
                c1 = 2 * i + 1
                if c1 < nleaf and hk[c1] > best:
                    fsize = _heap_push(fk, fi, fj, fsize, hk[c1], c1, 0)
                if c1 + 1 < nleaf and hk[c1 + 1] > best:
                    fsize = _heap_push(fk, fi, fj, fsize, hk[c1 + 1], c1 + 1, 0)
                leaf = hl[i]
                x0 = (leaf % L) * h
                y0 = (leaf // L) * h
                if dirty[leaf]:
                    stats[1] += 1
                    bnd = _leaf_max(x0, y0, h, eps, px, py, k, g, head, nxt, bk, bi, bj, bs, bxf, byf)
                    dirty[leaf] = False
                    if bnd < ub[leaf]:
                        ub[leaf] = bnd
                        pend[npend] = leaf
                        npend += 1
                    if ub[leaf] <= best:
                        continue
                stats[0] += 1
                if leaves_left <= 1:
                    cnt = c_left
                else:
                    cnt = np.random.binomial(c_left, 1.0 / leaves_left)
                c_left -= cnt
                leaves_left -= 1
                # draw the leaf's candidates hierarchically: split the count over quadrants and
                # skip a quadrant whose Lipschitz bound cannot beat the best distance so far
                top = 0
                if cnt > 0:
                    tx[0] = x0
                    ty[0] = y0
                    ts[0] = h
                    tc[0] = cnt
                    top = 1
                while top > 0:
                    top -= 1
                    sx0 = tx[top]
                    sy0 = ty[top]
                    sd = ts[top]
                    cq = tc[top]
                    if cq <= 8 or top + 4 > tx.shape[0]:
                        stats[2] += cq
                        for _ in range(cq):
                            qx = sx0 + sd * np.random.random()
                            qy = sy0 + sd * np.random.random()
                            if qx >= 1.0:
                                qx = np.nextafter(1.0, 0.0)
                            if qy >= 1.0:
                                qy = np.nextafter(1.0, 0.0)
                            d2 = _nearest2(qx, qy, px, py, k, g, head, nxt, best2)
                            if d2 > best2:
                                best2 = d2
                                best = np.sqrt(d2)
                                bx = qx
                                by = qy
                        continue
                    hs = 0.5 * sd
                    rest = cq
                    for j in range(4):
                        if j == 3:
                            cj = rest
                        else:
                            cj = np.random.binomial(rest, 1.0 / (4 - j))
                        rest -= cj
                        if cj == 0:
                            continue
                        qx = sx0 + hs * (j & 1)
                        qy = sy0 + hs * (j >> 1)
                        lim = best - hs * _SQRT_HALF
                        if lim > 0.0:
                            d2 = _nearest2(qx + 0.5 * hs, qy + 0.5 * hs, px, py, k, g, head, nxt, lim * lim)
                            if d2 <= lim * lim:
                                continue
                        tx[top] = qx
                        ty[top] = qy
                        ts[top] = hs
                        tc[top] = cj
                        top += 1
            for j in range(npend):  # apply the tightened bounds (keys only decrease)
                leaf = pend[j]
                hk[where[leaf]] = ub[leaf]
                _sift_down(hk, hl, where, nleaf, where[leaf])
            # the new point can lower f only in leaves closer to it than their bound (all bounds
            # are <= the heap's root key): mark those dirty; their bounds stay valid upper bounds
            umax = hk[0]
            r = int(umax / h) + 1
            if 2 * r + 1 > L:
                r = (L - 1) // 2
            lx = _cell_of(bx, L)
            ly = _cell_of(by, L)
            for oy in range(-r, r + 1):
                yy = (ly + oy) % L
                # toroidal distance from by to the leaf's y-interval
                dy = 0.0 if oy == 0 else (by - (yy + 1) * h if oy < 0 else yy * h - by) % 1.0
                if dy > 0.5:
                    dy = 0.0
                for ox in range(-r, r + 1):
                    xx = (lx + ox) % L
                    dx = 0.0 if ox == 0 else (bx - (xx + 1) * h if ox < 0 else xx * h - bx) % 1.0
                    if dx > 0.5:
                        dx = 0.0
                    leaf = yy * L + xx
                    if dx * dx + dy * dy < ub[leaf] * ub[leaf]:
                        dirty[leaf] = True
                        stats[3] += 1
        px[k] = bx
        py[k] = by
        out[k, 0] = bx
        out[k, 1] = by
        c = _cell_of(by, g) * g + _cell_of(bx, g)
        nxt[k] = head[c]
        head[c] = k
