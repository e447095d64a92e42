"""Running the evaluation grid: references, then every (scene, sampler, spp, seed) render, cached.

The scenes are *scene sources* (:mod:`.sources`): the built-in procedural scenes and the user's scene
files.  Work is split into *tasks*: one per reference batch, then one per (scene, sampler entry,
sample count) covering all seeds.  They run in a pool of ``jobs`` spawned processes (Mitsuba / Dr.Jit
are not fork-safe; each worker gets ``max(2, cpu_count // jobs)`` Dr.Jit threads: one thread
deadlocks Mitsuba's envmap loading), in this process (``jobs=1``), or on a Dask distributed cluster
(``dask=ADDRESS``, :class:`DaskTasks`; the cache must then be a folder every worker and this process
can read and write).  Every finished render is one ``.npz`` file in the render cache (its measures as
JSON, its radially averaged error spectrum and, for seed 0 at the crop sample counts, the image
itself), written atomically, so an interrupted run resumes where it stopped and a re-run with more
seeds or samplers only renders what is new.

Several runs (local or on a cluster) may share one cache: each task holds a lock file of its own
(:func:`vcsampler.io.file_lock`) while it renders, looks again which seeds are missing once it has
the lock, and renders only those, so two runs never render the same task at once and never write
the same entry twice; the lock dies with its holder, so a killed worker leaves none behind, and
Dask gives a task whose worker was lost to another worker.  Renders are bit-reproducible: the same
task gives the same cached bits in any process or worker (scenes are loaded with ``parallel=False``,
:mod:`.sources`).

Sample counts: ``stratified``, ``multijitter`` and ``orthogonal`` round the count up to a square
and ``ldsampler`` to a power of 4; the runner asks each sampler for its real count first
(:func:`used_counts`), renders each real count once, and records it (``spp``) beside the requested
counts that mapped to it (``spp_requested``).
"""
from __future__ import annotations

import io
import json
import os
import threading
import time
from concurrent.futures import as_completed
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .. import interrupt, samplers
from ..io import atomic_write, file_lock
from ..variants import variant
from . import bias, denoise, entries, metrics, references, scenes, sources

LADDER = (1, 2, 4, 8, 16, 32, 64, 128, 256)
MAX_SPP = 65536
CROP_SPP = (1, 4, 16)
SIGMAS = (1.0, 2.0)
TILING_PERIODS = (16, 32, 64, 128)

QUICK = {"size": 64, "spp": (1, 4, 16, 64), "seeds": 8, "ref_spp": 4096}
FULL = {"size": 128, "spp": LADDER, "seeds": 8, "ref_spp": 16384}
#: how often Dask retries a task that raised (a lost worker is retried by the scheduler on its own)
DASK_RETRIES = 2


@dataclass(frozen=True)
class EvalConfig:
    """What to run.  ``cache`` holds assets, references and renders (default ``out/cache``).

    ``scenes``: built-in scene names; ``scene_files``: :class:`.sources.SceneSpec` of the user's
    scene files (at least one scene in all); ``ref_sampler``: the sampler entry of the rendered
    references; ``denoise``: also record the MSE after OIDN (:mod:`.denoise`, needs ``pyoidn``);
    ``dask``: the address of a Dask scheduler to run the tasks on, or None for local processes.
    """
    scenes: tuple
    samplers: tuple
    spp: tuple
    seeds: int
    size: int
    ref_spp: int
    out: str
    cache: str
    jobs: int = 1
    ref_batches: int = references.DEFAULT_BATCHES
    quick: bool = False
    progress: bool = True
    extra: dict = field(default_factory=dict)
    #: add the sampler test battery / the environment-lighting section (``envmap`` scene only) to the
    #: report (:mod:`.sections`); off by default here, on in ``vcsampler eval`` (``--no-battery``,
    #: ``--no-envlights``).  ``extra["battery_seeds"]`` / ``extra["envlight_settings"]`` override
    #: their settings (tests use tiny ones).
    battery: bool = False
    envlights: bool = False
    scene_files: tuple = ()
    ref_sampler: str = entries.REFERENCE_SAMPLER
    denoise: bool = False
    dask: str | None = None

    def __post_init__(self):
        for s in self.scenes:
            scenes.check_scene(s)
        if not self.scenes and not self.scene_files:
            raise ValueError("scenes must name at least one scene (a built-in scene or a scene file)")
        if len(set(self.scenes)) != len(self.scenes):
            raise ValueError(f"scenes must not repeat a scene, got {list(self.scenes)}")
        for f in self.scene_files:
            if not isinstance(f, sources.SceneSpec):
                raise ValueError(f"scene_files must hold vcsampler.harness.sources.SceneSpec, got {f!r}")
        if not self.samplers:
            raise ValueError("samplers must name at least one sampler entry")
        for e in self.samplers:
            entries.parse_entry(e)
        entries.parse_entry(self.ref_sampler)
        if len(set(self.samplers)) != len(self.samplers):
            raise ValueError(f"samplers must not repeat an entry, got {list(self.samplers)}")
        check_spp(self.spp)
        if not isinstance(self.seeds, int) or not 1 <= self.seeds <= 1000:
            raise ValueError(f"seeds must be an integer in [1, 1000], got {self.seeds!r}")
        scenes.check_size(self.size)
        if not isinstance(self.ref_spp, int) or not 16 <= self.ref_spp <= 1 << 20:
            raise ValueError(f"ref_spp must be an integer in [16, {1 << 20}], got {self.ref_spp!r}")
        if not isinstance(self.jobs, int) or not 1 <= self.jobs <= 64:
            raise ValueError(f"jobs must be an integer in [1, 64], got {self.jobs!r}")
        if not isinstance(self.ref_batches, int) or not 2 <= self.ref_batches <= 256:
            raise ValueError(f"ref_batches must be an integer in [2, 256], got {self.ref_batches!r}")
        if self.denoise and not denoise.available():
            raise ValueError(f"denoise needs pyoidn, which does not load here: {denoise.INSTALL_HINT}")

    @property
    def periods(self) -> tuple:
        return periods_of(self.size)


