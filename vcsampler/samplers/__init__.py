"""Mitsuba 3 sampler plugins: ``vcsampler``, ``bestcandidate`` and ``zsobol``.

* :func:`register` -- register the plugins with ``mi.register_sampler`` for the active variant (selects
  one with :func:`vcsampler.variant` when none is active), and again for every variant Mitsuba
  switches to later.  ``import vcsampler`` calls it when a variant is already active and otherwise has
  it called once Mitsuba is imported and a variant set; :func:`load_file` / :func:`load_dict` call it
  every time.
* :func:`register_subclass` -- register a subclass of one of them (a diagnostic variant of a plugin, as
  the scripts of ``eval/`` define) under a name of its own, wavefront variants only.
* :func:`bind` -- tell the samplers of a loaded scene the film they render (Mitsuba does not pass the
  film size to samplers).  :func:`load_file` / :func:`load_dict` load and bind in one step.

Switching a scene to the sampler is one line of XML::

    <sampler type="vcsampler"><integer name="sample_count" value="16"/></sampler>

then ``scene = vcsampler.load_file("scene.xml")`` and ``mi.render(scene)``.
"""
from __future__ import annotations

import contextlib
import importlib
import re

from ..variants import variant
from .base import variant_class
from .binding import FilmGrid, UnboundSamplerError, film_grid

__all__ = ["BUILTIN", "PLUGINS", "FilmGrid", "SharedSamplerError", "UnboundSamplerError", "bind",
           "emitters_sample_images", "film_grid", "load_dict", "load_file", "plugin_class", "register",
           "register_subclass"]

#: Mitsuba's own samplers (the baselines of the evaluation and of the test battery)
BUILTIN = ("independent", "stratified", "multijitter", "orthogonal", "ldsampler")
#: this package's plugins: name -> (module of this package, plain plugin class)
PLUGINS = {"vcsampler": ("vcsampler", "VCSampler"), "bestcandidate": ("bestcandidate", "BestCandidateSampler"),
           "zsobol": ("zsobol", "ZSobolSampler")}


def _plain_class(name: str) -> type:
    module, cls = PLUGINS[name]
    return getattr(importlib.import_module(f".{module}", __name__), cls)


_registered: set[str] = set()


def register() -> list[str]:
    """Register the sampler plugins for the active Mitsuba variant; returns their names.

    Selects a variant with :func:`vcsampler.variant` when none is active.  Also asks Mitsuba to call
    it again after every later ``mi.set_variant`` (``mi.detail.add_variant_callback``), so that the
    plugins are there in whatever variant a scene is loaded.
    """
    import mitsuba as mi
    install_variant_hook(mi)
    if mi.variant() is None:
        variant()
    names = []
    for name in PLUGINS:
        cls = variant_class(_plain_class(name))
        mi.register_sampler(name, (lambda c: (lambda props: c(props)))(cls))
        names.append(name)
    _registered.add(mi.variant())
    return names


def register_subclass(name: str, plain_class: type, who: str) -> str:
    """Register ``plain_class`` (a plain, variant-independent subclass of one of :data:`PLUGINS`' classes)
    under ``name`` in the active variant, after the plugins themselves; returns ``name``.  ``who`` names
    the caller in the error raised for a scalar variant (the subclasses draw wavefronts)."""
    import mitsuba as mi
    if not str(mi.variant()).startswith(("llvm", "cuda")):
        raise ValueError(f"{who}: a llvm or cuda variant is needed, not {mi.variant()}")
    register()
    cls = variant_class(plain_class)
    mi.register_sampler(name, lambda props: cls(props))
    return name


def _on_variant_change(old, new) -> None:
    if new is not None and new not in _registered:
        register()


def install_variant_hook(mi) -> None:
    """Have Mitsuba register the plugins in every variant it switches to (idempotent)."""
    from .. import _hook_mitsuba
    _hook_mitsuba(mi)


