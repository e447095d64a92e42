"""Running the evaluation grid: references, then every (scene, sampler, spp, seed) render, cached.

Work is split into *tasks*, one per (scene, sampler entry, sample count) covering all seeds, and run
in a pool of ``jobs`` spawned processes (Mitsuba / Dr.Jit are not fork-safe); each worker gets
``max(2, cpu_count // jobs)`` Dr.Jit threads (one thread deadlocks Mitsuba's envmap loading). Every
finished render is one ``.npz`` file in the render cache (its measures as JSON, its radially
averaged error spectrum and, for seed 0 at the crop sample counts, the image itself), written
atomically, so an interrupted run resumes where it stopped and a re-run with more seeds or samplers
only renders what is new.

Sample counts: ``stratified``, ``multijitter`` and ``orthogonal`` round the count up to a square
and ``ldsampler`` to a power of 4; the runner asks each sampler for its real count first
(:func:`used_counts`), renders each real count once, and records it (``spp``) beside the requested
counts that mapped to it (``spp_requested``).
"""
from __future__ import annotations

import io
import json
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from .. import samplers
from ..io import atomic_write
from ..variants import variant
from . import entries, metrics, references, scenes

LADDER = (1, 2, 4, 8, 16, 32, 64, 128, 256)
MAX_SPP = 65536
CROP_SPP = (1, 4, 16)
SIGMAS = (1.0, 2.0)
TILING_PERIODS = (16, 32, 64, 128)

QUICK = {"size": 64, "spp": (1, 4, 16, 64), "seeds": 8, "ref_spp": 4096}
FULL = {"size": 128, "spp": LADDER, "seeds": 8, "ref_spp": 16384}


@dataclass(frozen=True)
class EvalConfig:
    """What to run.  ``cache`` holds assets, references and renders (default ``out/cache``)."""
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

    def __post_init__(self):
        for s in self.scenes:
            scenes.check_scene(s)
        if not self.scenes:
            raise ValueError("scenes must name at least one scene")
        if not self.samplers:
            raise ValueError("samplers must name at least one sampler entry")
        for e in self.samplers:
            entries.parse_entry(e)
        if len(set(self.samplers)) != len(self.samplers):
            raise ValueError(f"samplers must not repeat an entry, got {list(self.samplers)}")
        if not self.spp or any((not isinstance(n, int)) or n < 1 or n > MAX_SPP for n in self.spp):
            raise ValueError(f"spp must be integers in [1, {MAX_SPP}], got {list(self.spp)}")
        if not isinstance(self.seeds, int) or not 1 <= self.seeds <= 1000:
            raise ValueError(f"seeds must be an integer in [1, 1000], got {self.seeds!r}")
        scenes.check_size(self.size)
        if not isinstance(self.ref_spp, int) or not 16 <= self.ref_spp <= 1 << 20:
            raise ValueError(f"ref_spp must be an integer in [16, {1 << 20}], got {self.ref_spp!r}")
        if not isinstance(self.jobs, int) or not 1 <= self.jobs <= 64:
            raise ValueError(f"jobs must be an integer in [1, 64], got {self.jobs!r}")
        if not isinstance(self.ref_batches, int) or self.ref_batches < 2:
            raise ValueError(f"ref_batches must be an integer >= 2, got {self.ref_batches!r}")

    @property
    def periods(self) -> tuple:
        return tuple(p for p in TILING_PERIODS if p < self.size and self.size % p == 0)


# --------------------------------------------------------------------------------------------------
# cache paths

def render_dir(cache, scene: str, size: int, ref_spp: int, entry: str, tag: str) -> Path:
    """Folder of one (scene, entry) in the render cache; ``tag`` = :func:`entries.code_tag`."""
    return (Path(cache) / "renders" /
            f"{scene}_v{scenes.SCENE_VERSION}_{size}px_ref{entries.REFERENCE_SAMPLER}{ref_spp}" /
            f"{entries.slug(entry)}@{tag}")


def render_path(cache, scene, size, ref_spp, entry, tag, spp: int, seed: int) -> Path:
    return render_dir(cache, scene, size, ref_spp, entry, tag) / f"spp{spp}_seed{seed}.npz"


