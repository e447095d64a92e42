"""The evaluation as one pipeline: render -> sections -> report (what ``vcsampler eval`` runs).

1. :func:`.runner.run` -- references, then every (scene, sampler entry, spp, seed) render, cached.
2. :func:`.sections.compute` -- the report's extra sections: the sampler test battery of every entry
   and the environment-lighting measurements (spawned workers, cached).
3. :func:`.report.write_report` -- ``report.md``, the CSVs and the plots, with the bias check
   (:func:`.report.bias_results`) computed once and kept in the data as ``"bias"``.
"""
from __future__ import annotations

from pathlib import Path

from . import report, runner, sections


def evaluate(cfg: runner.EvalConfig, srcs=None) -> tuple[dict, Path]:
    """Run the three stages for ``cfg``; returns the collected data and the path of ``report.md``.
    ``srcs``: :func:`.runner.scene_sources` of ``cfg`` where the caller has checked them already."""
    data = runner.run(cfg, srcs)
    data["sections"] = sections.compute(cfg)
    data["bias"] = report.bias_results(data)
    return data, report.write_report(data, cfg.out, progress=cfg.progress, checked=data["bias"])
