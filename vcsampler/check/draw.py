"""Mitsuba glue of the sampler battery: draw sample values as the wavefront integrator would.

:func:`check_sampler` loads a sampler (a plugin name or a Mitsuba dict, built-in or ours), draws the
first ``dims`` dimensions for a ``width x height`` film at ``spp`` samples per pixel over ``seeds``
seeds, checks the sampler's contract (same seed -> same bits, ``clone()`` reproduces, re-seeding
compiles no new kernel) and hands the values to :func:`vcsampler.check.battery.run_battery`.

Drawing as Mitsuba 3.9's ``SamplingIntegrator::render`` does in a wavefront variant, one pass:
``sampler.set_samples_per_wavefront(spp)`` then ``sampler.seed(seed, width * height * spp)``, after
which every ``next_1d()`` / ``next_2d()`` returns ``width * height * spp`` lanes, lane ``i`` being pixel
``i // spp`` (row-major) and sample ``i % spp``.  The calls follow :data:`DEFAULT_PATTERN`, the order of
a path tracer's first requests (pixel position 2D, aperture 2D, time 1D, wavelength 1D, then per
bounce: emitter 1D + 2D ... see :func:`draw_pattern`).  The samplers rounding ``spp`` (``stratified`` to a
square, ``ldsampler`` to a power of 4, ``orthogonal`` to a prime square) are drawn at the count they
really use, reported by the ``sample-count`` row.
"""
from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from ..samplers import PLUGINS, mitsuba_error
from ..samplers.spec import parse_sampler
from ..validation import check_int
from ..variants import variant
from .battery import ALPHA, FAIL, INFO, PASS, BatteryReport, TestResult, run_battery

#: sizes of the successive sampler calls (1 = next_1d, 2 = next_2d); repeated as needed.  Camera ray
#: (pixel 2D, aperture 2D, time 1D, wavelength 1D), then two bounces of (emitter 2D, BSDF 2D, RR 1D,
#: lobe 1D).
DEFAULT_PATTERN = (2, 2, 1, 1, 2, 2, 1, 1, 2, 2)
DEFAULT_SPP, DEFAULT_DIMS, DEFAULT_SEEDS, DEFAULT_WIDTH, DEFAULT_HEIGHT = 16, 16, 200, 8, 8
MAX_LANES = 1 << 24


def draw_pattern(dims: int, base: Sequence[int] = DEFAULT_PATTERN) -> tuple[int, ...]:
    """The call sizes that produce exactly ``dims`` dimensions: ``base`` repeated, the last call cut to 1D."""
    check_int(dims, "dims", 1)
    if not base or any(b not in (1, 2) for b in base):
        raise ValueError(f"pattern: call sizes must be 1 or 2, got {tuple(base)!r}")
    out, total, i = [], 0, 0
    while total < dims:
        size = min(base[i % len(base)], dims - total)
        out.append(size)
        total += size
        i += 1
    return tuple(out)


def sampler_dict(spec: str | dict, spp: int, width: int, height: int) -> dict:
    """The Mitsuba dict of ``spec`` (a spec string ``name[:key=value,...]`` as in
    :mod:`vcsampler.samplers.spec`, or a dict) with ``sample_count = spp``.

    Our screen-space plugins get ``film_width`` / ``film_height`` (Mitsuba does not tell samplers the
    film size); an explicit ``sample_count`` in a dict ``spec`` is overridden, a film binding in the spec
    that differs from ``width`` x ``height`` (or has an offset) is refused.
    """
    if isinstance(spec, str):
        name, opts = parse_sampler(spec)
        d = {"type": name, **opts}
    elif isinstance(spec, dict) and isinstance(spec.get("type"), str):
        d = dict(spec)
    else:
        raise ValueError(f"sampler: expected a plugin name or a Mitsuba dict with a 'type', got {spec!r}")
    d["sample_count"] = int(spp)
    if d["type"] in PLUGINS:
        given = {k: d[k] for k in ("film_width", "film_height", "film_offset_x", "film_offset_y") if k in d}
        want = {"film_width": int(width), "film_height": int(height), "film_offset_x": 0, "film_offset_y": 0}
        if any(v != want[k] for k, v in given.items()):
            shown = ", ".join(f"{k}={v}" for k, v in given.items())
            raise ValueError(f"sampler {d['type']!r}: {shown} is not the battery's film, {width}x{height} px from "
                             f"(0, 0): leave the film binding out, or set the film with --width and --height")
        d["film_width"], d["film_height"] = int(width), int(height)
    return d