def periods_of(size: int) -> tuple:
    """The tiling periods checked on a film whose smaller side is ``size`` pixels."""
    return tuple(p for p in TILING_PERIODS if p < size and size % p == 0)


def scene_sources(cfg: EvalConfig) -> list:
    """The scene sources of ``cfg``: the built-in scenes, then the scene files (checked, hashed, and each
    instantiated once: compute them once per run and pass them to :func:`run`, :func:`plan`, :func:`collect`)."""
    var = variant()
    out = [sources.BuiltinScene(name, cfg.size, var) for name in cfg.scenes]
    labels = sources.unique_labels([Path(f.path).stem for f in cfg.scene_files], taken=scenes.SCENES)
    for spec, label in zip(cfg.scene_files, labels):
        out.append(sources.prepare_file(spec, cfg.size, var, label=label))
    for src in out:
        if getattr(src, "reference", None):
            references.check_user_reference(src)
    return out


# --------------------------------------------------------------------------------------------------
# cache paths

def denoise_key(cfg: EvalConfig) -> str:
    """The denoiser's part of the render cache key: ``""`` without it, ``"+oidn<version>"`` with it."""
    return f"+{denoise.tag()}" if cfg.denoise else ""


def render_dir(cache, scene_key: str, ref: str, entry: str, tag: str, dn: str = "") -> Path:
    """Folder of one (scene, reference, entry) in the render cache; ``tag`` = :func:`entries.code_tag`,
    ``ref`` the reference's key, ``dn`` = :func:`denoise_key`."""
    return Path(cache) / "renders" / scene_key / ref / f"{entries.slug(entry)}@{tag}{dn}"


def render_path(cache, scene_key, ref, entry, tag, dn, spp: int, seed: int) -> Path:
    return render_dir(cache, scene_key, ref, entry, tag, dn) / f"spp{spp}_seed{seed}.npz"


def save_render(path: Path, record: dict, spectrum: np.ndarray, image: np.ndarray | None,
                blocks: np.ndarray | None = None) -> None:
    """Store one render's measures (and, for the crops, its image; ``blocks``: the block means of its
    error, :func:`.bias.block_means`) as one compressed ``.npz``, atomically."""
    arrays = {"record": np.array(json.dumps(record)), "spectrum": np.asarray(spectrum, dtype=np.float64)}
    if blocks is not None:
        arrays["blocks"] = np.asarray(blocks, dtype=np.float64)
    if image is not None:
        arrays["image"] = np.asarray(image, dtype=np.float16)

    def write(tmp):
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)
        Path(tmp).write_bytes(buf.getvalue())
    atomic_write(path, write)


