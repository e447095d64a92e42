"""Whether a rigid set's orientation matters: edge error by angle, and renders with a dimension mirrored.

A rank-1 lattice has a few short vectors, and the points lie on dense lines along them; an edge
parallel to such a line (its normal along the lattice's shortest *dual* vector) meets the points a few
lines at a time, and the lattice's error on it is several times its error on other edges.  The 8-point
lattice ``g = 3`` has the dual vector ``(2, 2)`` (``2 + 3 * 2 = 8``), so its worst edges have their
normal at 45 degrees; its mirror image ``x -> 1 - x`` is the lattice ``g = 5``, whose worst normal is at
135 degrees.  Per-pixel random sets (Owen-scrambled nets, as ``zsobol`` gives a pixel) have no such
direction.

1. **Sampler level** (always): the plain MSE of the film-position set of ``--spp`` (the shipped rotation
   set's: the lattice, or the film net at 4 and 16 spp) under uniformly random rotation values, on
   straight edges through a random point of the pixel with the normal at each angle, over
   ``independent``'s at the same count; with the set mirrored, the mixture of both orientations (one
   per pixel: the mean of the two), and Owen-scrambled (0,m,2)-nets, a fresh scramble per pixel (powers
   of two).  Lower is better.
2. **Scenes** (``--scene``, repeatable): renders with the default ``vcsampler`` whose requests ``--dims``
   (0 = the film position, then Mitsuba's order of ``next_1d`` / ``next_2d`` requests; 2D ones only)
   have ``x`` mirrored, ``x -> 1 - x`` (mod 1), in every pixel (``all``: the mirrored lattice
   everywhere) or in a hashed half of the pixels (``hash``: a new half per render and request) -- paired
   with the default on the same seeds, ratios of plain and blurred (sigma = 1 px) MSE with 95 %
   intervals (delta method on the paired means; < 1: mirroring helps).

Every sample stays exactly uniform: ``1 - x`` of a uniform ``x`` is uniform, whichever pixels are
mirrored, and the mirror touches no other coordinate.  Mirroring changes a pixel's plain error only by
exchanging the orientations its set favours, so over a scene the mixture's plain MSE is the mean of the
two orientations' (a hedge, never better than the better one); its cost is the arrangement: the masks
were optimised for neighbours of one orientation.

    python eval/lattice_orientation.py --spp 8
    python eval/lattice_orientation.py --spp 8 --scene scenes/heldout/panel_room.xml --seeds 128
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

PLUGIN = "vcsampler_mirror"
ANGLES = tuple(range(0, 180, 15))
MODES = ("all", "hash")


def _edge_mse(sets: np.ndarray, angle_deg: float, rng: np.random.Generator, edges: int) -> float:
    """Mean over ``edges`` straight edges of normal ``angle_deg`` (each through a uniform point of the
    pixel) of the MSE of ``sets`` (``(V, n, 2)`` point sets, one per rotation value) on the pixel's
    covered area; exact areas from a 512^2 midpoint grid."""
    th = math.radians(angle_deg)
    nx, ny = math.cos(th), math.sin(th)
    g = (np.arange(512) + 0.5) / 512
    gx, gy = np.meshgrid(g, g)
    proj = gx * nx + gy * ny
    total = 0.0
    for _ in range(edges):
        px, py = rng.random(2)
        c = px * nx + py * ny
        area = float((proj < c).mean())
        est = (sets[..., 0] * nx + sets[..., 1] * ny < c).mean(axis=1)
        total += float(((est - area) ** 2).mean())
    return total / edges


def film_sets(n: int, values: int = 8192, seed: int = 0) -> dict:
    """``name -> (V, n, 2)`` point sets: the shipped film set of ``n`` under uniformly random rotation values,
    the same mirrored in ``x``, Owen-scrambled nets (a power of two ``n``) and ``independent`` points."""
    from vcsampler.optimize import default_rotations
    from vcsampler.points.scramble import owen_scramble
    from vcsampler.points.sobol import sobol_02
    rng = np.random.default_rng(seed)
    film = default_rotations().get(n).film
    moved = film.sets(rng.random((values, 2)))
    out = {f"shipped ({film.name})": moved, "mirrored": np.stack([(1.0 - moved[..., 0]) % 1.0, moved[..., 1]], -1)}
    if n & (n - 1) == 0:
        base = sobol_02(n)
        out["owen nets"] = np.stack([owen_scramble(base, 12, np.random.default_rng(seed + 1 + i))
                                     for i in range(values // 4)]).astype(np.float64) / 2.0 ** 32
    out["independent"] = rng.random((values, n, 2))
    return out


def edge_error_by_angle(n: int, angles=ANGLES, edges: int = 24, values: int = 8192, seed: int = 0) -> dict:
    """``name -> [ratio per angle]``: each set's edge MSE (:func:`_edge_mse`) over ``independent``'s, with the
    mixture of the two orientations (``"mixed"``, their mean) added.  The same edges for every set."""
    sets = film_sets(n, values, seed)
    mse = {k: [] for k in sets}
    for a in angles:
        for k, s in sets.items():
            mse[k].append(_edge_mse(s, a, np.random.default_rng([seed, int(a)]), edges))
    ind = np.array(mse.pop("independent"))
    out = {k: list(np.array(v) / ind) for k, v in mse.items()}
    shipped = next(k for k in out if k.startswith("shipped"))
    out["mixed"] = list((np.array(out[shipped]) + np.array(out["mirrored"])) / 2)
    return out


def mirror_class(mode: str, dims: tuple[int, ...]):
    """The plain (variant-independent) sampler class: ``vcsampler`` with ``x`` of the 2D requests ``dims``
    mirrored in every pixel (``mode = "all"``) or in a hashed half (``"hash"``)."""
    from vcsampler.samplers import hashing
    from vcsampler.samplers.vcsampler import VCSampler
    if mode not in MODES:
        raise ValueError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")

    class MirrorSampler(VCSampler):
        """vcsampler with ``x -> 1 - x`` on the 2D requests ``DIMS`` (see the module docstring)."""

        PLUGIN = PLUGIN
        MODE, DIMS = mode, tuple(dims)

        def _sample_2d(self):
            request = self._dim
            x, y = VCSampler._sample_2d(self)
            cond = request == 0xFFFFFFFF  # all false
            for d in self.DIMS:
                cond = cond | (request == d)
            if self.MODE == "hash":
                half = hashing.mix32(hashing.combine(self._rkey, self._pixkey) ^ (request * 0x9E3779B9)) >> 31
                cond = cond & (half == 1)
            return self.dr.select(cond, self._ops.u32(0) - x, x), y

    return MirrorSampler


def register(mode: str, dims: tuple[int, ...]) -> str:
    """Register the mirrored sampler under :data:`PLUGIN` in the active (llvm / cuda) variant."""
    from vcsampler.samplers import register_subclass
    return register_subclass(PLUGIN, mirror_class(mode, dims), "lattice_orientation")


def render_scene(scene_arg: str, spp: int, seeds: int, size: int, dims, cache: str, ref_spp: int) -> dict:
    """``mode -> (plain, blurred)`` paired ratios (:func:`.diagnostics.paired_ratio`) of one scene."""
    import mitsuba as mi

    import vcsampler
    from vcsampler.harness import diagnostics, references, sources
    source = sources.scene_source(scene_arg, size, mi.variant())
    ref, _ = references.cached_reference(cache, source, ref_spp)
    vcsampler.register()

    def run(name):
        ms = diagnostics.measure_renders(source, {"type": name, "sample_count": spp}, spp, seeds, ref, cache)
        return np.array([(m["mse"], m["mse_blur1"]) for m in ms])

    base = run("vcsampler")
    out = {}
    for mode in MODES:
        v = run(register(mode, tuple(dims)))
        out[mode] = (diagnostics.paired_ratio(v[:, 0], base[:, 0]), diagnostics.paired_ratio(v[:, 1], base[:, 1]))
    return out


def main(argv=None) -> dict:
    from vcsampler.harness import diagnostics
    from vcsampler.validation import arg_int
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spp", type=arg_int(2, 256), default=8, help="sample count (default 8)")
    ap.add_argument("--edges", type=arg_int(1, 4096), default=24, help="edges per angle (default 24)")
    ap.add_argument("--scene", action="append", default=[], help="built-in scene name or scene file (repeatable)")
    ap.add_argument("--dims", default="0", help="2D requests to mirror, comma-separated (default 0: the film)")
    diagnostics.add_render_options(ap, cache="out/orientation_cache")
    args = ap.parse_args(argv)
    try:
        dims = tuple(int(d) for d in args.dims.split(","))
    except ValueError:
        ap.error(f"--dims must be comma-separated request indices such as '0' or '0,3', got {args.dims!r}")
    if any(d < 0 for d in dims):
        ap.error(f"--dims must be request indices >= 0, got {args.dims!r}")
    table = edge_error_by_angle(args.spp, edges=args.edges)
    print(f"plain MSE on straight edges over independent's, {args.spp} spp, by the angle of the edge's normal")
    print("| set | " + " | ".join(f"{a}" for a in ANGLES) + " | mean |")
    print("|---|" + "---|" * (len(ANGLES) + 1))
    for k, v in table.items():
        print(f"| {k} | " + " | ".join(f"{x:.3f}" for x in v) + f" | {np.mean(v):.3f} |")
    scenes_out = {}
    if args.scene:
        import mitsuba as mi
        mi.set_variant("llvm_ad_rgb")
        print(f"\nrequests {args.dims} mirrored, {args.spp} spp, {args.size} px, {args.seeds} seeds; "
              "mirrored / default")
        print("| scene | all: MSE | all: blurred 1 px | hash: MSE | hash: blurred 1 px |")
        print("|---|---|---|---|---|")
        for s in args.scene:
            r = scenes_out[s] = render_scene(s, args.spp, args.seeds, args.size, dims, args.cache, args.ref_spp)
            cells = [f"{c[0]:.3f} [{c[1]:.3f}, {c[2]:.3f}]" for m in MODES for c in r[m]]
            print(f"| {Path(s).stem} | " + " | ".join(cells) + " |", flush=True)
    return {"angles": table, "scenes": scenes_out}


if __name__ == "__main__":
    main()