def mitsuba_error(exc) -> str:
    """One line saying why Mitsuba could not load something (its message, without the traceback).

    A plugin's own exception (e.g. ``vcsampler: property 'pattern' must be one of ...``) comes back
    inside Mitsuba's parser error with a traceback (its last line is the message), or as the cause of
    the error ``mi.render`` raises (the innermost cause is used).  An unknown plugin
    of this package gets a hint on how to register it.
    """
    while (exc.__cause__ or exc.__context__) is not None:  # mi.render wraps a plugin's error in its own
        exc = exc.__cause__ or exc.__context__
    text = str(exc).strip()
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if not lines:
        return type(exc).__name__
    if "Traceback (most recent call last)" in text:
        last = lines[-1]
        head, sep, msg = last.partition(": ")
        return msg if sep and head.replace(".", "").replace("_", "").isalnum() else last
    line = re.sub(r"\[[A-Za-z0-9_]+\.(cpp|h):\d+\]\s*", "", " ".join(lines))
    line = re.sub(r"\[PluginManager\]\s*", "", line)
    found = re.search(r'Plugin "([A-Za-z0-9_]+)" not found', line)
    if found and found.group(1) in PLUGINS:
        line += (" (vcsampler's plugins are registered for the active variant by vcsampler.register() or "
                 "vcsampler.load_file/load_dict; the C++ 'mitsuba' command cannot load Python plugins: "
                 "use 'vcsampler render')")
    return line


def plugin_class(name: str):
    """The ``mi.Sampler`` class of plugin ``name`` for the active variant."""
    register()
    return variant_class(_plain_class(name))


def is_screen_sampler(sampler) -> bool:
    """Is ``sampler`` one of this package's screen-space samplers (which must be bound to a film)?"""
    return hasattr(sampler, "bind_film") and hasattr(sampler, "film_grid")


class SharedSamplerError(ValueError):
    """One screen-space sampler object serves sensors whose films differ: it can be bound to one only."""


def bind(scene_or_sensor, block_size: int | None = None):
    """Bind the screen-space samplers of a scene's sensors (or of one sensor) to their films.

    ``block_size``: the integrator's ``block_size`` if the scene sets one (scalar variants only; rounded up
    to a power of two, as Mitsuba does; an integrator object does not tell it, so a scene loaded with
    Mitsuba's own loader needs it here, :func:`load_file` / :func:`load_dict` read it from the scene).
    A scene whose integrator is a particle tracer (``ptracer``) numbers its lanes over the whole film
    (:func:`~vcsampler.samplers.binding.particle_grid`; refused in scalar variants).  Returns the argument.
    Raises :class:`SharedSamplerError` when one sampler object serves sensors whose films differ
    (Mitsuba's loader merges identical ``<sampler>`` declarations into one object; :func:`load_file` /
    :func:`load_dict` then load the scene again without that merging).
    """
    import mitsuba as mi
    if isinstance(scene_or_sensor, mi.Scene):
        sensors = scene_or_sensor.sensors()
    elif isinstance(scene_or_sensor, mi.Sensor):
        sensors = [scene_or_sensor]
    else:
        raise ValueError(f"bind: expected a mitsuba Scene or Sensor, got {type(scene_or_sensor).__name__}")
    scene = scene_or_sensor if isinstance(scene_or_sensor, mi.Scene) else None
    images = emitters_sample_images(scene) if scene is not None else None
    particles = is_particle_tracer(scene.integrator()) if scene is not None else None
    grids = {}
    for sensor in sensors:
        sampler = sensor.sampler()
        if is_screen_sampler(sampler):
            grid = film_grid(sensor.film())
            if grids.setdefault(id(sampler), grid) != grid:
                raise SharedSamplerError(
                    f"bind: one {sampler.PLUGIN} sampler serves sensors whose films differ ({grid.width}x"
                    f"{grid.height} and {grids[id(sampler)].width}x{grids[id(sampler)].height} pixels); give "
                    f"each sensor a sampler of its own (not one <ref>), or load with optimize=False so that "
                    f"Mitsuba does not merge identical <sampler> declarations")
    for sensor in sensors:
        sampler = sensor.sampler()
        if is_screen_sampler(sampler):
            sampler.bind_film(sensor.film(), block_size, images, particles)
    return scene_or_sensor


def is_particle_tracer(integrator) -> bool:
    """Whether ``integrator`` traces particles from the emitters (an ``AdjointIntegrator``: ``ptracer``),
    whose lanes are light paths rather than pixels (:func:`~vcsampler.samplers.binding.particle_grid`)."""
    import mitsuba as mi
    return isinstance(integrator, mi.AdjointIntegrator)


