"""Shared test setup: a mask cache inside the checkout, the Mitsuba variant fixtures, shared helpers.

Fixtures
--------
``mi_variant``   the variant the tests render with (``llvm_ad_rgb`` when LLVM >= 17, else ``scalar_rgb``)
``jit_variant``  the same, skipping the test in a scalar variant (for code that draws wavefronts)
``mi``           the ``mitsuba`` module with the project's sampler plugins registered
``vs``           ``vcsampler.samplers``
``error_chain``  ``error_chain(exc)``: the messages of an exception and its causes
``position_scene``  ``position_scene(mi, w, h, spp, ...)``: a scene whose AOV image is each pixel's
                 mean sample position (see :func:`_position_scene`)
``position_xml``  ``position_xml(w, h, spp, sensors=1, block_size=None)``: the same as scene XML, with
                 ``sensors`` sensors of growing film size
``eval_script``  ``eval_script(name)``: the checkout's ``eval/<name>.py`` as a module, or the test
                 skipped where there is none (an installed wheel has no ``eval/``)

Tests marked ``slow`` run the evaluation harness, the paper reproduction or the sampler battery end
to end; ``pytest -m "not slow"`` leaves them out.
"""
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("VCSAMPLER_CACHE", str(ROOT / ".cache" / "masks"))


@pytest.fixture(scope="session")
def mi_variant():
    """The Mitsuba variant tests render with (``llvm_ad_rgb`` when LLVM >= 17, else ``scalar_rgb``)."""
    import vcsampler
    return vcsampler.variant()


@pytest.fixture(scope="session")
def jit_variant(mi_variant):
    """The wavefront variant of the session; skips the test where only a scalar variant runs."""
    if not (mi_variant.startswith("llvm_") or mi_variant.startswith("cuda_")):
        pytest.skip(f"the test draws wavefronts; variant {mi_variant} is scalar")
    return mi_variant


@pytest.fixture(scope="session")
def mi(mi_variant):
    """``mitsuba`` in the session's variant, with the project's sampler plugins registered."""
    import mitsuba

    import vcsampler.samplers
    vcsampler.samplers.register()
    return mitsuba


@pytest.fixture(scope="session")
def vs(mi):
    """``vcsampler.samplers`` (registered for the session's variant)."""
    import vcsampler.samplers
    return vcsampler.samplers


def _error_chain(exc) -> str:
    """Messages of an exception and its causes (mi.render wraps a plugin's error in its own)."""
    out = []
    while exc is not None:
        out.append(str(exc))
        exc = exc.__cause__ or exc.__context__
    return " | ".join(out)


@pytest.fixture(scope="session")
def error_chain():
    return _error_chain


def _position_scene(mi, w, h, spp, sampler="vcsampler", spp_pass=None, crop=None, border=False,
                    rfilter="box", seed=0):
    """A scene dict whose ``aov`` image is the mean world position of each pixel's samples.

    An orthographic camera looks at a plane filling the view, so the position is affine in the film
    coordinate of the sample: the image shows where the sampler put each pixel's samples.
    ``spp_pass``: the integrator's ``samples_per_pass``; ``crop``: ``(x, y, w, h)`` of a film crop;
    ``border``: the film's ``sample_border``.
    """
    film = {"type": "hdrfilm", "width": w, "height": h, "rfilter": {"type": rfilter},
            "pixel_format": "rgb", "sample_border": border}
    if crop:
        film.update(crop_offset_x=crop[0], crop_offset_y=crop[1], crop_width=crop[2], crop_height=crop[3])
    integ = {"type": "aov", "aovs": "pp:position"}
    if spp_pass:
        integ["samples_per_pass"] = spp_pass
    T = mi.ScalarTransform4f
    return {"type": "scene", "integrator": integ,
            "sensor": {"type": "orthographic",
                       "to_world": T().look_at(origin=[0, 0, 1], target=[0, 0, 0], up=[0, 1, 0]),
                       "film": film, "sampler": {"type": sampler, "sample_count": spp, "seed": seed,
                                                 **({"mask_size": 64} if sampler == "vcsampler" else {})}},
            "plane": {"type": "rectangle", "to_world": T().scale([10, 10, 1])}}


def _position_xml(w, h, spp, sensors=1, block_size=None):
    """:func:`_position_scene` as scene XML (orthographic sensors of ``w x h``, ``2w x 2h``, ... pixels,
    each with its own, identical ``vcsampler`` declaration; the integrator's ``block_size`` if given)."""
    bs = f'<integer name="block_size" value="{block_size}"/>' if block_size else ""
    sensor = ('<sensor type="orthographic"><transform name="to_world"><lookat origin="0,0,1" target="0,0,0" '
              'up="0,1,0"/></transform><film type="hdrfilm"><integer name="width" value="{w}"/><integer '
              'name="height" value="{h}"/><string name="pixel_format" value="rgb"/><rfilter type="box"/></film>'
              f'<sampler type="vcsampler"><integer name="sample_count" value="{spp}"/><integer name="mask_size" '
              'value="64"/></sampler></sensor>')
    return (f'<scene version="3.0.0"><integrator type="aov"><string name="aovs" value="pp:position"/>{bs}'
            f'</integrator>{"".join(sensor.format(w=w << k, h=h << k) for k in range(sensors))}<shape '
            'type="rectangle"><transform name="to_world"><scale x="10" y="10" z="1"/></transform></shape></scene>')


@pytest.fixture(scope="session")
def position_xml():
    return _position_xml


@pytest.fixture(scope="session")
def position_scene():
    return _position_scene


def _eval_script(name: str):
    import importlib.util
    path = ROOT / "eval" / f"{name}.py"
    if not path.exists():
        pytest.skip(f"needs the checkout's eval/{name}.py (not in the wheel)")
    spec = importlib.util.spec_from_file_location(f"eval_{name}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def eval_script():
    return _eval_script