def load_sampler(spec: str | dict, spp: int, width: int, height: int):
    """Load the sampler (registering our plugins first); raises ValueError for an unknown plugin, options
    the plugin refuses, or a scalar variant (the battery draws wavefronts)."""
    import mitsuba as mi

    from ..samplers import register
    name = variant()
    if not (name.startswith("llvm_") or name.startswith("cuda_")):
        raise ValueError(f"variant: vcsampler check draws wavefronts and needs an llvm_* or cuda_* variant, "
                         f"not {name!r}")
    register()
    d = sampler_dict(spec, spp, width, height)
    try:
        return mi.load_dict(d)
    except Exception as exc:  # Mitsuba raises RuntimeError for unknown plugins / bad properties
        raise ValueError(f"sampler {d!r} does not load: {mitsuba_error(exc)}") from exc


def _draw_one(sampler, seed: int, lanes: int, spp: int, pattern: Sequence[int], start: int = 0,
              stop: int | None = None, reseed: bool = True) -> np.ndarray:
    """Seed (unless ``reseed`` is False) and draw calls ``pattern[start:stop]``: ``(lanes, dims)`` float32."""
    import drjit as dr
    if reseed:
        sampler.set_samples_per_wavefront(spp)
        sampler.seed(int(seed), int(lanes))
    vals = []
    for size in pattern[start:stop]:
        vals.append(sampler.next_1d() if size == 1 else sampler.next_2d())
    dr.eval(vals)
    cols = []
    for size, v in zip(pattern[start:stop], vals):
        if size == 1:
            cols.append(np.asarray(v, dtype=np.float32))
        else:
            cols.append(np.asarray(v.x, dtype=np.float32))
            cols.append(np.asarray(v.y, dtype=np.float32))
    out = np.stack(cols, axis=1) if cols else np.empty((lanes, 0), np.float32)
    if out.shape[0] != lanes:
        raise RuntimeError(f"the sampler returned {out.shape[0]} lanes for a wavefront of {lanes}")
    return out


def draw_samples(sampler, seeds: Sequence[int], width: int, height: int, spp: int,
                 pattern: Sequence[int], track_kernels: bool = False):
    """``samples[k, lane, dim]`` for every seed, and (with ``track_kernels``) the JIT launches per seed.

    Kernel records: a list (one per seed) of ``(hash, cache_hit)`` of the JIT kernels launched while
    seeding and drawing that seed (``dr.JitFlag.KernelHistory``).
    """
    import drjit as dr
    lanes = width * height * spp
    dims = sum(pattern)
    out = np.empty((len(seeds), lanes, dims), dtype=np.float32)
    kernels = []
    old = dr.flag(dr.JitFlag.KernelHistory)
    if track_kernels:
        dr.set_flag(dr.JitFlag.KernelHistory, True)
        dr.kernel_history_clear()
    try:
        for k, s in enumerate(seeds):
            out[k] = _draw_one(sampler, s, lanes, spp, pattern)
            if track_kernels:
                kernels.append([(h.get("hash"), bool(h.get("cache_hit")))
                                for h in dr.kernel_history() if h.get("type") == dr.KernelType.JIT])
    finally:
        dr.set_flag(dr.JitFlag.KernelHistory, old)
    return out, kernels