def read_render(path) -> dict:
    """Everything :func:`save_render` stored: ``record``, ``spectrum``, ``image`` and ``blocks`` (None
    where not kept: the image of a render that is not a crop, the block means of one cached before
    they were)."""
    with np.load(path, allow_pickle=False) as z:
        return {"record": json.loads(str(z["record"])), "spectrum": np.array(z["spectrum"]),
                "image": np.array(z["image"], dtype=np.float32) if "image" in z.files else None,
                "blocks": np.array(z["blocks"]) if "blocks" in z.files else None}


def load_render(path) -> tuple[dict, np.ndarray, np.ndarray | None]:
    """``(record, spectrum, image or None)`` of a render stored by :func:`save_render`."""
    r = read_render(path)
    return r["record"], r["spectrum"], r["image"]


# --------------------------------------------------------------------------------------------------
# worker side (top-level functions: they are pickled into spawned processes and Dask workers)

_REFS: dict = {}
#: one render at a time per process (a Dask worker with several threads runs tasks side by side)
_RENDER_LOCK = threading.Lock()


def init_worker(threads: int | None = None, variant_name: str | None = None) -> None:
    """Select the Mitsuba variant (and the Dr.Jit thread count) in a worker process.

    ``variant_name``: the variant of the run (part of every cache key); a worker that cannot run it
    raises instead of rendering other bits under the same key."""
    import mitsuba as mi
    got = variant(variant_name)
    if variant_name and got != variant_name:
        raise RuntimeError(f"this worker cannot run the Mitsuba variant {variant_name!r} of the run (it "
                           f"has {mi.variant()!r}); the cache keys would not match the images")
    if threads:
        import drjit as dr
        dr.set_thread_count(int(threads))
    samplers.register()


def reference_batch_task(cache: str, source, sampler: str, spp: int, batches: int, b: int, var: str) -> dict:
    """Render batch ``b`` of a reference into the cache (unless another run did); returns its metadata."""
    init_worker(variant_name=var)
    key = references.ref_key(sampler, spp, batches)
    path = references.batch_path(cache, source.key, key, b)
    with _RENDER_LOCK, file_lock(path.with_suffix(".lock")), sources.render_threads():
        if not (path.exists() and path.with_suffix(".json").exists()):
            img, meta = references.render_batch(source, sampler, spp, batches, b, Path(cache) / "assets")
            references.write_exr(path, img, meta)
    return references.read_exr(path)[1]


def _reference_image(path):
    key = str(path)
    if key not in _REFS:
        img = references.read_exr(path)[0]
        if not np.isfinite(img).all():  # a cache written before references were checked
            raise ValueError(f"the cached reference {str(path)!r} has NaN or infinite pixels; delete it (and its "
                             f"folder of batches) and run again with --ref-sampler independent")
        _REFS[key] = img
    return _REFS[key]


def render_task(cache: str, source, ref: str, entry: str, tag: str, dn: str, spp: int, seeds: list,
                requested: list, var: str) -> int:
    """Render ``entry`` at ``spp`` for each seed of ``seeds`` still missing once this task holds its
    lock, measure, store; returns the number of renders done.  ``ref``: the reference's key."""
    init_worker(variant_name=var)
    out_dir = render_dir(cache, source.key, ref, entry, tag, dn)
    with _RENDER_LOCK, file_lock(out_dir / f"spp{spp}.lock"), sources.render_threads():
        todo = [s for s in seeds if not render_path(cache, source.key, ref, entry, tag, dn, spp, s).exists()]
        if not todo:
            return 0
        ref_img = _reference_image(references.reference_path(cache, source.key, ref))
        sc = source.load(entries.sampler_dict(entry, spp), Path(cache) / "assets")
        used = int(sc.sensors()[0].sampler().sample_count())
        if used != spp:
            raise RuntimeError(f"{entry}: planned {spp} spp but the sampler in the scene uses {used}")
        w, h = source.resolution
        _render_seeds(cache, source, ref, entry, tag, dn, used, todo, requested, ref_img, sc, w, h)
    return len(todo)


