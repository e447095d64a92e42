"""The two extra sections of the harness report: the sampler test battery and the environment lights.

* Battery: :func:`vcsampler.check.check_sampler` on every sampler entry the harness
  evaluated (the entry's plugin dict from :func:`entries.parse_entry`, as the renders use it), at
  16 spp, 16 dimensions, on an 8x8 film, over :data:`BATTERY_SEEDS` seeds (200; 60 in quick mode).
* Environment lights (only when the ``envmap`` scene is evaluated):
  :func:`vcsampler.envlight.measure.run_measurements` with :data:`ENVLIGHT_FULL` (the settings of
  ``eval/envlights.py``) or :data:`ENVLIGHT_QUICK`.

Both run in spawned worker processes (Mitsuba is not fork-safe), so a sampler that crashes its
interpreter is reported in the section rather than killing the harness: the tasks first share a pool
of ``jobs`` workers; if a worker dies, every task without a result is retried alone in its own
one-worker pool, and a task that fails there too is reported as failed.  Results are cached as JSON in
``cache/battery`` and ``cache/envlights``, keyed by the entry, the settings and the code tag
(:func:`entries.code_tag` for the battery, a hash of the light-set sources for the env lights), so a
resumed run does not redo them.
"""
from __future__ import annotations

import hashlib
import json
from concurrent.futures import as_completed
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from .. import interrupt
from ..check import BatteryReport, check_sampler, summary_markdown
from ..envlight import measure
from ..io import write_text
from . import entries
from .runner import init_worker

#: seeds of the battery: full run, quick run
BATTERY_SEEDS = {"full": 200, "quick": 60}
BATTERY_SPP, BATTERY_DIMS, BATTERY_WIDTH, BATTERY_HEIGHT = 16, 16, 8, 8
#: the full settings are those of ``eval/envlights.py`` without ``--quick`` (no unbiasedness run: it
#: is part of the script's report, not of the section); the quick ones are the script's ``--quick``
#: (48x48 px, 4 seeds, a 256-spp Mitsuba cross-check; ~15-40 s), within ``vcsampler eval --quick``'s budget
ENVLIGHT_FULL = {"size": 96, "seeds": 16, "mc_spp": 2048, "counts": (16, 64, 256, 1024)}
ENVLIGHT_QUICK = {"size": 48, "seeds": 4, "mc_spp": 256, "counts": (16, 64, 256, 1024)}


# --------------------------------------------------------------------------------------------------
# settings and cache keys

def battery_seeds(quick: bool, override: int | None = None) -> int:
    if override is not None:
        if not isinstance(override, int) or isinstance(override, bool) or override < 2:
            raise ValueError(f"battery seeds must be an integer >= 2, got {override!r}")
        return override
    return BATTERY_SEEDS["quick" if quick else "full"]


def envlight_settings(quick: bool, override: dict | None = None) -> dict:
    base = dict(ENVLIGHT_QUICK if quick else ENVLIGHT_FULL)
    if override:
        unknown = set(override) - set(base)
        if unknown:
            raise ValueError(f"envlight settings: unknown keys {sorted(unknown)} (allowed: {sorted(base)})")
        base.update(override)
    base["counts"] = tuple(int(c) for c in base["counts"])
    return base


def battery_path(cache, entry: str, seeds: int) -> Path:
    return (Path(cache) / "battery" /
            f"{entries.slug(entry)}@{entries.code_tag(entry)}_spp{BATTERY_SPP}_dims{BATTERY_DIMS}_"
            f"{BATTERY_WIDTH}x{BATTERY_HEIGHT}_seeds{seeds}.json")


def envlight_tag() -> str:
    """Hash of the sources that the env-light numbers depend on (and Mitsuba's version)."""
    import mitsuba as mi
    pkg = Path(__file__).resolve().parents[1]
    h = hashlib.sha1()
    files = (sorted((pkg / "envlight").glob("*.py")) + sorted((pkg / "masks").glob("*.py"))
             + [pkg / "harness" / "scenes.py", pkg / "harness" / "metrics.py"])
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return f"mi{mi.__version__}-{h.hexdigest()[:10]}"