def _contract_tests(sampler, seeds, width, height, spp, pattern, samples, kernels) -> list[TestResult]:
    lanes = width * height * spp
    out = []
    # same seed, same bits: re-seed with the first seed after all the others
    again = _draw_one(sampler, seeds[0], lanes, spp, pattern)
    same = np.array_equal(again.view(np.uint32), samples[0].view(np.uint32))
    ndiff = int((again.view(np.uint32) != samples[0].view(np.uint32)).sum())
    out.append(TestResult("replay", f"seed {seeds[0]} again", PASS if same else FAIL, "differing values",
                          ndiff, in_family=False, note=f"after {len(seeds) - 1} other seeds"))
    # clone: a clone seeded afresh reproduces; a clone taken mid-stream continues identically and does
    # not disturb the original
    half = max(1, len(pattern) // 2)
    d_half = sum(pattern[:half])
    try:
        c = sampler.clone()
        fresh = _draw_one(c, seeds[0], lanes, spp, pattern)
        ok_fresh = np.array_equal(fresh.view(np.uint32), samples[0].view(np.uint32))
        _draw_one(sampler, seeds[0], lanes, spp, pattern, 0, half)
        c2 = sampler.clone()
        rest_clone = _draw_one(c2, None, lanes, spp, pattern, half, None, reseed=False)
        rest_orig = _draw_one(sampler, None, lanes, spp, pattern, half, None, reseed=False)
        ref = samples[0][:, d_half:]
        ok_mid = np.array_equal(rest_clone.view(np.uint32), ref.view(np.uint32))
        ok_orig = np.array_equal(rest_orig.view(np.uint32), ref.view(np.uint32))
        bad = [name for name, ok in (("fresh clone", ok_fresh), ("mid-stream clone", ok_mid),
                                     ("original after cloning", ok_orig)) if not ok]
        out.append(TestResult("clone", "fresh + mid-stream", FAIL if bad else PASS, "mismatching cases",
                              len(bad), in_family=False, note=("differs: " + ", ".join(bad)) if bad else
                              f"clone after {half} calls continues identically"))
    except Exception as exc:
        out.append(TestResult("clone", "fresh + mid-stream", FAIL, note=f"clone failed: {exc}"[:200],
                              in_family=False))
    # recompilation: seeds 0 and 1 may compile; later seeds must only launch kernels seen before
    if len(kernels) < 3:
        out.append(TestResult("recompile", "seeds 2..", INFO, note="needs at least 3 seeds", in_family=False))
    else:
        seen = {h for ks in kernels[:2] for h, _ in ks}
        later = [(h, hit) for ks in kernels[2:] for h, hit in ks]
        new = {h for h, _ in later if h not in seen}
        misses = sum(1 for _, hit in later if not hit)
        n_first = len(kernels[0])
        status = FAIL if (new or misses) else PASS
        out.append(TestResult("recompile", f"seeds 2..{len(kernels) - 1}", status, "new kernels",
                              len(new), in_family=False,
                              note=f"{len(later)} launches, {misses} cache misses; {n_first} kernels per seed"))
    return out


def _validate_ints(**kw):
    for pname, (v, lo) in kw.items():
        check_int(v, pname, lo)


def check_sampler(sampler: str | dict = "independent", spp: int = DEFAULT_SPP, dims: int = DEFAULT_DIMS,
                  seeds: int = DEFAULT_SEEDS, width: int = DEFAULT_WIDTH, height: int = DEFAULT_HEIGHT, *,
                  pattern: Sequence[int] | None = None, first_seed: int = 0, alpha: float = ALPHA,
                  expect_neighbours: str | None = None, name: str | None = None) -> BatteryReport:
    """Run the whole battery on one sampler; returns a :class:`~vcsampler.check.battery.BatteryReport`.

    ``sampler``: a plugin name (``"stratified"``, ``"vcsampler"``, ...) or a Mitsuba dict;
    ``spp`` samples per pixel (the sampler may round it: the count it uses is tested), ``dims`` the
    number of dimensions drawn (calls in ``pattern``, default :data:`DEFAULT_PATTERN`), ``seeds`` the
    number of seeds ``first_seed, first_seed + 1, ...``, on a ``width x height`` film.  The neighbour
    test draws a second sampler at 1 spp.
    ``expect_neighbours``: ``None``, ``"white"`` or ``"blue"`` (see :func:`~vcsampler.check.battery.run_battery`).
    ``name``: label of the sampler in the report (default: its plugin type).
    """
    _validate_ints(spp=(spp, 1), width=(width, 1), height=(height, 1))
    t0 = time.perf_counter()
    smp = load_sampler(sampler, spp, width, height)
    try:
        smp1 = load_sampler(sampler, 1, width, height)
    except ValueError:
        smp1 = None
    load_time = time.perf_counter() - t0
    label = name or (sampler if isinstance(sampler, str) else sampler["type"])
    rep = check_sampler_object(smp, spp, dims, seeds, width, height, pattern=pattern, first_seed=first_seed,
                               alpha=alpha, expect_neighbours=expect_neighbours, name=label,
                               neighbour_sampler=smp1)
    rep.params["sampler"] = sampler
    rep.timings = {"load": load_time, **rep.timings, "total": rep.timings["total"] + load_time}
    return rep


def check_sampler_object(smp, spp: int, dims: int = DEFAULT_DIMS, seeds: int = DEFAULT_SEEDS,
                         width: int = DEFAULT_WIDTH, height: int = DEFAULT_HEIGHT, *,
                         pattern: Sequence[int] | None = None, first_seed: int = 0,
                         alpha: float = ALPHA, expect_neighbours: str | None = None,
                         name: str = "sampler", neighbour_sampler=None) -> BatteryReport:
    """:func:`check_sampler` for a sampler object already loaded (anything with Mitsuba's sampler API:
    ``sample_count``, ``set_samples_per_wavefront``, ``seed``, ``next_1d``, ``next_2d``, ``clone``).

    ``spp`` is the requested count (reported against ``smp.sample_count()``); ``neighbour_sampler``: the
    same sampler at 1 spp for the neighbour test (default: sample 0 of each pixel of ``smp``).
    """
    _validate_ints(spp=(spp, 1), dims=(dims, 1), seeds=(seeds, 1), width=(width, 1), height=(height, 1),
                   first_seed=(first_seed, 0))
    if first_seed + seeds > 2 ** 32:
        raise ValueError(f"seeds: first_seed + seeds must stay below 2^32, got {first_seed + seeds}")
    pat = draw_pattern(dims, pattern or DEFAULT_PATTERN)
    used = int(smp.sample_count())
    if width * height * used > MAX_LANES:
        raise ValueError(f"width*height*spp: {width}*{height}*{used} lanes exceed {MAX_LANES}")
    seed_list = [first_seed + k for k in range(seeds)]
    t_start = time.perf_counter()
    samples, kernels = draw_samples(smp, seed_list, width, height, used, pat, track_kernels=True)
    t_drawn = time.perf_counter()
    extra = _contract_tests(smp, seed_list, width, height, used, pat, samples, kernels)
    extra.append(TestResult("sample-count", f"requested {spp}", INFO, "used", used, in_family=False,
                            note="" if used == spp else f"the sampler rounds {spp} to {used}"))
    nb = None
    if neighbour_sampler is not None:
        # neighbours at 1 spp (the sampler may round 1 up: then sample 0 of each pixel)
        used1 = int(neighbour_sampler.sample_count())
        nb_all, _ = draw_samples(neighbour_sampler, seed_list, width, height, used1, pat)
        nb = nb_all[:, ::used1, :]
    t_contract = time.perf_counter()
    results = run_battery(samples, width, height, used, pattern=pat, neighbour_samples=nb,
                                expect_neighbours=expect_neighbours, alpha=alpha, extra=extra)
    t_end = time.perf_counter()
    params = {"sampler": name, "width": width, "height": height, "spp": used, "spp_requested": spp,
              "dims": dims, "seeds": seeds, "first_seed": first_seed, "pattern": list(pat)}
    timings = {"draw": t_drawn - t_start, "contract+1spp": t_contract - t_drawn, "statistics": t_end - t_contract,
               "total": t_end - t_start}
    return BatteryReport(name, results, params, alpha, timings)


def check_samplers(samplers: Sequence[str | dict], **kwargs) -> list[BatteryReport]:
    """:func:`check_sampler` for each sampler (same keyword arguments)."""
    return [check_sampler(s, **kwargs) for s in samplers]


__all__ = ["check_sampler", "check_samplers", "check_sampler_object", "draw_samples", "draw_pattern", "sampler_dict",
           "DEFAULT_PATTERN"]
