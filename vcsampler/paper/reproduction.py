"""Reproduce the paper's evidence: Table 1 and Figures 1-5, as PNGs plus a markdown report.

Entry point :func:`reproduce` (CLI ``vcsampler paper -o DIR [--quick]``): Table 1 also as
``table1.csv``, and the report records the command line that ran it.  Everything in the report
is computed except the paper's own Table 1 values, shown for comparison
(:data:`~vcsampler.paper.data.PAPER_TABLE1`): Table 1 in :mod:`.data`, the figures in :mod:`.figures`,
``report.md`` in :mod:`.report`.

Table 1 is the relative radius ``rho`` (min nearest-neighbour distance / d_max) of best candidate
(BC), void-and-cluster thresholding (VC, Eq. 5) and BC binned to the mask grid, at the paper's five
counts (the same densities for other mask sizes), over ``instances`` instances: VC instance ``s`` is
the mask of seed ``s`` (the paper built ten masks from different initial patterns), BC instance ``s``
is :func:`vcsampler.best_candidate` with seed ``s`` (prefixes of one progressive run give all five
counts).
"""
from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from ..masks import cached_mask
from ..points import cached_best_candidate
from .data import PaperConfig, table1
from .figures import figure1, figure2, figure3, figures45
from .report import write_report, write_table1_csv


def reproduce(out_dir, cfg: PaperConfig | None = None, *, quick: bool = False, log=print,
              command: str | None = None) -> dict:
    """Compute Table 1 and Figures 1-5 into ``out_dir`` (PNGs, ``table1.csv`` and ``report.md``); returns
    the numbers.  ``command``: the command line to record in the report (``vcsampler paper`` passes its own)."""
    if cfg is None:
        cfg = PaperConfig.quick() if quick else PaperConfig()
    elif quick and not cfg.quick_mode:
        quick_fields = ("instances", "fig2_instances", "exact_max_count", "exact_instances", "quick_mode")
        cfg = replace(cfg, **{k: v for k, v in PaperConfig.quick().__dict__.items() if k in quick_fields})
    cfg = cfg.check()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    timings = {}
    t_all = time.perf_counter()
    counts = cfg.counts()

    t0 = time.perf_counter()
    masks = [cached_mask(cfg.size, cfg.sigma, s, cfg.initial_density) for s in range(cfg.instances)]
    timings[f"masks (sigma {cfg.sigma:.2g}, {cfg.instances})"] = time.perf_counter() - t0
    log(f"masks: {timings[list(timings)[-1]]:.1f} s")

    t0 = time.perf_counter()
    if cfg.jobs > 1 and cfg.instances > 1:
        from ..interrupt import Pool
        with Pool(min(cfg.jobs, cfg.instances)) as pool:
            bcs = list(pool.map(cached_best_candidate, [max(counts)] * cfg.instances, range(cfg.instances),
                                [cfg.candidates] * cfg.instances))
    else:
        bcs = [cached_best_candidate(max(counts), s, cfg.candidates) for s in range(cfg.instances)]
    bc_label = f"best candidate ({cfg.instances} x {max(counts)} points; generated on first use, then cached)"
    timings[bc_label] = time.perf_counter() - t0
    log(f"best candidate: {timings[list(timings)[-1]]:.1f} s")

    t0 = time.perf_counter()
    t = table1(cfg, masks, bcs)
    timings["Table 1"] = time.perf_counter() - t0
    log(f"table 1: {timings['Table 1']:.1f} s")

    files = []
    fig_stats = {}
    t0 = time.perf_counter()
    p, fig_stats["figure1"] = figure1(cfg, masks, bcs, out, log)
    files.append(p)
    timings["Figure 1"] = time.perf_counter() - t0
    log(f"figure 1: {timings['Figure 1']:.1f} s")
    t0 = time.perf_counter()
    p, fig_stats["figure2"] = figure2(cfg, out, log)
    files.append(p)
    timings["Figure 2 (incl. masks)"] = time.perf_counter() - t0
    log(f"figure 2: {timings['Figure 2 (incl. masks)']:.1f} s")
    t0 = time.perf_counter()
    p, fig_stats["figure3"] = figure3(cfg, masks[0], out)
    files.append(p)
    ps, fig_stats["figures45"] = figures45(cfg, masks[0], out)
    files.extend(ps)
    timings["Figures 3-5"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - t_all
    files.append(write_table1_csv(out, t))
    report = write_report(cfg, out, t, fig_stats, timings, files, command)
    log(f"wrote {report} ({timings['total']:.1f} s)")
    return {"config": cfg, "table1": t, "figures": fig_stats, "timings": timings,
            "files": files + [report]}
