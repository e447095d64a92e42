"""The Mitsuba variant guard: never let an old libLLVM abort the process; fall back to scalar_rgb."""
import glob
import os
import subprocess
import sys
import textwrap

import pytest

SNIPPET = textwrap.dedent("""
    import warnings
    warnings.simplefilter("always")
    import vcsampler
    with warnings.catch_warnings(record=True) as caught:
        name = vcsampler.variant()
    import mitsuba as mi
    # render a tiny scene in the chosen variant: with a bad LLVM this must not abort the process
    img = mi.render(mi.load_dict(mi.cornell_box() | {"sensor": {"type": "perspective", "fov": 39,
        "to_world": mi.ScalarTransform4f().look_at([0, 0, 3.9], [0, 0, 0], [0, 1, 0]),
        "film": {"type": "hdrfilm", "width": 8, "height": 8},
        "sampler": {"type": "independent", "sample_count": 2}}}))
    print("VARIANT", name, mi.variant(), len(caught), [str(w.message) for w in caught])
""")


def _run(env_update):
    env = dict(os.environ)
    env.pop("VCSAMPLER_VARIANT", None)
    env.update(env_update)
    return subprocess.run([sys.executable, "-c", SNIPPET], env=env, capture_output=True, text=True, timeout=240)


def test_missing_libllvm_falls_back_to_scalar_with_one_warning():
    res = _run({"DRJIT_LIBLLVM_PATH": "/nonexistent/libLLVM.so"})
    assert res.returncode == 0, res.stderr
    line = [ln for ln in res.stdout.splitlines() if ln.startswith("VARIANT")][0]
    assert "VARIANT scalar_rgb scalar_rgb 1" in line
    assert "could not load libLLVM" in line


# libLLVM 14 is refused by Dr.Jit itself (no opaque pointers); 15 and 16 load and would abort later
OLD = sorted(glob.glob("/usr/lib/*/libLLVM-1[56].so*"))


@pytest.mark.skipif(not OLD, reason="no libLLVM 15 or 16 installed on this machine to test against")
def test_old_libllvm_is_refused_before_it_can_abort():
    res = _run({"DRJIT_LIBLLVM_PATH": OLD[0]})
    assert res.returncode == 0, res.stderr  # an LLVM 14-16 kernel would abort: "LLVM ERROR: Cannot select"
    line = [ln for ln in res.stdout.splitlines() if ln.startswith("VARIANT")][0]
    assert "VARIANT scalar_rgb scalar_rgb 1" in line and "older than 17" in line


def test_default_picks_llvm_when_recent():
    import vcsampler
    from vcsampler.variants import llvm_major
    res = _run({})
    assert res.returncode == 0, res.stderr
    line = [ln for ln in res.stdout.splitlines() if ln.startswith("VARIANT")][0]
    expected = "llvm_ad_rgb" if llvm_major() >= 17 else "scalar_rgb"
    assert f"VARIANT {expected} {expected}" in line
    assert vcsampler.llvm_ok() == (llvm_major() >= 17)


def test_cuda_variant_without_a_device_falls_back_to_its_llvm_twin():
    """No CUDA device: cuda_ad_rgb runs as llvm_ad_rgb (the same spectrum and AD), not as scalar_rgb."""
    import drjit as dr
    import mitsuba as mi

    from vcsampler.variants import llvm_major
    if dr.has_backend(dr.JitBackend.CUDA) or llvm_major() < 17 or "cuda_ad_rgb" not in mi.variants():
        pytest.skip("needs a machine without CUDA, with libLLVM >= 17 and a cuda_ad_rgb build")
    res = _run({"VCSAMPLER_VARIANT": "cuda_ad_rgb"})
    assert res.returncode == 0, res.stderr
    line = [ln for ln in res.stdout.splitlines() if ln.startswith("VARIANT")][0]
    assert "VARIANT llvm_ad_rgb llvm_ad_rgb 1" in line and "no CUDA device" in line


def test_unknown_variant_is_a_clear_error():
    import vcsampler
    with pytest.raises(ValueError, match="variant"):
        vcsampler.variant("no_such_variant")


@pytest.mark.parametrize("order", ["vcsampler first", "mitsuba first"])
def test_plugins_follow_every_set_variant(order):
    """``import vcsampler`` then ``mi.set_variant(...)`` (in either import order): the plugins load in the
    new variant with plain ``mi.load_dict``, in every variant set later too."""
    imports = "import vcsampler\nimport mitsuba as mi" if order == "vcsampler first" else \
        "import mitsuba as mi\nimport vcsampler"
    code = imports + textwrap.dedent("""
        for v in ("scalar_rgb", "scalar_spectral", "scalar_rgb"):
            mi.set_variant(v)
            s = mi.load_dict({"type": "zsobol", "sample_count": 4, "film_width": 2, "film_height": 2})
            print(v, type(s).__name__, mi.variant())
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["scalar_rgb", "ZSobolSampler", "scalar_rgb", "scalar_spectral", "ZSobolSampler",
                                "scalar_spectral", "scalar_rgb", "ZSobolSampler", "scalar_rgb"]


def test_unknown_plugin_error_says_how_to_register():
    from vcsampler.samplers import mitsuba_error
    exc = RuntimeError('[parser.cpp:1718] At string (line 4, col 6): failed to instantiate sampler plugin of '
                       'type "vcsampler": [PluginManager] Plugin "vcsampler" not found!')
    msg = mitsuba_error(exc)
    assert msg.startswith("At string (line 4, col 6)") and "vcsampler.register()" in msg and "vcsampler render" in msg
    assert "register" not in mitsuba_error(RuntimeError('[PluginManager] Plugin "nosuch" not found!'))
    inner = ValueError("vcsampler: property 'pattern' must be one of 'lattice', 'net', got 'x'")
    try:
        try:
            raise inner
        except ValueError as e:
            raise RuntimeError("drjit.custom(...): error while performing a custom operation") from e
    except RuntimeError as outer:
        assert mitsuba_error(outer) == str(inner)