def _render_seeds(cache, source, ref, entry, tag, dn, used, todo, requested, ref_img, sc, w, h) -> None:
    periods = periods_of(min(w, h))
    for seed in todo:
        t0 = time.perf_counter()
        img = np.array(interrupt.render(sc, spp=used, seed=int(seed)), dtype=np.float32)[..., :3]
        elapsed = time.perf_counter() - t0
        # NaN or infinite pixels (Mitsuba's multijitter, stratified and orthogonal return exactly 1.0 now
        # and then, which e.g. a free-flight distance turns into inf): the render is kept with its count,
        # its measures are NaN, and the report leaves its (scene, sampler, count) out of every comparison
        bad = int(np.count_nonzero(~np.isfinite(img).all(axis=-1)))
        rec = {"scene": source.label, "sampler": entry, "spp": used, "spp_requested": list(requested),
               "seed": int(seed), "size": w if w == h else f"{w}x{h}", "time_s": elapsed, "code": tag}
        with np.errstate(invalid="ignore", over="ignore"):  # a broken render's measures are NaN, quietly
            rec.update(metrics.measure(img, ref_img, SIGMAS, periods))
            err = metrics.error_image(img, ref_img)
            _, spec = metrics.radial_spectrum(err)
            blocks = bias.block_means(err) if min(err.shape) >= bias.GRID else None
        if bad:
            rec["nonfinite_pixels"] = bad
        if dn and not bad:
            albedo, normal = denoise.render_aovs(sc, used, seed)
            rec.update(denoise.measure(img, albedo, normal, ref_img))
        keep = img if (seed == 0 and used in CROP_SPP and not bad) else None
        save_render(render_path(cache, source.key, ref, entry, tag, dn, used, seed), rec, spec, keep, blocks)


# --------------------------------------------------------------------------------------------------
# where the tasks run

class LocalTasks:
    """Tasks in this process (``jobs=1``) or a pool of ``jobs`` spawned worker processes."""

    def __init__(self, jobs: int):
        self.pool = None
        if jobs > 1:
            # at least 2 Dr.Jit threads: with 1, loading an envmap deadlocks (Mitsuba 3.9.1 / Dr.Jit 1.5)
            threads = max(2, (os.cpu_count() or 1) // jobs)
            self.pool = interrupt.Pool(jobs, initializer=init_worker, initargs=(threads,))

    def run(self, fn, arglist):
        """Yield ``(index, result)`` of ``fn(*args)`` for each args of ``arglist``, as they finish
        (a Ctrl-C stops the pool's running and queued tasks: :class:`vcsampler.interrupt.Pool`)."""
        if self.pool is None:
            for i, a in enumerate(arglist):
                yield i, fn(*a)
            return
        try:
            futs = {self.pool.submit(fn, *a): i for i, a in enumerate(arglist)}
            for f in as_completed(futs):
                yield futs[f], f.result()
        except BaseException:
            self.pool.shutdown(wait=True, cancel_futures=True)
            raise

    def close(self):
        if self.pool is not None:
            self.pool.shutdown()


class DaskTasks:
    """Tasks on an existing Dask distributed cluster (``distributed.Client(address)``).

    Each task is submitted with ``pure=False`` and :data:`DASK_RETRIES` retries for errors; a task
    whose worker is lost is rescheduled by the scheduler (its ``allowed-failures``)."""

    def __init__(self, address):
        try:
            from distributed import Client
        except ImportError:
            raise ValueError("--dask needs the distributed package: pip install -e '.[dask]'") from None
        try:
            self.client = address if hasattr(address, "submit") else Client(address, timeout=20)
        except Exception as exc:  # OSError, TimeoutError, ValueError for a malformed address
            raise ValueError(f"--dask {address}: cannot connect to a Dask scheduler there ({exc})") from None
        self.own = not hasattr(address, "submit")

    def run(self, fn, arglist):
        from distributed import as_completed as dask_completed
        futs = [self.client.submit(fn, *a, pure=False, retries=DASK_RETRIES) for a in arglist]
        index = {f.key: i for i, f in enumerate(futs)}
        for f in dask_completed(futs):
            yield index[f.key], f.result()

    def close(self):
        if self.own:
            self.client.close()


def executor(cfg: EvalConfig):
    """:class:`DaskTasks` with ``cfg.dask``, else :class:`LocalTasks` with ``cfg.jobs``."""
    return DaskTasks(cfg.dask) if cfg.dask else LocalTasks(cfg.jobs)


# --------------------------------------------------------------------------------------------------
# planning and running

def check_spp(spp) -> None:
    """Raise ValueError unless ``spp`` is a non-empty sequence of distinct integers in ``[1, MAX_SPP]``."""
    if not spp or any((not isinstance(n, int)) or n < 1 or n > MAX_SPP for n in spp):
        raise ValueError(f"spp must be integers in [1, {MAX_SPP}], got {list(spp)}")
    if len(set(spp)) != len(spp):
        raise ValueError(f"spp must not repeat a count, got {list(spp)}")


class EntryLoadError(ValueError):
    """A sampler entry that Mitsuba does not load at one count: ``entry``, ``spp`` and Mitsuba's ``reason``."""

    def __init__(self, entry: str, spp: int, reason: str):
        super().__init__(f"sampler entry {entry!r} does not load in Mitsuba at {spp} spp: {reason}")
        self.entry, self.spp, self.reason = entry, spp, reason


def used_counts(entry: str, spp_list) -> dict:
    """``{real count: [requested counts]}`` for ``entry`` (asks the sampler plugin itself; raises
    :class:`EntryLoadError` at the first count it does not load)."""
    import mitsuba as mi
    name, opts = entries.parse_entry(entry)
    out: dict = {}
    logger = mi.logger() if hasattr(mi, "logger") else mi.Thread.thread().logger()
    level = logger.log_level()
    logger.set_log_level(mi.LogLevel.Error)  # the rounding warnings are what this records
    try:
        for n in spp_list:
            try:
                s = mi.load_dict({"type": name, "sample_count": int(n), **opts})
                used = int(s.sample_count())
            except Exception as exc:
                raise EntryLoadError(entry, int(n), samplers.mitsuba_error(exc)) from None
            out.setdefault(used, []).append(int(n))
    finally:
        logger.set_log_level(level)
    return out


def reference_keys(cfg: EvalConfig, srcs) -> dict:
    """``{label: reference key}``: ``user-<hash>`` for a user's reference, else :func:`references.ref_key`."""
    out = {}
    for src in srcs:
        if getattr(src, "reference", None):
            out[src.label] = references.user_reference_key(src)
        else:
            out[src.label] = references.ref_key(cfg.ref_sampler, cfg.ref_spp, cfg.ref_batches)
    return out


def plan(cfg: EvalConfig, srcs=None) -> list[dict]:
    """Every render task of ``cfg`` with the seeds still missing from the cache."""
    srcs = scene_sources(cfg) if srcs is None else srcs
    refs = reference_keys(cfg, srcs)
    dn = denoise_key(cfg)
    tasks = []
    for entry in cfg.samplers:
        counts = used_counts(entry, cfg.spp)
        tag = entries.code_tag(entry)
        for src in srcs:
            for used, req in counts.items():
                missing = [s for s in range(cfg.seeds) if not render_path(
                    cfg.cache, src.key, refs[src.label], entry, tag, dn, used, s).exists()]
                tasks.append({"source": src, "scene": src.label, "ref": refs[src.label], "entry": entry,
                              "tag": tag, "dn": dn, "spp": used, "requested": req, "missing": missing,
                              "seeds": cfg.seeds})
    return tasks


def _bar(total, desc, enabled, unit="render"):
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit=unit, disable=not enabled, dynamic_ncols=True)


