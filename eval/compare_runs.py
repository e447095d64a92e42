"""Compare two harness runs of the same scenes: the ratio of each cell's mean error, run B over run A.

Reads the ``measurements.csv`` of two ``vcsampler eval`` output folders (one row per render) and, for
every (scene, sampler, sample count) present in both, prints the ratio of the mean of a metric over
the seeds (B / A) with its 95 % interval (delta method on the log ratio, Welch degrees of freedom:
:func:`vcsampler.harness.metrics.ratio_ci`; the two runs' renders are independent), then per sampler
the geometric mean over the cells with an interval from the cells' delta-method variances (log scale,
cells independent).  For a change of code whose renders are new draws of the same distribution
(another hash, another seed map) the intervals say how far the runs' seeds can move the means.  The code
versions are told apart by the ``code`` column, so run each version into a folder of its own:

    vcsampler eval -o out/A --scene scenes/heldout/fog.xml --size 64 --spp 4,16 --seeds 24 ...
    # (check out the other version)
    vcsampler eval -o out/B ...same options...
    python eval/compare_runs.py out/A out/B [--metric mse_blur1] [--samplers vcsampler]

``--entries X,Y`` compares entry ``Y`` of run B with entry ``X`` of run A instead, cell by (scene,
count); with one folder, two entries of the same run -- ``python eval/compare_runs.py out/A --entries
vcsampler,multijitter`` prints ``multijitter`` / ``vcsampler``.  The interval treats the two entries'
renders as independent: right for two samplers (their seeds give independent constructions),
conservative for two option sets of one sampler that share its random offsets (positively correlated).
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
from collections import defaultdict
from pathlib import Path


def read_runs(folder: Path, metric: str) -> dict:
    """``{(scene, sampler, spp): [metric per seed]}`` of one run's ``measurements.csv``."""
    path = Path(folder) / "measurements.csv"
    if not path.is_file():
        raise SystemExit(f"compare_runs: {path} does not exist (give a vcsampler eval output folder)")
    cells = defaultdict(list)
    with path.open(newline="") as f:
        for row in csv.DictReader(f):
            if metric not in row:
                raise SystemExit(f"compare_runs: --metric {metric!r} is not a column of {path}")
            value = row[metric]
            if value not in ("", "nan"):
                cells[(row["scene"], row["sampler"], int(row["spp"]))].append(float(value))
    return cells


def entry_cells(cells: dict, entry: str, label: str) -> dict:
    """The cells of sampler ``entry`` re-keyed ``(scene, label, spp)``: two entries made comparable."""
    return {(scene, label, spp): v for (scene, name, spp), v in cells.items() if name == entry}


def compare(a: dict, b: dict, samplers=None) -> tuple[list, dict]:
    """Per-cell ``(key, ratio, low, high)`` of B over A, and per sampler ``(geomean, low, high, cells)``:
    the mean of the cells' log ratios with the normal interval of its standard error, from each cell's
    delta-method variance (:func:`vcsampler.harness.metrics.log_ratio`)."""
    from vcsampler.harness.metrics import log_ratio, log_ratio_interval
    rows, logs = [], defaultdict(list)
    for key in sorted(set(a) & set(b)):
        if samplers and key[1] not in samplers:
            continue
        lr, var, dof = log_ratio(b[key], a[key])
        r, lo, hi = log_ratio_interval(lr, var, dof)
        if not (r > 0 and lo > 0):
            continue
        rows.append((key, r, lo, hi))
        logs[key[1]].append((lr, math.sqrt(var)))
    summary = {}
    for name, v in logs.items():
        m = sum(x for x, _ in v) / len(v)
        se = math.sqrt(sum(s * s for _, s in v)) / len(v)
        summary[name] = (math.exp(m), math.exp(m - 1.96 * se), math.exp(m + 1.96 * se), len(v))
    return rows, summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_a", type=Path, help="output folder of the first run (the baseline)")
    ap.add_argument("run_b", type=Path, nargs="?", help="output folder of the second run (default: run_a)")
    ap.add_argument("--metric", default="mse_blur1", help="a column of measurements.csv (default: mse_blur1)")
    ap.add_argument("--samplers", default="", help="comma-separated sampler entries to compare (default: all)")
    ap.add_argument("--entries", default="", metavar="X,Y",
                    help="compare entry Y of run B with entry X of run A (one folder: two entries of one run)")
    args = ap.parse_args(argv)
    samplers = {s for s in args.samplers.split(",") if s}
    a = read_runs(args.run_a, args.metric)
    b = read_runs(args.run_b, args.metric) if args.run_b is not None else a
    if args.entries:
        pair = args.entries.split(",")
        if len(pair) != 2 or not all(pair):
            raise SystemExit(f"compare_runs: --entries must be two sampler entries X,Y, got {args.entries!r}")
        label = f"{pair[1]} / {pair[0]}"
        a, b, samplers = entry_cells(a, pair[0], label), entry_cells(b, pair[1], label), set()
    elif args.run_b is None:
        raise SystemExit("compare_runs: give two output folders, or one with --entries X,Y")
    rows, summary = compare(a, b, samplers)
    if not rows:
        print("compare_runs: no (scene, sampler, spp) cell is in both runs", file=sys.stderr)
        return 1
    what = f"{label} ({args.run_b or args.run_a} / {args.run_a})" if args.entries else "run B / run A"
    print(f"{args.metric}: {what}, mean over seeds, 95 % interval")
    print(f"{'scene':18s} {'sampler':28s} {'spp':>4s}  {'B/A':>6s}  interval")
    for (scene, name, spp), r, lo, hi in rows:
        print(f"{scene:18s} {name:28s} {spp:4d}  {r:6.3f}  [{lo:.3f}, {hi:.3f}]")
    print("\ngeometric mean over the cells (log-scale interval, cells independent)")
    for name, (g, lo, hi, n) in sorted(summary.items()):
        print(f"{name:28s} {g:6.3f}  [{lo:.3f}, {hi:.3f}]  ({n} cells)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