def envlight_path(cache, settings: dict) -> Path:
    s = settings
    return (Path(cache) / "envlights" /
            f"size{s['size']}_seeds{s['seeds']}_mc{s['mc_spp']}_n{'-'.join(map(str, s['counts']))}"
            f"@{envlight_tag()}.json")


def _write_json(path: Path, obj) -> None:
    write_text(path, json.dumps(obj, indent=1))


# --------------------------------------------------------------------------------------------------
# worker side (top-level: pickled into spawned processes)

def battery_task(entry: str, seeds: int, path: str) -> dict:
    """Run the battery on ``entry`` (its plugin dict, as the harness renders it) and store the JSON."""
    init_worker(2)
    name, opts = entries.parse_entry(entry)
    rep = check_sampler({"type": name, **opts}, spp=BATTERY_SPP, dims=BATTERY_DIMS, seeds=seeds,
                        width=BATTERY_WIDTH, height=BATTERY_HEIGHT, name=entry)
    d = rep.to_dict()
    _write_json(Path(path), d)
    return d


def envlight_task(settings: dict, path: str) -> dict:
    """Run the env-light measurements with ``settings`` and store ``{"results", "meta"}`` as JSON."""
    init_worker(2)
    s = settings
    text = f"{s['size']}x{s['size']} px, {s['seeds']} seeds, counts {'/'.join(map(str, s['counts']))}, " \
           f"{s['mc_spp']}-spp Mitsuba cross-check"
    results, meta = measure.run_measurements(s["size"], s["seeds"], s["mc_spp"], s["counts"],
                                                   args_text=text)
    d = {"results": results, "meta": meta, "settings": {**s, "counts": list(s["counts"])}}
    _write_json(Path(path), d)
    return d


# --------------------------------------------------------------------------------------------------
# driver

def run_isolated(tasks: dict, jobs: int, progress: bool = False) -> tuple[dict, dict]:
    """Run ``{key: (fn, args)}`` in spawned workers: ``({key: result}, {key: error text})``
    (``progress``: a progress bar over the tasks)."""
    from tqdm import tqdm
    done, errors = {}, {}
    bar = tqdm(total=len(tasks), desc="report sections (battery, env lights)", unit="task",
               disable=not (progress and tasks), dynamic_ncols=True)

    def pool_run(keys, workers):
        broken = False
        with interrupt.Pool(workers) as pool:
            futs = {pool.submit(tasks[k][0], *tasks[k][1]): k for k in keys}
            for f in as_completed(futs):
                k = futs[f]
                try:
                    done[k] = f.result()
                    bar.update(1)
                except BrokenProcessPool:
                    broken = True
                except Exception as exc:  # a Python error in the task: report it
                    text = str(exc).strip()
                    errors[k] = f"{type(exc).__name__}: {text.splitlines()[-1][:200] if text else ''}"
                    bar.update(1)
        return broken

    keys = list(tasks)
    if keys and pool_run(keys, max(1, min(jobs, len(keys)))):
        # a worker died: which task killed it is unknown, so every unfinished one is retried alone
        for k in [k for k in keys if k not in done and k not in errors]:
            if pool_run([k], 1):
                errors[k] = "the worker process died (crash of the sampler or of Mitsuba)"
                bar.update(1)
    bar.close()
    return done, errors


