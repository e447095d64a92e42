"""Measure the evaluation harness's targets: wall times and the Dask LocalCluster equality.

``python eval/bench_eval.py -o out/bench_eval`` runs, each on a fresh cache under the output folder:

1. ``vcsampler eval --quick`` on each example scene file at 64x64 px (``--size 64 64``), end to end
   (references, renders with the denoiser measures when pyoidn is installed, battery, report);
2. ``vcsampler eval --quick`` on the built-in scenes (the quick evaluation), end to end, and checks
   that each scene table, the verdict table and both CSVs have the denoised-MSE columns;
3. the renders of (1)'s first scene through a 2-worker ``distributed.LocalCluster`` on a fresh cache:
   the same records (every measure, to the bit) and the same cache files as the local run, then once
   more on the local run's cache, which must render nothing.

It prints one line per measurement and writes them to ``OUT/bench_eval.json``.  ``--skip-quick``
leaves out (2) (the longest).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SCENES = ("textured_torus.xml", "glossy_envmap.xml")


def timed_eval(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "vcsampler", "eval", "--no-progress", *args], check=True, cwd=ROOT)
    return time.perf_counter() - t0


def _measures(data):
    return {(r["scene"], r["sampler"], r["spp"], r["seed"]): {k: v for k, v in r.items() if k != "time_s"}
            for r in data["records"]}


def _cache_files(cache):
    return sorted(str(p.relative_to(cache)) for p in Path(cache).rglob("*")
                  if p.is_file() and not p.name.endswith(".lock") and "battery" not in p.parts)


def cluster_check(out: Path, scene: str) -> dict:
    """(3): the LocalCluster run against the local run of :func:`main`'s first scene."""
    from distributed import Client, LocalCluster

    from vcsampler.cli import build_parser
    from vcsampler.cli.evaluate import config_from_args
    from vcsampler.harness import runner
    local_dir = out / scene.replace(".xml", "")
    args = build_parser()[0].parse_args(["eval", "--quick", "--scene", str(ROOT / "scenes" / scene), "--size", "64",
                                      "64", "-o", str(local_dir), "--no-progress"])
    cfg = config_from_args(args)
    local = runner.collect(cfg)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cl, Client(cl) as client:
        fresh = dict(cfg.__dict__, cache=str(out / "cluster_cache"), dask=client.scheduler.address)
        t0 = time.perf_counter()
        remote = runner.run(runner.EvalConfig(**fresh))
        wall = time.perf_counter() - t0
        again = runner.run(runner.EvalConfig(**dict(cfg.__dict__, dask=client.scheduler.address)))
    return {"cluster_renders": remote["rendered"], "cluster_wall_s": round(wall, 1),
            "records": len(remote["records"]),
            "same_measures": _measures(remote) == _measures(local),
            "same_cache_files": _cache_files(out / "cluster_cache") == _cache_files(cfg.cache),
            "rerun_on_local_cache_renders": again["rendered"]}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.add_argument("--skip-quick", action="store_true", help="leave out the built-in quick evaluation")
    a = p.parse_args(argv)
    out = Path(a.output)
    out.mkdir(parents=True, exist_ok=True)
    from vcsampler.harness import denoise
    res = {"pyoidn": denoise.version()}
    for scene in SCENES:
        d = out / scene.replace(".xml", "")
        res[f"{scene} --quick --size 64 64 wall_s"] = round(timed_eval(
            ["--quick", "--scene", f"scenes/{scene}", "--size", "64", "64", "-o", str(d)]), 1)
        print(json.dumps({k: v for k, v in res.items() if scene in k}), flush=True)
    if not a.skip_quick:
        d = out / "quick"
        res["eval --quick wall_s"] = round(timed_eval(["--quick", "-o", str(d)]), 1)
        text = (d / "report.md").read_text()
        tables = text.count("| sampler | spp | MSE ± 95% |")
        res["scene tables"] = tables
        res["scene tables with OIDN columns"] = text.count("| OIDN ± 95% | OIDN+aux ± 95% |")
        res["verdict rows after OIDN+aux"] = text.count("| MSE after OIDN+aux |")
        res["csv columns"] = all("mse_oidn_aux" in (d / f).read_text().splitlines()[0]
                                 for f in ("measurements.csv", "summary.csv"))
        print(json.dumps({k: v for k, v in res.items() if "quick" in k or "OIDN" in k or "csv" in k}), flush=True)
    res.update(cluster_check(out, SCENES[0]))
    print(json.dumps({k: v for k, v in res.items() if "cluster" in k or "same" in k or "rerun" in k}), flush=True)
    (out / "bench_eval.json").write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
