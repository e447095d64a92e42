"""Run the sampler battery (``vcsampler check``) on every sampler and print docs/check.md's numbers.

Usage: ``python scripts/check_samplers.py [--samplers a,b,...] [--seeds 200] [--out DIR]``

Each sampler runs in its own ``python -m vcsampler check`` process (so that a sampler crashing the
interpreter is reported, not fatal), writing JSON; this script then prints

* the battery table of every sampler and one summary table (a column per sampler),
* the known answer: ``E[1(u0 < 1/2) 1(u2 < 1/2)]`` with its z-score per sampler, the per-seed spread,
  and the detection power of the test configuration (40 seeds, tests/test_check.py) and of the run,
* wall-clock timings per sampler (the run's own and the process's, Mitsuba start-up included).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vcsampler.samplers import BUILTIN, PLUGINS  # noqa: E402


def main(argv=None) -> int:
    from vcsampler.validation import arg_int
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samplers", default=",".join((*BUILTIN, *PLUGINS)))
    ap.add_argument("--seeds", type=arg_int(4), default=200)
    ap.add_argument("--spp", type=arg_int(1, 1 << 16), default=16)
    ap.add_argument("--dims", type=arg_int(4, 64), default=16)
    ap.add_argument("--out", default=None, help="directory for the JSON files (default: a temporary one)")
    args = ap.parse_args(argv)

    from vcsampler.check import ALPHA, BatteryReport, detection_power, summary_markdown

    out = Path(args.out or tempfile.mkdtemp(prefix="vcsampler-check-"))
    out.mkdir(parents=True, exist_ok=True)
    reports, problems, walls = [], {}, {}
    for name in [s for s in args.samplers.split(",") if s]:
        path = out / f"{name}.json"
        if path.exists():
            path.unlink()
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "vcsampler", "check", "--sampler", name,
                               "--spp", str(args.spp), "--dims", str(args.dims), "--seeds", str(args.seeds),
                               "--json", str(path)], capture_output=True, text=True,
                              env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=600)
        walls[name] = time.perf_counter() - t0
        if proc.returncode not in (0, 1) or not path.exists():
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or [""]
            why = f"signal {-proc.returncode}" if proc.returncode < 0 else f"exit {proc.returncode}"
            problems[name] = f"{why}: {tail[0][:200]}"
            continue
        reports.append(BatteryReport.from_dict(json.loads(path.read_text())))

    for rep in reports:
        print(rep.format_table())
        print()
    print("## summary\n")
    print(summary_markdown(reports))
    for name, why in problems.items():
        print(f"\n{name}: no result ({why})")

    print("\n## known answer: E[1(u0<1/2) 1(u2<1/2)], pair (0,2)\n")
    print("| sampler | spp used | E | E - 1/4 | z | per-seed sd | status | power (40 seeds) | power (this run) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for rep in reports:
        q = [r for r in rep.results if r.family == "pair-quadrant" and r.subject == "dims 0,2"][0]
        sd = q.details.get("sd_seed", 0.0)
        delta = q.statistic - 0.25
        m = rep.family_size
        if sd > 0:
            p40 = detection_power(delta, sd, 40, m, ALPHA)
            prun = detection_power(delta, sd, q.details.get("seeds", args.seeds), m, ALPHA)
        else:
            p40 = prun = float("nan")
        print(f"| {rep.sampler} | {rep.params.get('spp')} | {q.statistic:.4f} | {delta:+.4f} | "
              f"{q.details.get('z', float('nan')):.1f} | {sd:.4f} | {q.status} | {p40:.4f} | {prun:.4f} |")

    print("\n## timings (seconds; the battery's own, then the whole process with Mitsuba start-up)\n")
    print("| sampler | load | draw | contract+1spp | statistics | total | process |")
    print("|---|---|---|---|---|---|---|")
    for rep in reports:
        t = rep.timings
        print(f"| {rep.sampler} | " + " | ".join(f"{t.get(k, float('nan')):.2f}" for k in
                                                ("load", "draw", "contract+1spp", "statistics", "total"))
              + f" | {walls[rep.sampler]:.2f} |")
    print(f"\nJSON files in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