def save_render(path: Path, record: dict, spectrum: np.ndarray, image: np.ndarray | None) -> None:
    """Store one render's measures (and, for the crops, its image) as one compressed ``.npz``, atomically."""
    arrays = {"record": np.array(json.dumps(record)), "spectrum": np.asarray(spectrum, dtype=np.float64)}
    if image is not None:
        arrays["image"] = np.asarray(image, dtype=np.float16)

    def write(tmp):
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)
        Path(tmp).write_bytes(buf.getvalue())
    atomic_write(path, write)


def load_render(path) -> tuple[dict, np.ndarray, np.ndarray | None]:
    """``(record, spectrum, image or None)`` of a render stored by :func:`save_render`."""
    with np.load(path, allow_pickle=False) as z:
        rec = json.loads(str(z["record"]))
        spec = np.array(z["spectrum"])
        img = np.array(z["image"], dtype=np.float32) if "image" in z.files else None
    return rec, spec, img


# --------------------------------------------------------------------------------------------------
# worker side (top-level functions: they are pickled into spawned processes)

_REFS: dict = {}


def init_worker(threads: int | None = None) -> None:
    """Select the Mitsuba variant (and the Dr.Jit thread count) in a worker process."""
    variant()
    if threads:
        import drjit as dr
        dr.set_thread_count(int(threads))
    samplers.register()


def reference_task(cache: str, scene: str, size: int, ref_spp: int, batches: int) -> dict:
    init_worker()
    _, meta = references.cached_reference(cache, scene, size, ref_spp, batches)
    return meta


def _reference_image(cache, scene, size, ref_spp, batches):
    key = (str(cache), scene, size, ref_spp)
    if key not in _REFS:
        _REFS[key] = references.cached_reference(cache, scene, size, ref_spp, batches)[0]
    return _REFS[key]


def render_task(cache: str, scene: str, size: int, ref_spp: int, batches: int, entry: str, tag: str,
                spp: int, seeds: list, requested: list, periods: tuple) -> int:
    """Render ``entry`` at ``spp`` for each seed in ``seeds``, measure, store; returns renders done."""
    import mitsuba as mi
    init_worker()
    ref = _reference_image(cache, scene, size, ref_spp, batches)
    d = scenes.scene_dict(scene, size, entries.sampler_dict(entry, spp), Path(cache) / "assets")
    sc = entries.load_scene(d)
    used = int(sc.sensors()[0].sampler().sample_count())
    if used != spp:
        raise RuntimeError(f"{entry}: planned {spp} spp but the sampler in the scene uses {used}")
    done = 0
    for seed in seeds:
        t0 = time.perf_counter()
        img = np.array(mi.render(sc, spp=used, seed=int(seed)), dtype=np.float32)[..., :3]
        elapsed = time.perf_counter() - t0
        rec = {"scene": scene, "sampler": entry, "spp": used, "spp_requested": list(requested),
               "seed": int(seed), "size": size, "time_s": elapsed, "code": tag}
        rec.update(metrics.measure(img, ref, SIGMAS, periods))
        _, spec = metrics.radial_spectrum(metrics.error_image(img, ref))
        keep = img if (seed == 0 and used in CROP_SPP) else None
        save_render(render_path(cache, scene, size, ref_spp, entry, tag, used, seed), rec, spec, keep)
        done += 1
    return done


# --------------------------------------------------------------------------------------------------
# planning and running

def used_counts(entry: str, spp_list) -> dict:
    """``{real count: [requested counts]}`` for ``entry`` (asks the sampler plugin itself)."""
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
                raise ValueError(f"sampler entry {entry!r} does not load in Mitsuba ({exc})") from None
            out.setdefault(used, []).append(int(n))
    finally:
        logger.set_log_level(level)
    return out