def compute(cfg) -> dict:
    """The data of the two sections for ``cfg`` (cached): ``{"battery": {...} or None,
    "envlights": {...} or None}``; each holds its results, settings and the failures."""
    extra = cfg.extra or {}
    want_battery = cfg.battery
    want_env = cfg.envlights and "envmap" in cfg.scenes
    out = {"battery": None, "envlights": None}
    if not (want_battery or want_env):
        return out
    tasks, cached = {}, {}
    if want_battery:
        seeds = battery_seeds(cfg.quick, extra.get("battery_seeds"))
        for e in cfg.samplers:
            p = battery_path(cfg.cache, e, seeds)
            if p.exists():
                cached[("battery", e)] = json.loads(p.read_text())
            else:
                tasks[("battery", e)] = (battery_task, (e, seeds, str(p)))
    if want_env:
        st = envlight_settings(cfg.quick, extra.get("envlight_settings"))
        p = envlight_path(cfg.cache, st)
        if p.exists():
            cached[("envlights",)] = json.loads(p.read_text())
        else:
            tasks[("envlights",)] = (envlight_task, (st, str(p)))
    # the env lights are the longest task: first, so the battery fills the other workers
    tasks = dict(sorted(tasks.items(), key=lambda kv: kv[0][0] != "envlights"))
    done, errors = run_isolated(tasks, cfg.jobs, cfg.progress)
    done.update(cached)
    if want_battery:
        out["battery"] = {"seeds": seeds, "spp": BATTERY_SPP, "dims": BATTERY_DIMS,
                          "width": BATTERY_WIDTH, "height": BATTERY_HEIGHT,
                          "reports": {e: done[("battery", e)] for e in cfg.samplers if ("battery", e) in done},
                          "failed": {e: errors[("battery", e)] for e in cfg.samplers if ("battery", e) in errors}}
    if want_env:
        out["envlights"] = {"settings": st, "data": done.get(("envlights",)),
                            "error": errors.get(("envlights",))}
    return out


# --------------------------------------------------------------------------------------------------
# markdown

BATTERY_INTRO = (
    "Every sampler entry of this run through the statistical test battery of `vcsampler check` "
    "(docs/check.md): raw sample values drawn as Mitsuba's wavefront integrator requests them "
    "({spp} spp, {dims} dimensions, an {w}x{h} film, {seeds} seeds; the entry's own plugin options), no "
    "rendering. Every p-value comes from the spread between seeds and is Holm-adjusted over each "
    "sampler's family of tests (family-wise α = 0.001). **FAIL** means the deviation is both "
    "significant and larger than the test's effect-size threshold, i.e. a real defect of the sample "
    "values (correlated dimensions, seeds that repeat or correlate, wrong stratification), not noise; "
    "`FAIL k/m` counts the failing sub-tests, and the cell shows the worst one's effect and subject. "
    "INFO rows are reported, not tested. Mitsuba's `stratified`, `ldsampler`, `multijitter` and "
    "`orthogonal` fail the pair and seed tests for real reasons, in Mitsuba 3.9.1's code: each "
    "dimension is permuted with seed `per_sequence_seed + dimension`, and permutations of nearby seeds "
    "are related, so dimensions a few calls apart correlate (pair tests); the per-sequence seed hashes "
    "`spp * pixel + seed`, so the render with seed `k + spp` repeats the patterns of seed `k` one pixel "
    "over (seed-aliasing), and 4 TEA rounds leave consecutive seeds correlated (seed-correlation); see "
    "docs/check.md, \"But the built-in samplers fail elsewhere\".")


def battery_markdown(bat: dict, heading: str = "##") -> str:
    out = [f"{heading} Sampler test battery: uniformity, pairs, strata, seeds and contract of every entry", "",
           BATTERY_INTRO.format(spp=bat["spp"], dims=bat["dims"], w=bat["width"], h=bat["height"],
                                seeds=bat["seeds"]), ""]
    reps = [BatteryReport.from_dict(d) for d in bat["reports"].values()]
    if reps:
        out.append(summary_markdown(reps))
        rounded = [f"`{r.sampler}` {r.params.get('spp_requested')} -> {r.params.get('spp')}"
                   for r in reps if r.params.get("spp") != r.params.get("spp_requested")]
        if rounded:
            out += ["", "Sample counts rounded by the sampler (tested at the count it uses): "
                    + ", ".join(rounded) + "."]
    else:
        out.append("No sampler finished the battery.")
    for e, why in bat["failed"].items():
        out += ["", f"`{e}`: no battery result ({why})."]
    return "\n".join(out) + "\n"


def envlights_markdown(env: dict, heading: str = "##") -> str:
    if env["data"] is None:
        return (f"{heading} Environment lighting: RMSE of dither-array light sets and baselines\n\n"
                f"Not measured: {env['error'] or 'no result'}.\n")
    return measure.summary_markdown(env["data"]["results"], env["data"]["meta"], heading)