@contextlib.contextmanager
def bound_for(scene, integrator):
    """The scene's screen-space samplers bound for a render with ``integrator`` instead of the scene's own
    integrator, and bound back afterwards: a particle tracer numbers its lanes over the whole film, a
    per-pixel integrator over the film's pixels (the harness renders its denoiser's AOVs so)."""
    own, other = is_particle_tracer(scene.integrator()), is_particle_tracer(integrator)
    pairs = [(s.sampler(), s.film()) for s in scene.sensors() if is_screen_sampler(s.sampler())]
    if own == other or not pairs:
        yield scene
        return
    for sampler, film in pairs:
        sampler.bind_film(film, None, None, other)
    try:
        yield scene
    finally:
        for sampler, film in pairs:
            sampler.bind_film(film, None, None, own)


def emitters_sample_images(scene) -> bool:
    """Whether an emitter of ``scene`` samples an image: an environment map, or an emitter whose radiance
    (or other parameter) is a bitmap -- a ``TensorXf`` among its traversed parameters.  Such emitters make
    the 2D emitter sample meet axis-aligned regions (the map's piecewise-constant warp, the texels), where
    the lattice arranges the error best (``vcsampler`` property ``shading_set``)."""
    import mitsuba as mi
    for emitter in scene.emitters():
        params = mi.traverse(emitter)
        if any(isinstance(params[k], mi.TensorXf) for k in params.keys()):
            return True
    return False


#: keywords of ``mi.load_file`` / ``mi.load_dict`` that are not scene parameters
LOADER_OPTIONS = ("update_scene", "parallel", "optimize")


def _load(load, source, kwargs, block_size):
    """``load(source, **kwargs)`` bound to the films; loaded again with ``optimize=False`` when Mitsuba's
    merging of identical objects gave sensors with different films one sampler (unless the caller chose
    ``optimize``)."""
    import mitsuba as mi
    register()
    obj = load(source, **kwargs)
    if not isinstance(obj, (mi.Scene, mi.Sensor)):
        return obj
    block_size = block_size if isinstance(obj, mi.Scene) else None
    try:
        return bind(obj, block_size)
    except SharedSamplerError:
        if "optimize" in kwargs:
            raise
        return bind(load(source, **kwargs, optimize=False), block_size)


def parsed_block_size(state):
    """The ``block_size`` an integrator of a parsed scene (``mi.parser.ParserState``) sets, or None."""
    import mitsuba as mi
    for node in state.nodes:
        if node.type == mi.ObjectType.Integrator and "block_size" in node.props:
            return int(node.props["block_size"])
    return None


def _scalar_block_size(parse, source, params):
    """The ``block_size`` an integrator of ``source`` sets, parsed by Mitsuba's ``parse`` (``mi.parser.parse_file``
    or ``parse_dict``), or None.  Read only in scalar variants, the only ones whose samplers need it
    (:func:`decode_scalar_seed`)."""
    import drjit as dr
    import mitsuba as mi
    if dr.is_jit_v(mi.Float):
        return None
    params = {k: v for k, v in params.items() if k not in LOADER_OPTIONS}
    return parsed_block_size(parse(mi.parser.ParserConfig(mi.variant()), source, **params))


def file_block_size(path, **params):
    """The ``block_size`` an integrator of the scene file sets (its ``$`` parameters ``params``), or None;
    read only in scalar variants (:func:`_scalar_block_size`)."""
    import mitsuba as mi
    return _scalar_block_size(mi.parser.parse_file, str(path), params)


def load_file(path, **params):
    """``mi.load_file(path, **params)`` with the plugins registered for the active variant and the samplers
    bound to their films (``params``: Mitsuba's, e.g. ``parallel=False``; in scalar variants the integrator's
    ``block_size`` is read from the file)."""
    import mitsuba as mi
    return _load(mi.load_file, str(path), params, file_block_size(path, **params))


def load_dict(d, **kwargs):
    """``mi.load_dict(d)`` with the plugins registered for the active variant; a scene or sensor gets its
    samplers bound to their films."""
    import mitsuba as mi
    block_size = _scalar_block_size(mi.parser.parse_dict, d, {}) if isinstance(d, dict) else None
    return _load(mi.load_dict, d, kwargs, block_size)
