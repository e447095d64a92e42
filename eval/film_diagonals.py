"""Whether the film mask gains from training on diagonal image edges: paired renders over training draws.

The film-position mask (mask 0) is trained on random edges and bumps shared by all pixels and on the
image edges that run along pixel rows and columns (``vcsampler.optimize.integrands.axis_steps``).  A
45-degree image edge is the same sub-pixel integrand along the two diagonals of pixels it crosses, and
the 8-point lattice's weak direction (``eval/lattice_orientation.py``); ``TrainingConfig.diagonal_steps``
(``vcsampler optimize --diagonal-steps N``) adds ``N`` such edges each way to the film mask's training
(``integrands.diagonal_steps``, scored along the diagonals: ``anneal.DIAGONALS``).

This script builds, for each training seed ``0 .. --draws - 1``, the rotation masks of ``--spp`` with
the shipped design and with ``--steps`` diagonal steps (the other masks are the same bits: only the
film mask's training differs; seed 0 of the shipped design is the shipped set), renders every scene
with both on the same render seeds, and prints per scene the ratio new / shipped design of the plain
and blurred (sigma = 1 px) MSE: the geometric mean over the draws of the ratios of the means, with
each draw's blurred ratio, and the geometric mean over the scenes.  A retrained film mask moves
film-dominated scenes from draw to draw (docs/rotations.md), hence several draws; heavy-tailed scenes
(a few pixels of a tiny bright light) move by more than their plain MSE's noise, which the plain ratio
shows (the arrangement cannot change its expectation).

    python eval/film_diagonals.py --spp 8 --scene cornell --scene scenes/heldout/many_lights.xml
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def build(spp: int, steps: int, draws: int, folder: Path, jobs: int = 2, **overrides) -> dict:
    """``(design, seed) -> path``: the rotation files of ``spp`` for the shipped design (``"shipped"``) and
    with ``steps`` diagonal steps (``"diagonals"``), training seeds ``0 .. draws - 1``; ``overrides``:
    further ``TrainingConfig`` fields for both (the tests' small masks; then in the file names too)."""
    from vcsampler.optimize.rotations import TrainingConfig, optimize_rotations
    folder.mkdir(parents=True, exist_ok=True)
    tag = "".join(f"_{k}{v}" for k, v in sorted(overrides.items()))
    out = {}
    for s in range(draws):
        designs = (("shipped", TrainingConfig(seed=s, **overrides), f"shipped{tag}"),
                   ("diagonals", TrainingConfig(seed=s, diagonal_steps=steps, **overrides), f"diagonals{steps}{tag}"))
        for design, cfg, name in designs:
            path = folder / f"{name}_seed{s}_{spp}spp.npz"  # the configuration in the name: reused only for it
            if not path.exists():
                optimize_rotations(counts=(spp,), config=cfg, jobs=jobs).save(path)
            out[design, s] = path
    return out


def compare(scene_arg: str, spp: int, files: dict, draws: int, seeds: int, size: int, cache: str,
            ref_spp: int) -> dict:
    """``{"plain", "blurred", "draws"}``: new / shipped design on one scene (see the module docstring)."""
    import mitsuba as mi

    from vcsampler.harness import diagnostics, references, sources
    source = sources.scene_source(scene_arg, size, mi.variant())
    ref, _ = references.cached_reference(cache, source, ref_spp)
    logs = [[], []]
    for s in range(draws):
        means = {}
        for design in ("shipped", "diagonals"):
            sampler = {"type": "vcsampler", "sample_count": spp, "rotation_masks": str(files[design, s])}
            ms = diagnostics.measure_renders(source, sampler, spp, seeds, ref, cache)
            means[design] = np.array([(m["mse"], m["mse_blur1"]) for m in ms]).mean(axis=0)
        for i in range(2):
            logs[i].append(math.log(means["diagonals"][i] / means["shipped"][i]))
    return {"plain": math.exp(np.mean(logs[0])), "blurred": math.exp(np.mean(logs[1])),
            "draws": [math.exp(x) for x in logs[1]]}


def main(argv=None) -> dict:
    from vcsampler.harness import diagnostics
    from vcsampler.validation import arg_int
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", action="append", required=True, help="built-in scene name or scene file (repeatable)")
    ap.add_argument("--spp", type=arg_int(2, 256), default=8, help="sample count (default 8)")
    ap.add_argument("--steps", type=arg_int(1, 4096), default=48, help="diagonal steps each way (default 48)")
    ap.add_argument("--draws", type=arg_int(1, 16), default=3, help="training seeds per design (default 3)")
    diagnostics.add_render_options(ap, cache="out/diagonals_cache")
    ap.add_argument("--masks", default="out/diagonals_masks", help="folder of the rotation files (kept, reused)")
    args = ap.parse_args(argv)
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    import vcsampler
    vcsampler.register()
    files = build(args.spp, args.steps, args.draws, Path(args.masks))
    print(f"{args.spp} spp, {args.steps} diagonal steps each way, {args.draws} training draws, {args.seeds} seeds, "
          f"{args.size} px; diagonals / shipped design")
    print("| scene | MSE | blurred 1 px | blurred, per draw |")
    print("|---|---|---|---|")
    out = {}
    for s in args.scene:
        r = out[s] = compare(s, args.spp, files, args.draws, args.seeds, args.size, args.cache, args.ref_spp)
        print(f"| {Path(s).stem} | {r['plain']:.3f} | {r['blurred']:.3f} | "
              + ", ".join(f"{x:.3f}" for x in r["draws"]) + " |", flush=True)
    geo = [math.exp(np.mean([math.log(r[k]) for r in out.values()])) for k in ("plain", "blurred")]
    print(f"| geometric mean over {len(out)} scenes | {geo[0]:.3f} | {geo[1]:.3f} | |")
    return out


if __name__ == "__main__":
    main()