def make_references(cfg: EvalConfig, srcs, tasks_runner, var: str) -> None:
    """Every reference of ``srcs`` in the cache: the user's copied in, the others rendered batch by batch."""
    key = references.ref_key(cfg.ref_sampler, cfg.ref_spp, cfg.ref_batches)
    todo, batch_args = [], []
    for src in srcs:
        if getattr(src, "reference", None):
            references.user_reference(cfg.cache, src)
            continue
        path = references.reference_path(cfg.cache, src.key, key)
        if path.exists() and path.with_suffix(".json").exists():
            continue
        todo.append(src)
        for b in range(cfg.ref_batches):
            if not references.batch_path(cfg.cache, src.key, key, b).exists():
                batch_args.append((cfg.cache, src, cfg.ref_sampler, cfg.ref_spp, cfg.ref_batches, b, var))
    with _bar(len(batch_args), f"references ({cfg.ref_spp} spp, {cfg.ref_batches} batches)",
              cfg.progress and bool(batch_args), unit="batch") as bar:
        for _ in tasks_runner.run(reference_batch_task, batch_args):
            bar.update(1)
    for src in todo:
        batches = [references.read_exr(references.batch_path(cfg.cache, src.key, key, b))
                   for b in range(cfg.ref_batches)]
        img, meta = references.combine(src, cfg.ref_sampler, [b[0] for b in batches], [b[1] for b in batches])
        references.write_exr(references.reference_path(cfg.cache, src.key, key), img, meta)


