"""Masks that arrange the pairing of two dimensions' samples as well as their rotations (a route measured short).

The plugin pairs the ``n`` points of two 2D dimensions of a pixel at random (a permutation and a cyclic
offset per dimension and pixel: padding), so the part of a pixel's error that depends on both
dimensions -- the interaction term of an integrand ``f(x_A) g(x_B)`` -- is white noise on screen.  This
script measures the alternative that makes the pairing a mask value, so that the optimiser can arrange
the interaction error too.

Design.  Pair ``A`` (the earlier dimension) keeps its shipped mask and its own toroidal offset.  Pair
``B``'s mask value is a *state* ``(c, delta)``: ``c`` one of ``G = M^2 / n`` cells of a ``G1 x G2`` grid of
rotations (plus a uniform jitter inside the cell), ``delta`` one of the ``n`` cyclic offsets of a fixed
pairing ``pi0``: the point of stratum ``s`` in ``A`` is paired with stratum ``(pi0(s) + delta) mod n`` in
``B``.

Why every sample stays exactly uniform.  The mask is a permutation of the ``G n = M^2`` states, so under a
uniform offset the state is uniform: ``delta`` uniform on ``0..n-1`` and the rotation uniform on ``B``'s
cell, independently (the states are the product grid), and independent of ``A``'s rotation and stratum
(their offsets and hashes are independent).  A sample's ``A`` stratum ``s`` is uniform (its hashed offset),
so its ``B`` stratum ``pi0(s) + delta`` is uniform given everything about ``A``, and with the rotation the
``B`` point is uniform on the torus given the ``A`` point: the sample is uniform on ``[0, 1)^4``.  The
price is the grid: the ``M^2`` values now hold ``n`` pairings each, so the rotation grid has ``M^2 / n``
cells where the shipped mask has ``M^2`` (``--side 128``: a 128 x 128 state mask, ``128^2 / n`` cells --
at 16 spp a 32 x 32 grid, the resolution of a 32 x 32 mask, which measured level with 64 x 64 ones).

Energy.  With ``A``'s rotation independent of ``B``'s mask, what ``B``'s mask can arrange is the error's
conditional mean given the state, ``E[e | c, delta]``: for a product it is the ``B`` points weighted by
the probability that their paired ``A`` point is inside ``f``, minus the integral -- a table over the
states like the shipped masks' (the ``A`` rotation averaged over 256 random shifts).  The training
integrands are the shipped masks' (160 edges, 48 bumps of weight 3) plus ``--products`` products of two
random edges; the annealer (:func:`vcsampler.optimize.anneal.swap_optimize`) is the shipped one.

Printed, for each count and pairing ``pi0`` (``identity``, a fixed ``random`` permutation, or a multiplier
``m``: ``s -> m s``, which makes the four coordinates a rank-1 lattice), ratios shipped / design of the
plain and blurred (1-px Gaussian) MSE on held-out integrands shared by all pixels -- 192 products and 256
edges of pair ``B`` -- for three designs: the state mask trained with the products (``arranged``), the
same states with ``delta`` hashed per pixel instead (``delta hashed``: what the pairing alone gives, and
what the grid costs), and the state mask trained without the products.  Higher is better.

Run: ``python eval/pairing_masks.py [--counts 4,8,16] [--pairings identity,random,7] [--side 64]``
(about 10 s per count and pairing).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

MASK_SIDE = 64


def grid_dims(cells: int) -> tuple[int, int]:
    """``(G1, G2)`` with ``G1 G2 = cells`` (a power of two), ``G1 >= G2``, as square as possible."""
    g1 = 1 << ((cells.bit_length() - 1 + 1) // 2)
    return g1, cells // g1


def inside(fam, pts) -> np.ndarray:
    """``(F, ...)`` booleans: the edges of ``fam`` (``nx x + ny y < c``) at the points ``pts`` (``(..., 2)``)."""
    p = fam.params
    x, y = pts[..., 0].reshape(1, -1), pts[..., 1].reshape(1, -1)
    return (p[:, :1] * x + p[:, 1:2] * y < p[:, 2:3]).reshape((len(p),) + pts.shape[:-1])


def pairing_table(n: int, kind: str, rng) -> np.ndarray:
    """``(n, n)``: ``[delta, s]`` -> the ``B`` stratum paired with ``A``'s stratum ``s``, ``(pi0(s) + delta) mod n``."""
    if kind == "identity":
        pi0 = np.arange(n)
    elif kind == "random":
        pi0 = rng.permutation(n)
    else:
        pi0 = (np.arange(n) * int(kind)) % n
    return (pi0[None, :] + np.arange(n)[:, None]) % n


