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
    "The report checks every (scene, sampler, count) for bias: the mean of its renders over the seeds "
    "against the reference, beyond the noise of both (more --seeds, more power). "
    "The report also gets the sampler test battery of every entry (--no-battery to skip) and, with the "
    "envmap scene, the environment-lighting section of eval/envlights.py (--no-envlights to skip). "
    "--scene FILE.xml benchmarks any Mitsuba 3 scene file (repeatable; -D key=value for its parameters, "
    "--size W H and --crop X Y W H for its film, --reference for a reference of your own). With pyoidn "
    "installed (pip install -e '.[denoise]') every render is also measured after Intel Open Image Denoise. "
    "--dask ADDRESS runs the renders on a Dask distributed cluster whose workers share the cache folder.")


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
    p.add_argument("--scenes", default=None,
                   help="comma-separated built-in scenes (default: all seven -- cornell, envmap, dof_motion, "
                        "soft_shadow, textured_light, bokeh, room -- unless --scene is given)")
    p.add_argument("--scene", action="append", default=None, metavar="FILE.xml",
                   help="a Mitsuba 3 scene file to benchmark, any integrator (repeatable; a built-in scene name "
                        "works too); relative paths in it resolve against its folder")
    p.add_argument("-D", dest="defines", action="append", default=[], metavar="KEY=VALUE",
                   help="a $KEY parameter of the --scene files, as mitsuba -D (repeatable; every file must use it)")
    p.add_argument("--crop", type=int, nargs=4, default=None, metavar=("X", "Y", "W", "H"),
                   help="render only this window of the --scene files' film (pixels of the film after --size)")
    p.add_argument("--reference", action="append", default=None, metavar="FILE.exr",
                   help="use this RGB OpenEXR image as the reference of a --scene file instead of rendering one "
                        "(repeatable: the k-th goes with the k-th --scene file)")
    p.add_argument("--samplers", default=None,
                   help="samplers, comma separated, each 'name' or 'name:key=value,...', or a JSON object or "
                        "array of objects (default: every available sampler, vcsampler once per base-set "
                        "pattern)")
    p.add_argument("--spp", default=None,
                   help="comma-separated requested sample counts (default: 1,2,4,...,256; quick: 1,4,16,64)")
    p.add_argument("--seeds", type=int, default=None, help="number of seeds 0..K-1 (default: 8)")
    p.add_argument("--size", type=int, nargs="+", default=None, metavar="N",
                   help="film size in pixels: N (built-in scenes N x N; --scene files N wide, the height keeping "
                        "the film's aspect ratio) or W H (--scene files only) (default: 128; quick: 64)")
    p.add_argument("--ref-spp", type=int, default=None,
                   help="reference samples per pixel (default: 16384; quick: 4096)")
    p.add_argument("--ref-sampler", default=None,
                   help="sampler of the rendered references, 'name' or 'name:key=value,...' (default: multijitter)")
    p.add_argument("--ref-batches", type=int, default=None,
                   help="independent batches of each reference, for its error estimate (default: 4)")
    p.add_argument("--dask", default=None, metavar="ADDRESS",
                   help="run the references and renders as tasks on this Dask scheduler (e.g. tcp://host:8786); "
                        "the cache folder must be shared by the workers (default: local processes)")
    p.add_argument("--no-denoise", action="store_true",
                   help="leave out the MSE after Intel Open Image Denoise (measured when pyoidn is installed)")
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
    """The :class:`~vcsampler.harness.runner.EvalConfig` of the parsed arguments (the scene files are
    checked by :func:`~vcsampler.harness.runner.scene_sources`, which :func:`run` calls next)."""
    import os
    from pathlib import Path

    from ..harness import denoise, entries, references, runner, scenes, sources
    base = runner.QUICK if args.quick else runner.FULL
    from ..io import check_output_dir
    from ..samplers.spec import parse_samplers
    if args.output is None:
        raise ValueError("-o/--output: give the output folder of the report")
    check_output_dir(args.output, "-o/--output")
    if args.cache:
        check_output_dir(args.cache, "--cache")
    check_jobs(args.jobs)
    builtin = list(args.scenes.replace(",", " ").split()) if args.scenes else ([] if args.scene else
                                                                                  list(scenes.SCENES))
    files = []
    for s in args.scene or []:
        if s in scenes.SCENES and not Path(s).exists():
            builtin.append(s)
        else:
            files.append(s)
    sc = tuple(dict.fromkeys(builtin))
    for s in sc:
        scenes.check_scene(s)
    size, film = _size(args.size, base["size"], bool(sc))
    defines = sources.parse_defines(args.defines)
    if (defines or args.crop or args.reference) and not files:
        raise ValueError("-D, --crop and --reference apply to --scene files; no --scene file was given")
    if args.crop and sc:
        raise ValueError(f"--crop applies to --scene files, not to the built-in scenes ({', '.join(sc)}); "
                         f"evaluate those in a run of their own")
    refs = list(args.reference or [])
    if refs and len(refs) != len(files):
        raise ValueError(f"--reference must be given once per --scene file ({len(files)}), got {len(refs)}")
    specs = tuple(sources.SceneSpec(path=f, params=defines, film=film, crop=tuple(args.crop) if args.crop else None,
                                    reference=refs[i] if refs else None) for i, f in enumerate(files))
    spp = tuple(_int_list(args.spp)) if args.spp else tuple(base["spp"])
    try:  # before the samplers are asked about these counts
        runner.check_spp(spp)
    except ValueError as exc:
        raise ValueError(_option_message(str(exc))) from None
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
            try:  # an entry that does not load at every count asked for (a broken plugin, a net at 3 spp)
                runner.used_counts(e, spp)  # is left out and named in the report
                samplers.append(e)
            except runner.EntryLoadError as exc:
                missing.append(f"{e} (does not load at {exc.spp} spp: {exc.reason[:200]})")
        samplers = tuple(samplers)
    ref_sampler = entries.REFERENCE_SAMPLER
    if args.ref_sampler:
        try:
            (ref_sampler,) = parse_samplers(args.ref_sampler)
        except ValueError as exc:
            raise ValueError(f"--ref-sampler: give one sampler ({exc})") from None
        if entries.plugin_name(ref_sampler) not in avail:
            raise ValueError(f"--ref-sampler: plugin {entries.plugin_name(ref_sampler)!r} is not available "
                             f"(available: {', '.join(sorted(avail))})")
    ref_spp = args.ref_spp if args.ref_spp is not None else base["ref_spp"]
    ref_batches = args.ref_batches if args.ref_batches is not None else references.DEFAULT_BATCHES
    if isinstance(ref_spp, int) and isinstance(ref_batches, int) and ref_spp >= 1 and ref_batches >= 2:
        per = references.batch_spp(ref_spp, ref_batches)
        try:  # its options and the count of one batch, checked by the plugin before any work
            runner.used_counts(ref_sampler, (per,))
        except ValueError as exc:
            raise ValueError(f"--ref-sampler: {exc} (one batch of --ref-spp {ref_spp} / --ref-batches "
                             f"{ref_batches})") from None
    jobs = args.jobs if args.jobs is not None else max(1, min(4, os.cpu_count() or 1))
    cache = args.cache or str(Path(args.output) / "cache")
    try:
        cfg = runner.EvalConfig(
            scenes=sc, scene_files=specs, samplers=samplers,
            spp=spp,
            seeds=args.seeds if args.seeds is not None else base["seeds"],
            size=size, ref_spp=ref_spp, ref_batches=ref_batches,
            ref_sampler=ref_sampler, out=str(args.output), cache=cache, jobs=jobs, quick=bool(args.quick),
            progress=not args.no_progress,
            extra={"missing_samplers": missing, "denoise_off": bool(args.no_denoise)},
            battery=not args.no_battery, envlights=not args.no_envlights,
            denoise=(not args.no_denoise) and denoise.available(), dask=args.dask)
    except ValueError as exc:  # EvalConfig names its fields; the command line names its options
        raise ValueError(_option_message(str(exc))) from None
    return cfg


