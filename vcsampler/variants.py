"""Choosing a Mitsuba variant that cannot crash the process.

Mitsuba's ``llvm_*`` variants JIT-compile kernels through the libLLVM that Dr.Jit finds at run time.
With libLLVM 14, 15 or 16 the first kernel that uses ``fminimum`` aborts the whole process
(``LLVM ERROR: Cannot select ... fminimum``), which no Python ``try`` can catch.  So the version is
checked *before* any kernel is compiled: :func:`llvm_major` asks ``drjit.detail.llvm_version()``
(which only loads the library), and :func:`variant` refuses an LLVM variant when the major version is
below :data:`MIN_LLVM`, falling back to ``scalar_rgb`` with one warning.

Dr.Jit picks its libLLVM from ``DRJIT_LIBLLVM_PATH`` or a search of the usual names; on Debian the
unversioned ``libLLVM.so`` may be an old one.  :func:`prefer_new_llvm` (called when ``vcsampler`` is
imported, before Dr.Jit initialises its LLVM backend) points ``DRJIT_LIBLLVM_PATH`` at an installed
libLLVM >= 17 when the user has not set it.
"""
from __future__ import annotations

import glob
import os
import re
import warnings

MIN_LLVM = 17
DEFAULT_VARIANT = "llvm_ad_rgb"
FALLBACK_VARIANT = "scalar_rgb"

#: render time of the project's samplers over Mitsuba's ``independent`` in ``scalar_rgb``, measured by
#: ``eval/bench_samplers.py --scalar`` (64x64 Cornell box, 4 spp, 2 cores: 24-25x; docs/samplers.md)
SCALAR_SLOWDOWN = 25

_warned = False


def _candidate_libllvm() -> list[str]:
    """Installed ``libLLVM`` shared objects whose file name shows a major version >= MIN_LLVM, newest first."""
    found = []
    for pattern in ("/usr/lib/x86_64-linux-gnu/libLLVM*.so*", "/usr/lib/aarch64-linux-gnu/libLLVM*.so*",
                    "/usr/lib/llvm-*/lib/libLLVM*.so*", "/usr/local/lib/libLLVM*.so*"):
        for path in glob.glob(pattern):
            m = re.search(r"libLLVM[-.](?:so\.)?(\d+)", os.path.basename(path))
            if m and int(m.group(1)) >= MIN_LLVM:
                found.append((int(m.group(1)), path))
    return [p for _, p in sorted(found, reverse=True)]


def prefer_new_llvm() -> None:
    """Set ``DRJIT_LIBLLVM_PATH`` to an installed libLLVM >= 17 unless the user chose one already.

    Only effective before Dr.Jit has initialised its LLVM backend (i.e. call it before creating LLVM
    arrays); harmless afterwards.
    """
    if os.environ.get("DRJIT_LIBLLVM_PATH"):
        return
    cands = _candidate_libllvm()
    if cands:
        os.environ["DRJIT_LIBLLVM_PATH"] = cands[0]


def llvm_major() -> int:
    """Major version of the libLLVM that Dr.Jit loaded, or -1 when none could be loaded."""
    try:
        import drjit as dr
        return int(dr.detail.llvm_version()[0])
    except Exception:  # pragma: no cover - drjit missing or very old
        return -1


def llvm_ok() -> bool:
    """True when Dr.Jit's LLVM backend is present and recent enough (>= MIN_LLVM) to run Mitsuba."""
    return llvm_major() >= MIN_LLVM


def variant(name: str | None = None) -> str:
    """Select (and return) a Mitsuba variant that is safe on this machine.

    ``name=None``: keep the variant already set, else ``$VCSAMPLER_VARIANT``, else ``llvm_ad_rgb``.
    An ``llvm_*`` variant is refused when Dr.Jit's libLLVM is older than 17 (or missing): a single
    ``RuntimeWarning`` is issued and ``scalar_rgb`` is used instead.  A ``cuda_*`` variant is refused
    likewise when no CUDA device is present; it falls back to its ``llvm_*`` twin where that one runs.
    """
    global _warned
    import mitsuba as mi

    current = mi.variant()
    if name is None:
        if current is not None and _safe(current)[0]:
            return current
        name = os.environ.get("VCSAMPLER_VARIANT") or DEFAULT_VARIANT
    if name not in mi.variants():
        raise ValueError(f"variant: {name!r} is not a Mitsuba variant of this build; "
                         f"choose one of {', '.join(mi.variants())}")
    ok, why = _safe(name)
    if not ok:
        # a cuda variant falls back to its llvm twin (same spectrum and AD) where that one runs
        twin = "llvm_" + name[len("cuda_"):] if name.startswith("cuda_") else None
        fallback = twin if twin in mi.variants() and _safe(twin)[0] else FALLBACK_VARIANT
        if not _warned:
            slow = (f", where the project's samplers render about {SCALAR_SLOWDOWN}x slower than Mitsuba's "
                    f"'independent' (install Debian's libllvm19, or set DRJIT_LIBLLVM_PATH to libLLVM >= "
                    f"{MIN_LLVM})" if fallback == FALLBACK_VARIANT else "")
            warnings.warn(f"vcsampler: {why}; falling back to the {fallback!r} variant{slow}", RuntimeWarning,
                          stacklevel=2)
            _warned = True
        name = fallback
    if current != name:
        mi.set_variant(name)
    return name


def _safe(name: str) -> tuple[bool, str]:
    if name.startswith("llvm_"):
        major = llvm_major()
        if major < 0:
            return False, "Dr.Jit could not load libLLVM, so the LLVM variants cannot run"
        if major < MIN_LLVM:
            return False, (f"Dr.Jit loaded libLLVM {major}, older than {MIN_LLVM}; Mitsuba's LLVM variants "
                           f"would abort the process ('LLVM ERROR: Cannot select ... fminimum')")
    if name.startswith("cuda_"):
        import drjit as dr
        if not dr.has_backend(dr.JitBackend.CUDA):
            return False, "no CUDA device is available for the cuda variants"
    return True, ""