def state_table(base_a, base, n, grid, pairing, fams_b, prod_a, prod_b, rng, with_products=True) -> np.ndarray:
    """``(G n, F)`` float32: the conditional mean error of every state ``(c, delta)`` (index ``c n + delta``)
    of pair ``B`` moving ``base`` on ``fams_b`` (pair ``B`` only) and on the products ``prod_a x prod_b``
    (``A`` moving ``base_a``, its rotation averaged)."""
    from vcsampler.optimize import integrands
    g1, g2 = grid
    c = np.arange(g1 * g2)
    sets_b = base.sets((np.stack([c // g2, c % g2], 1) + 0.5) / np.array([g1, g2]))  # (G, n, 2)
    cols = [np.repeat(integrands.error_table(sets_b, f), n, axis=0) for f in fams_b]
    if with_products:
        m_a = inside(prod_a, base_a.sets(rng.random((256, 2)))).mean(axis=1)  # (P, n): A point s inside f
        prod = np.empty((len(c) * n, len(prod_a.params)), dtype=np.float32)
        for f in range(len(prod_a.params)):
            ib = inside(_one(prod_b, f), sets_b)[0].astype(np.float64)  # (G, n)
            est = (ib[:, pairing] * m_a[f][None, None, :]).mean(axis=2)  # (G, delta)
            prod[:, f] = (est - prod_a.integrals[f] * prod_b.integrals[f]).ravel()
        cols.append(prod)
    return np.concatenate(cols, axis=1).astype(np.float32)


def training_families(rng, products: int):
    """``(fams_b, prod_a, prod_b)``: the shipped masks' families of pair ``B`` (160 edges, 48 bumps of weight
    3) and the two edge families of ``products`` products."""
    from vcsampler.optimize import integrands
    return ([integrands.edges(160, rng), integrands.bumps(48, rng, 3.0)],
            integrands.edges(products, rng), integrands.edges(products, rng))


def anneal_states(table, side: int, iterations: int, seed: int) -> np.ndarray:
    """The ``side x side`` state mask annealed for ``table`` from the void-and-cluster start."""
    from vcsampler.optimize import anneal
    from vcsampler.optimize.rotations import initial_assignment
    a, *_ = anneal.swap_optimize(table, np.zeros(table.shape[1], dtype=np.int64), initial_assignment(side, 5), side,
                                 iterations=iterations, radius=6, tau=0.1, seed=seed)
    return a.reshape(side, side)


def _one(fam, f):
    from vcsampler.optimize.integrands import Family
    return Family(fam.kind, fam.params[f:f + 1], fam.integrals[f:f + 1])


def tiled(mask, film: int, offset) -> np.ndarray:
    """Mask values over a ``film x film`` screen under the toroidal offset (the plugin's tiling)."""
    reps = film // mask.shape[0]
    return np.roll(np.tile(mask, (reps, reps)), tuple(-np.asarray(offset)), axis=(0, 1)).ravel()


def evaluate(n, base, mask_a, designs, prod_a, prod_b, edges_b, seeds, film):
    """``{design: (products plain, blurred, edges plain, blurred)}`` MSE over ``seeds`` renders of the film."""
    from vcsampler.harness import metrics
    h = np.fft.fft2(metrics.gaussian_kernel((film, film), 1.0))  # the harness's blurred MSE, on every image
    pix = film * film
    out = {k: np.zeros(4) for k in designs}
    exact = (prod_a.integrals * prod_b.integrals)[:, None]
    for s in range(seeds):
        r = np.random.default_rng([s, 77])
        va = tiled(mask_a, film, r.integers(0, MASK_SIDE, 2))
        ua = (np.stack([va // MASK_SIDE, va % MASK_SIDE], 1) + r.random((pix, 2))) / MASK_SIDE
        ia = inside(prod_a, base.sets(ua))  # (P, pix, n)
        for name, draw in designs.items():
            sets_b, pair = draw(r)
            ib = np.take_along_axis(inside(prod_b, sets_b), pair[None], axis=2)
            errs = ((ia & ib).mean(axis=2) - exact, inside(edges_b, sets_b).mean(axis=2) - edges_b.integrals[:, None])
            for k, e in enumerate(errs):
                img = e.reshape(-1, film, film)
                blur = np.real(np.fft.ifft2(np.fft.fft2(img) * h))
                out[name][2 * k] += (img ** 2).mean() / seeds
                out[name][2 * k + 1] += (blur ** 2).mean() / seeds
    return out


def run(n: int, kind: str, side: int, products: int, iterations: int, seeds: int) -> dict:
    from vcsampler.optimize import integrands
    from vcsampler.optimize.rotations import default_rotations
    masks = default_rotations().get(n)
    base, mask_a, mask_b = masks.shading, np.asarray(masks.values[1]), np.asarray(masks.values[2])
    grid = grid_dims(side * side // n)
    rng = np.random.default_rng([n, 1234])
    pairing = pairing_table(n, kind, rng)
    fams = training_families(rng, products)
    trained = {label: anneal_states(state_table(base, base, n, grid, pairing, *fams, rng, with_products), side,
                                    iterations * (side // MASK_SIDE) ** 2, 99)
               for label, with_products in (("arranged", True), ("no products", False))}
    ev = np.random.default_rng([n, 999])
    held = (integrands.edges(192, ev), integrands.edges(192, ev), integrands.edges(256, ev))
    film = max(side, MASK_SIDE)
    pix = film * film
    g1, g2 = grid

    def shipped(r):
        v = tiled(mask_b, film, r.integers(0, MASK_SIDE, 2))
        u = (np.stack([v // MASK_SIDE, v % MASK_SIDE], 1) + r.random((pix, 2))) / MASK_SIDE
        return base.sets(u), np.argsort(r.random((pix, n)), axis=1)

    def states(mask, hashed=False):
        def draw(r):
            st = tiled(mask, film, r.integers(0, side, 2))
            c, delta = st // n, st % n
            if hashed:
                delta = r.integers(0, n, pix)
            u = (np.stack([c // g2, c % g2], 1) + r.random((pix, 2))) / np.array([g1, g2])
            return base.sets(u), pairing[delta]
        return draw

    designs = {"shipped": shipped, "arranged": states(trained["arranged"]),
               "delta hashed": states(trained["arranged"], True), "no products": states(trained["no products"])}
    return evaluate(n, base, mask_a, designs, *held, seeds, film)


#: plugin name of the diagnostic sampler, and its state masks: ``{n: (mask (64, 64), pi0 (n,), (G1, G2))}``
PLUGIN = "vcsampler_pairing"
STATE_MASKS: dict = {}


def film_state_mask(n: int, products: int = 256, iterations: int = 2_000_000, seed: int = 0):
    """The state mask of dimension 1 paired with the film (dimension 0): ``(mask, pi0, grid)``.

    Trained as :func:`run`'s ``arranged`` design with ``A`` the film's base set (the shipped set's film
    net or lattice, rotation averaged) and ``B`` the shading set, ``pi0`` a fixed random permutation."""
    from vcsampler.optimize.rotations import default_rotations
    masks = default_rotations().get(n)
    grid = grid_dims(MASK_SIDE * MASK_SIDE // n)
    rng = np.random.default_rng([n, 4321, seed])
    pairing = pairing_table(n, "random", rng)
    table = state_table(masks.film, masks.shading, n, grid, pairing, *training_families(rng, products), rng)
    return anneal_states(table, MASK_SIDE, iterations, 99 + seed), pairing[0], grid


def pairing_class():
    """``vcsampler`` whose dimension 1 reads a state mask (:data:`STATE_MASKS`) paired with the film."""
    from vcsampler.samplers import hashing
    from vcsampler.samplers.vcsampler import Values, VCSampler, _stratum_index, dimension_key, fixed_fraction

    class PairingValues(Values):
        def __init__(self, ops, rotation, n, pattern, optimized=None, *args, **kw):
            super().__init__(ops, rotation, n, pattern, optimized, *args, **kw)
            self.state = None
            if optimized is not None and n in STATE_MASKS and optimized.side == MASK_SIDE:
                mask, pi0, (g1, g2) = STATE_MASKS[n]
                self.state = ops.table(np.asarray(mask, dtype=np.uint32).ravel())
                self.pi0 = ops.table(np.asarray(pi0, dtype=np.uint32))
                self.gbits = (g1.bit_length() - 1, g2.bit_length() - 1)

        def value_2d(self, lanes, dim, may_be_film=True):
            x, y = Values.value_2d(self, lanes, dim, may_be_film)
            if self.state is None:
                return x, y
            ops, n = self.ops, self.n
            nb, mb = n.bit_length() - 1, MASK_SIDE.bit_length() - 1
            key, okey = dimension_key(lanes.rkey, dim), hashing.offset_key(dim)
            idx = hashing.offset_index(lanes.ostate, hashing.mix32(okey ^ hashing.SALT_A), 2 * mb)
            sx = (lanes.rx + (idx & (MASK_SIDE - 1))) & (MASK_SIDE - 1)
            sy = (lanes.ry + (idx >> mb)) & (MASK_SIDE - 1)
            v = ops.gather(self.state, sy * MASK_SIDE + sx)
            c, delta = v >> nb, v & (n - 1)
            b1, b2 = self.gbits
            u1 = ((c >> b2) << (32 - b1)) | (hashing.mix32(key ^ hashing.SALT_A) >> b1)
            u2 = ((c & ((1 << b2) - 1)) << (32 - b2)) | (hashing.mix32(key ^ hashing.SALT_B) >> b2)
            # the film's stratum of this lane (dimension 0's key), then the paired stratum
            k0 = _stratum_index(ops, hashing.combine(dimension_key(lanes.rkey, 0), lanes.pixkey), lanes.index, n)
            k = (ops.gather(self.pi0, k0) + delta) & (n - 1)
            if self.generator is not None:
                g, _ = self.generator
                px, py = fixed_fraction(k, n), fixed_fraction((k * g) % n, n)
            else:
                px, py = ops.gather(self.base, 2 * k), ops.gather(self.base, 2 * k + 1)
            qx, qy = self._moved(px, py, u1, u2, self.basis, self.box)
            first = dim == 1
            return ops.select(first, qx, x), ops.select(first, qy, y)

    class PairingSampler(VCSampler):
        """vcsampler with a film-paired state mask in dimension 1 (see the module docstring)."""

        PLUGIN = PLUGIN
        VALUES = PairingValues

    return PairingSampler


def register() -> str:
    """Register the diagnostic sampler under :data:`PLUGIN` in the active (llvm / cuda) variant."""
    from vcsampler.samplers import register_subclass
    return register_subclass(PLUGIN, pairing_class(), "pairing_masks")


def main(argv=None) -> int:
    from vcsampler.validation import arg_int, arg_int_list
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=arg_int_list(2, 64), default="4,8,16")
    ap.add_argument("--pairings", default="identity,random,7",
                    help="comma-separated: identity, random, or an odd multiplier m")
    ap.add_argument("--side", type=int, choices=(64, 128), default=64, help="side of the state mask")
    ap.add_argument("--products", type=arg_int(1, 4096), default=256, help="training products")
    ap.add_argument("--iterations", type=arg_int(1, 10 ** 8), default=1_000_000, help="swaps per 64^2 pixels")
    ap.add_argument("--film-seeds", type=arg_int(1, 256), default=4, help="sampler level: toroidal offsets")
    ap.add_argument("--scene", action="append", default=[],
                    help="render these scenes (name or file, repeatable) with the film-paired state mask in "
                         "dimension 1 against the default, instead of the sampler-level table")
    ap.add_argument("--ref-sampler", default="multijitter", help="sampler of the references (default multijitter)")
    from vcsampler.harness import diagnostics
    diagnostics.add_render_options(ap, cache="out/pairing_cache", seeds=32)
    args = ap.parse_args(argv)
    if args.scene:
        import mitsuba as mi
        mi.set_variant("llvm_ad_rgb")
        for n in args.counts:
            STATE_MASKS[n] = film_state_mask(n, args.products)
        print(f"{args.size} px, {args.seeds} seeds; state mask / default, 95 % intervals")
        print("| scene | spp | MSE | blurred 1 px |")
        print("|---|---|---|---|")
        import vcsampler
        vcsampler.register()
        name = register()
        for sc in args.scene:
            for spp, cells in diagnostics.paired_scene_ratios(sc, name, args.counts, args.seeds, args.size, args.cache,
                                                              args.ref_spp, args.ref_sampler).items():
                print(f"| {Path(sc).stem} | {spp} | " + " | ".join(f"{c[0]:.3f} [{c[1]:.3f}, {c[2]:.3f}]"
                                                                for c in cells) + " |", flush=True)
        return 0
    kinds = args.pairings.split(",")
    for k in kinds:
        if k not in ("identity", "random") and not (k.isdigit() and int(k) % 2 == 1):
            ap.error(f"argument --pairings: {k!r} is not identity, random or an odd multiplier")
    print("| n | pi0 | design | products plain | products blurred | edges B plain | edges B blurred |")
    print("|---|---|---|---|---|---|---|")
    for n in args.counts:
        if n & (n - 1) or (args.side * args.side) % n:
            ap.error(f"argument --counts: {n} is not a power of two dividing the mask's {args.side}^2 values")
        for kind in kinds:
            res = run(n, kind, args.side, args.products, args.iterations, args.film_seeds)
            ref = res["shipped"]
            for name, v in res.items():
                if name != "shipped":
                    cells = " | ".join(f"{r / x:.3f}" for r, x in zip(ref, v))
                    print(f"| {n} | {kind} | {name} | {cells} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
