"""``vcsampler eval``: render the test scenes with every sampler and write the evaluation report."""
from __future__ import annotations

from . import add_jobs, add_output, add_variant, check_jobs

HELP = "evaluate the samplers on the test scenes: convergence, blurred error, error spectra -> report"
DESCRIPTION = (
    "Render the harness's test scenes with every sampler at a ladder of sample counts and seeds, "
    "against cached converged references, and write DIR/report.md (with PNG plots), "
    "DIR/measurements.csv (every render) and DIR/summary.csv. Renders are cached (DIR/cache by "
    "default): a re-run resumes. --quick: 64x64 films, spp 1/4/16/64, 8 seeds, 4096-spp references "
    "(a few minutes on 2 cores). Default (full): 128x128, spp 1..256, 8 seeds, 16384-spp references. "
    "The report also gets the sampler test battery of every entry (--no-battery to skip) and, with the "
    "envmap scene, the environment-lighting section of eval/envlights.py (--no-envlights to skip).")


def _int_list(text: str) -> list[int]:
    try:
        vals = [int(t) for t in text.replace(",", " ").split()]
    except ValueError:
        raise ValueError(f"--spp must be a comma-separated list of integers, got {text!r}") from None
    if not vals:
        raise ValueError("--spp must name at least one sample count")
    return vals


def add_arguments(p) -> None:
    add_output(p, "output folder of the report (required)", metavar="DIR", deprecated=("--out",))
    p.add_argument("--scenes", default=None, help="comma-separated scenes (default: all four)")
    p.add_argument("--samplers", default=None,
                   help="samplers, comma separated, each 'name' or 'name:key=value,...', or a JSON object or "
                        "array of objects (default: every available sampler, vcsampler once per base-set "
                        "pattern)")
    p.add_argument("--spp", default=None,
                   help="comma-separated requested sample counts (default: 1,2,4,...,256; quick: 1,4,16,64)")
    p.add_argument("--seeds", type=int, default=None, help="number of seeds 0..K-1 (default: 8)")
    p.add_argument("--size", type=int, default=None,
                   help="film width and height in pixels (default: 128; quick: 64)")
    p.add_argument("--ref-spp", type=int, default=None,
                   help="reference samples per pixel (default: 16384; quick: 4096)")
    add_jobs(p, "parallel worker processes (default: CPU count, at most 4)")
    add_variant(p)
    p.add_argument("--cache", default=None, help="render/reference cache folder (default: DIR/cache)")
    p.add_argument("--quick", action="store_true", help="the small, fast evaluation (a few minutes)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-battery", action="store_true",
                   help="leave out the report's sampler test battery table (vcsampler check on every "
                        "entry: 200 seeds; quick: 60)")
    p.add_argument("--no-envlights", action="store_true",
                   help="leave out the report's environment-lighting section (dither-array light sets "
                        "vs baselines, run when the envmap scene is evaluated)")


def config_from_args(args):
    """The :class:`~vcsampler.harness.runner.EvalConfig` of the parsed arguments."""
    import os
    from pathlib import Path

    from ..harness import entries, runner, scenes
    base = runner.QUICK if args.quick else runner.FULL
    from ..io import check_output_dir
    from ..samplers.spec import parse_samplers
    if args.output is None:
        raise ValueError("-o/--output: give the output folder of the report")
    check_output_dir(args.output, "-o/--output")
    if args.cache:
        check_output_dir(args.cache, "--cache")
    check_jobs(args.jobs)
    sc = tuple(t for t in args.scenes.replace(",", " ").split()) if args.scenes else scenes.SCENES
    for s in sc:
        scenes.check_scene(s)
    spp = tuple(_int_list(args.spp)) if args.spp else tuple(base["spp"])
    avail = entries.available_plugins()
    if args.samplers:
        try:
            samplers = tuple(parse_samplers(args.samplers))
        except ValueError as exc:
            raise ValueError(f"--samplers: {exc}") from None
        for e in samplers:
            if entries.plugin_name(e) not in avail:
                raise ValueError(f"--samplers: plugin {entries.plugin_name(e)!r} is not available "
                                 f"(available: {', '.join(sorted(avail))})")
            try:  # every option and sample count is checked by the plugin itself, before any render
                runner.used_counts(e, spp)
            except ValueError as exc:
                raise ValueError(f"--samplers: {exc}") from None
        missing = []
    else:
        missing = [f"{n} (plugin not registered)" for n in entries.BUILTIN + entries.PEERS if n not in avail]
        samplers = []
        for e in entries.default_entries(avail):
            try:  # an entry that does not load (e.g. a broken plugin) is left out and named in the report
                runner.used_counts(e, (1, 4))
                samplers.append(e)
            except ValueError as exc:
                missing.append(f"{e} (does not load: {str(exc).splitlines()[-1][:160]})")
        samplers = tuple(samplers)
    jobs = args.jobs if args.jobs is not None else max(1, min(4, os.cpu_count() or 1))
    cache = args.cache or str(Path(args.output) / "cache")
    return runner.EvalConfig(
        scenes=sc, samplers=samplers,
        spp=spp,
        seeds=args.seeds if args.seeds is not None else base["seeds"],
        size=args.size if args.size is not None else base["size"],
        ref_spp=args.ref_spp if args.ref_spp is not None else base["ref_spp"],
        out=str(args.output), cache=cache, jobs=jobs, quick=bool(args.quick),
        progress=not args.no_progress, extra={"missing_samplers": missing},
        battery=not args.no_battery, envlights=not args.no_envlights)


def run(args) -> int:
    from ..harness import pipeline
    from ..variants import variant
    variant(args.variant)
    cfg = config_from_args(args)
    print(f"vcsampler eval: {len(cfg.scenes)} scenes x {len(cfg.samplers)} samplers x spp {list(cfg.spp)} "
          f"x {cfg.seeds} seeds at {cfg.size}px, {cfg.jobs} jobs; cache {cfg.cache}")
    data, path = pipeline.evaluate(cfg)
    print(f"vcsampler eval: {data['rendered']} renders in {data['wall_s']:.0f} s; report: {path}")
    return 0