#: EvalConfig's field names (the start of its messages) -> the options that set them
OPTION_OF = {"seeds": "--seeds", "ref_spp": "--ref-spp", "ref_batches": "--ref-batches", "jobs": "-j/--jobs",
             "samplers": "--samplers", "spp": "--spp", "size (pixels)": "--size"}


def _option_message(message: str) -> str:
    from . import option_message
    return option_message(message, OPTION_OF)


def _size(values, default: int, builtin: bool) -> tuple[int, tuple | None]:
    """``--size`` -> ``(harness size, film (W, H) of the scene files or None)``."""
    if values is None:
        return default, None
    try:
        return _checked_size(values, builtin)
    except ValueError as exc:
        raise ValueError(_option_message(str(exc))) from None


def _checked_size(values, builtin: bool) -> tuple[int, tuple | None]:
    from ..harness import scenes
    if len(values) == 1:
        return scenes.check_size(values[0]), None
    if len(values) != 2:
        raise ValueError(f"--size must be N or W H, got {len(values)} numbers")
    w, h = (scenes.check_size(v) for v in values)
    if builtin and w != h:
        raise ValueError(f"--size {w} {h}: the built-in scenes are square; give --size N, or only --scene files")
    return w, (w, h)


def run(args) -> int:
    from ..harness import pipeline, runner
    from ..variants import variant
    variant(args.variant)
    cfg = config_from_args(args)
    srcs = runner.scene_sources(cfg)  # every scene file and reference checked (and loaded once) before any work
    where = f"Dask scheduler {cfg.dask}" if cfg.dask else f"{cfg.jobs} jobs"
    films = {f"{f.film[0]}x{f.film[1]}" if f.film else f"{cfg.size} px wide" for f in cfg.scene_files}
    at = ", ".join(sorted(films | ({f"{cfg.size}x{cfg.size}"} if cfg.scenes else set())))
    print(f"vcsampler eval: {len(cfg.scenes) + len(cfg.scene_files)} scenes x {len(cfg.samplers)} samplers x "
          f"spp {list(cfg.spp)} x {cfg.seeds} seeds at {at}, {where}; "
          f"denoiser {'on' if cfg.denoise else 'off'}; cache {cfg.cache}")
    data, path = pipeline.evaluate(cfg, srcs)
    print(f"vcsampler eval: {data['rendered']} renders in {data['wall_s']:.0f} s; report: {path}")
    print(f"vcsampler eval: {bias_line(data['bias'])}")
    return 0


def bias_line(results: dict) -> str:
    """One line on the bias check (:func:`vcsampler.harness.report.bias_results`, ``data["bias"]`` of
    :func:`vcsampler.harness.pipeline.evaluate`): how many cells were
    checked, which samplers have biased ones."""
    checked = [(k, r) for k, r in results.items() if r is not None]
    flagged: dict = {}
    for (_, sampler, _), r in checked:
        if r["biased"]:
            flagged[sampler] = flagged.get(sampler, 0) + 1
    if not checked:
        return "bias check: no cell could be checked"
    if not flagged:
        return f"bias check: no biased cell among {len(checked)}"
    return (f"bias check: biased cells among {len(checked)} -- "
            + ", ".join(f"{s} {n}" for s, n in sorted(flagged.items())) + " (report section 'Bias check')")
