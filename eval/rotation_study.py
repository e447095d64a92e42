"""What each step of the optimised rotation masks contributes, measured by the harness.

Variants of the ``vcsampler`` plugin (each rotation-mask file optimised here for the counts studied,
with the shipped configuration except for the one change):

* ``rank mask``      -- ``rotations=mask``: two toroidally shifted copies of the void-and-cluster mask;
* ``joint``          -- jointly optimised 2D masks, every mask trained alike (no image-row/column
  edges for the film mask), lattices everywhere;
* ``per-pair``       -- mask 0 trained for the film position (plus row and column image edges);
* ``latin film``     -- + Latin base sets for the film where lattices are degenerate (4 and 6 spp);
* ``film net at 4``  -- + a searched (0,m,2)-net for the film, digitally shifted inside its boxes, where
  the search offers one (4 and 16 spp) and the optimised mask also has the lower held-out blurred
  energy (``net_check``: 4 spp only; the previous version);
* ``shipped``        -- the default: film nets wherever the search offers them (4 and 16 spp);
  dimensions past the four masks reuse masks 1-3 under their own offsets;
* ``nets everywhere`` -- film nets, and every other 2D dimension moves the net too (4 and 16 spp);
* ``filter 2 px``    -- as shipped, but the energy's Gaussian is 2 px instead of 1;
* ``rank mask past 4`` -- as shipped, but dimensions from 4 on read the rank mask (the 0.1 scheme);
* ``net``            -- ``pattern=net``: the rank mask with the (0,m,2)-net base set;

plus ``zsobol`` and ``ldsampler`` for reference.  Runs ``vcsampler eval`` on every harness scene and
prints, per variant, the geometric mean over scenes and counts of its blurred MSE (1 and 2 px) and
MSE relative to ``rank mask``, with a 95 % interval from the per-cell intervals (log scale, cells
independent).  Run: ``python eval/rotation_study.py -o out/rotation-study [--size 64] [--seeds 8]``.
"""
from __future__ import annotations

import argparse
import csv
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

VARIANTS = {  # label -> (TrainingConfig changes or None, extra plugin options)
    "rank mask": (None, "rotations=mask"),
    "joint": ({"axis_steps": 0, "film_latin": False, "nets": "none"}, ""),
    "per-pair": ({"film_latin": False, "nets": "none"}, ""),
    "latin film": ({"nets": "none"}, ""),
    "film net at 4": ({"net_check": True}, ""),
    "shipped": (None, ""),
    "nets everywhere": ({"nets": "all"}, ""),
    "filter 2 px": ({"sigma": 2.0}, ""),
    "rank mask past 4": (None, "optimized_dimensions=4"),
    "net": (None, "pattern=net"),
}
REFERENCE = "rank mask"


def build_files(out: Path, counts, jobs: int) -> dict:
    """{label: sampler entry}, optimising the rotation files of the variants that need one."""
    from vcsampler.optimize import TrainingConfig, load_rotations, optimize_rotations
    entries = {}
    for label, (changes, opts) in VARIANTS.items():
        if changes is None:
            entries[label] = "vcsampler" + (f":{opts}" if opts else "")
            continue
        path = out / f"rotations-{label.replace(' ', '-')}.npz"
        cfg = TrainingConfig(**changes)
        # reused only when it is this variant's file for every asked count (a file of another run's counts
        # would leave the missing counts on the rank-mask fallback without a word)
        fresh = path.exists() and (lambda r: r.config == cfg and set(counts) <= set(r.counts))(load_rotations(path))
        if not fresh:
            print(f"optimising {label} ...", flush=True)
            optimize_rotations(counts, cfg, jobs=jobs, progress=True).save(path)
        entries[label] = f"vcsampler:rotation_masks={path.resolve()}"
    return entries


def summarise(summary_csv: Path, entries: dict, spp) -> None:
    rows = list(csv.DictReader(summary_csv.open()))
    by = {(r["scene"], r["sampler"], int(r["spp"])): r for r in rows}
    scenes = sorted({r["scene"] for r in rows})
    ref = entries[REFERENCE]
    labels = list(entries) + ["zsobol", "ldsampler"]
    specs = dict(entries, zsobol="zsobol", ldsampler="ldsampler")
    print("\n| variant | " + " | ".join(f"{m} / rank mask" for m in ("blur 1 px", "blur 2 px", "MSE")) + " |")
    print("|---|---|---|---|")
    for lab in labels:
        cells = []
        for metric in ("mse_blur1", "mse_blur2", "mse"):
            logs, var = [], []
            for sc in scenes:
                for n in spp:
                    a, b = by.get((sc, specs[lab], n)), by.get((sc, ref, n))
                    if a is None or b is None:
                        continue
                    va, vb = float(a[metric]), float(b[metric])
                    ca, cb = float(a[metric + "_ci95"]), float(b[metric + "_ci95"])
                    logs.append(np.log(va / vb))
                    var.append((ca / 1.96 / va) ** 2 + (cb / 1.96 / vb) ** 2)
            if not logs:
                cells.append("-")
                continue
            m, se = np.mean(logs), np.sqrt(np.sum(var)) / len(logs)
            cells.append(f"{np.exp(m):.3f} [{np.exp(m - 1.96 * se):.3f}, {np.exp(m + 1.96 * se):.3f}] "
                         f"({len(logs)} cells)")
        print(f"| {lab} | " + " | ".join(cells) + " |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="out/rotation-study")
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--spp", default="1,2,4,8,16")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    spp = [int(x) for x in args.spp.split(",")]
    entries = build_files(out, spp, args.jobs)
    samplers = list(entries.values()) + ["zsobol", "ldsampler"]
    cmd = [sys.executable, "-m", "vcsampler", "eval", "-o", str(out / "eval"), "--size", str(args.size),
           "--seeds", str(args.seeds), "--spp", args.spp, "--samplers", " ".join(samplers), "--no-battery",
           "--no-envlights", "-j", str(args.jobs)]
    print(" ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)
    summarise(out / "eval" / "summary.csv", entries, spp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