def run(cfg: EvalConfig, srcs=None) -> dict:
    """Render everything ``cfg`` asks for (resuming from the cache) and return the collected data:
    ``{"records": [...], "spectra": {(scene, entry, spp): [...]}, "images": {...},
    "references": {scene: (image, meta)}, "sources": {scene: {...}}, "config": ..., "wall_s": seconds,
    "rendered": count}``.

    The first stage of the evaluation; :func:`vcsampler.harness.sections.compute` and
    :func:`vcsampler.harness.report.write_report` are the others (:func:`.pipeline.evaluate` runs all three).
    ``srcs``: :func:`scene_sources` of ``cfg`` where the caller has them (they are computed otherwise)."""
    var = variant()
    samplers.register()
    t0 = time.perf_counter()
    srcs = scene_sources(cfg) if srcs is None else srcs  # every scene file and user reference checked first
    tasks = plan(cfg, srcs)
    todo = [t for t in tasks if t["missing"]]
    n_todo = sum(len(t["missing"]) for t in todo)
    # the most expensive first, for a balanced pool
    todo.sort(key=lambda t: (-t["spp"] * len(t["missing"]) * np.prod(t["source"].resolution), t["scene"],
                             t["entry"]))
    runner_ = executor(cfg)
    Path(cfg.cache).mkdir(parents=True, exist_ok=True)
    rendered = 0
    try:
        make_references(cfg, srcs, runner_, var)
        args = [(cfg.cache, t["source"], t["ref"], t["entry"], t["tag"], t["dn"], t["spp"], t["missing"],
                 t["requested"], var) for t in todo]
        with _bar(n_todo, "renders", cfg.progress) as bar:
            for i, done in runner_.run(render_task, args):
                rendered += done
                bar.update(len(todo[i]["missing"]))
    finally:
        runner_.close()
    data = collect(cfg, tasks, srcs)
    data["wall_s"] = time.perf_counter() - t0
    data["rendered"] = rendered
    return data


def collect(cfg: EvalConfig, tasks: list[dict] | None = None, srcs=None) -> dict:
    """Read every render of ``cfg`` back from the cache (records, spectra, crop images, references)."""
    srcs = scene_sources(cfg) if srcs is None else srcs
    tasks = plan(cfg, srcs) if tasks is None else tasks
    records, spectra, images, blocks = [], {}, {}, {}
    for t in tasks:
        cell = (t["scene"], t["entry"], t["spp"])
        errs = []
        for seed in range(cfg.seeds):
            p = render_path(cfg.cache, t["source"].key, t["ref"], t["entry"], t["tag"], t["dn"], t["spp"], seed)
            r = read_render(p)
            rec = r["record"]
            rec["spp_requested"] = t["requested"]
            records.append(rec)
            spectra.setdefault(cell, []).append(r["spectrum"])
            errs.append(None if rec.get("nonfinite_pixels") else r["blocks"])
            if r["image"] is not None:
                images[cell] = r["image"]
        # the bias check's input: every seed's block means (None: a render cached before they were kept,
        # or one with NaN pixels -- the cell is not checked)
        blocks[cell] = np.stack(errs) if all(b is not None for b in errs) else None
    refs = reference_keys(cfg, srcs)
    references_ = {s.label: references.read_exr(references.reference_path(cfg.cache, s.key, refs[s.label]))
                   for s in srcs}
    config = asdict(cfg)
    config["scenes"] = [s.label for s in srcs]
    config["builtin_scenes"] = list(cfg.scenes)
    config["variant"] = variant()
    info = {s.label: {"description": s.description, "resolution": list(s.resolution), "key": s.key,
                      "builtin": isinstance(s, sources.BuiltinScene)} for s in srcs}
    ref_blocks = {s.label: _reference_blocks(cfg.cache, s, refs[s.label], references_[s.label]) for s in srcs}
    return {"records": records, "spectra": spectra, "images": images, "references": references_,
            "sources": info, "config": config, "blocks": blocks, "reference_blocks": ref_blocks}


def _reference_blocks(cache, src, key: str, reference) -> dict | None:
    """:func:`.bias.reference_blocks` of a scene's reference, with the variance from its cached batches
    (none for a user's file: ``var`` None); None where the film is smaller than the check's grid."""
    img, meta = reference
    if min(img.shape[:2]) < bias.GRID:
        return None
    n = meta.get("batches") if meta.get("mse_estimate") is not None else None
    paths = [references.batch_path(cache, src.key, key, b) for b in range(n or 0)]
    if not (n and all(p.exists() for p in paths)):
        return bias.reference_blocks(img)
    return bias.reference_blocks(img, (references.read_exr(p)[0] for p in paths), meta.get("spp_per_batch"))