def plan(cfg: EvalConfig) -> list[dict]:
    """Every render task of ``cfg`` with the seeds still missing from the cache."""
    tasks = []
    for entry in cfg.samplers:
        counts = used_counts(entry, cfg.spp)
        tag = entries.code_tag(entry)
        for scene in cfg.scenes:
            for used, req in counts.items():
                missing = [s for s in range(cfg.seeds) if not render_path(
                    cfg.cache, scene, cfg.size, cfg.ref_spp, entry, tag, used, s).exists()]
                tasks.append({"scene": scene, "entry": entry, "tag": tag, "spp": used, "requested": req,
                              "missing": missing, "seeds": cfg.seeds})
    return tasks


def _bar(total, desc, enabled):
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit="render", disable=not enabled, dynamic_ncols=True)


def run(cfg: EvalConfig) -> dict:
    """Render everything ``cfg`` asks for (resuming from the cache) and return the collected data:
    ``{"records": [...], "spectra": {(scene, entry, spp): [...]}, "images": {...},
    "references": {scene: (image, meta)}, "config": ..., "wall_s": seconds, "rendered": count}``.

    The first stage of the evaluation; :func:`vcsampler.harness.sections.compute` and
    :func:`vcsampler.harness.report.write_report` are the others (:func:`.pipeline.evaluate` runs all three)."""
    variant()
    samplers.register()
    t0 = time.perf_counter()
    Path(cfg.cache).mkdir(parents=True, exist_ok=True)
    tasks = plan(cfg)
    todo = [t for t in tasks if t["missing"]]
    n_todo = sum(len(t["missing"]) for t in todo)
    # the most expensive first, for a balanced pool
    todo.sort(key=lambda t: (-t["spp"] * len(t["missing"]), t["scene"], t["entry"]))
    periods = cfg.periods
    ref_args = [(cfg.cache, s, cfg.size, cfg.ref_spp, cfg.ref_batches) for s in cfg.scenes]
    if cfg.jobs == 1:
        init_worker()
        for a in ref_args:
            reference_task(*a)
        with _bar(n_todo, "renders", cfg.progress) as bar:
            for t in todo:
                bar.update(render_task(cfg.cache, t["scene"], cfg.size, cfg.ref_spp, cfg.ref_batches,
                                       t["entry"], t["tag"], t["spp"], t["missing"], t["requested"], periods))
    else:
        # at least 2 Dr.Jit threads: with 1, loading an envmap deadlocks (Mitsuba 3.9.1 / Dr.Jit 1.5)
        threads = max(2, (os.cpu_count() or 1) // cfg.jobs)
        with ProcessPoolExecutor(max_workers=cfg.jobs, mp_context=get_context("spawn"),
                                 initializer=init_worker, initargs=(threads,)) as pool:
            for f in as_completed([pool.submit(reference_task, *a) for a in ref_args]):
                f.result()
            with _bar(n_todo, "renders", cfg.progress) as bar:
                futs = [pool.submit(render_task, cfg.cache, t["scene"], cfg.size, cfg.ref_spp,
                                    cfg.ref_batches, t["entry"], t["tag"], t["spp"], t["missing"],
                                    t["requested"], periods) for t in todo]
                for f in as_completed(futs):
                    bar.update(f.result())
    data = collect(cfg, tasks)
    data["wall_s"] = time.perf_counter() - t0
    data["rendered"] = n_todo
    return data


def collect(cfg: EvalConfig, tasks: list[dict] | None = None) -> dict:
    """Read every render of ``cfg`` back from the cache (records, spectra, crop images, references)."""
    tasks = plan(cfg) if tasks is None else tasks
    records, spectra, images = [], {}, {}
    for t in tasks:
        for seed in range(cfg.seeds):
            p = render_path(cfg.cache, t["scene"], cfg.size, cfg.ref_spp, t["entry"], t["tag"], t["spp"], seed)
            rec, spec, img = load_render(p)
            rec["spp_requested"] = t["requested"]
            records.append(rec)
            spectra.setdefault((t["scene"], t["entry"], t["spp"]), []).append(spec)
            if img is not None:
                images[(t["scene"], t["entry"], t["spp"])] = img
    refs = {s: references.read_exr(references.reference_path(cfg.cache, s, cfg.size, cfg.ref_spp))
            for s in cfg.scenes}
    return {"records": records, "spectra": spectra, "images": images, "references": refs,
            "config": asdict(cfg)}
