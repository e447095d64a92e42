"""What the harness renders: its built-in procedural scenes and any Mitsuba scene file of the user's.

Both kinds are *scene sources* with one interface, so the references, the renders and the report
treat them alike:

``label``
    the scene's name in the report, the CSVs and the plot file names;
``key``
    its part of every cache path: it changes whenever the rendered image could change;
``resolution``
    ``(width, height)`` of the rendered (cropped) image;
``load(sampler, assets_dir)``
    the ``mi.Scene`` with the sensor's sampler replaced by the plugin dict ``sampler``, loaded with
    ``parallel=False``: Mitsuba's parallel loading can order the emitters differently from process to
    process, and with them the image of a given seed, so every load of the harness is serial.

Loading and rendering use one Dr.Jit thread (:func:`load_threads`, :func:`render_threads`).  With two,
a path-traced scene file rendered a few ulps differently in a contiguous run of pixels in about 3 % of
the renders (12 of 400 renders of one 16x16 scene in one process, the same seed each time; 0 of 400
with one thread), and a scene with a PLY mesh and a bitmap texture loaded with two threads after other
renders in the same process rendered, in 2 of 10 processes, a whole different image for the same
seed (0 of 8 loaded with one thread).  A scene with an ``envmap`` emitter is loaded with two threads:
one deadlocks Mitsuba 3.9.1's envmap loading (its renders still use one); so does an OpenEXR
``bitmap`` texture, so a scene file with one is loaded with two threads too, and the built-in scenes'
textures are PFM.  Parallelism comes from the
worker processes.  Scene files are parsed without Mitsuba's mesh-merging transforms (``load_file``
runs them): with them, a path-traced scene with a PLY mesh rendered 3 different images for one seed
in 4 fresh processes; without them, one.

:class:`BuiltinScene` wraps a scene of :mod:`.scenes`.  :class:`SceneSpec` is what the user asks for
(``vcsampler eval --scene FILE.xml -D key=value --size W H --crop X Y W H``); :func:`prepare_file`
checks it once in the main process -- the file parses, has a sensor with an ``hdrfilm`` and an
integrator, every file it loads exists -- and returns a :class:`FileScene`, whose ``key`` hashes the
contents of the scene file, of every file it includes and every file it loads (meshes, textures,
environment maps), the parameters, the film and crop and the Mitsuba variant.  Relative paths
resolve against the scene file's folder (as ``mitsuba scene.xml`` does); the worker loads the file
with those paths made absolute, so it does not depend on the worker's working directory.
"""
from __future__ import annotations

import contextlib
import hashlib
import re
from dataclasses import dataclass, field
from pathlib import Path

from . import entries, scenes

#: bump when the way a scene file is turned into a render changes: part of every file scene's key
#: (2: the sampler node added to a sensor without one; before, a file whose node list the append
#: reallocated crashed or could render with the file's default sampler under the right key)
FILE_FORMAT_VERSION = 2
_LABEL = re.compile(r"[^A-Za-z0-9_.-]+")
_MI_LOCATION = re.compile(r"\[[\w.]+:\d+\]\s*")


#: Dr.Jit threads while rendering and loading (bit-reproducible); while loading a scene with an image
RENDER_THREADS, LOAD_THREADS, ENVMAP_LOAD_THREADS = 1, 1, 2


@contextlib.contextmanager
def _threads(n: int):
    import drjit as dr
    old = dr.thread_count()
    dr.sync_thread()
    dr.set_thread_count(n)
    try:
        yield
    finally:
        dr.sync_thread()
        dr.set_thread_count(old)


def render_threads():
    """Context manager: render with :data:`RENDER_THREADS` Dr.Jit threads inside the block."""
    return _threads(RENDER_THREADS)


def load_threads(envmap: bool):
    """Context manager: load with :data:`LOAD_THREADS` Dr.Jit threads, or
    :data:`ENVMAP_LOAD_THREADS` for a scene with an ``envmap`` emitter (``envmap=True``)."""
    return _threads(ENVMAP_LOAD_THREADS if envmap else LOAD_THREADS)


#: plugins whose loading deadlocks with one Dr.Jit thread (Mitsuba 3.9.1 / Dr.Jit 1.5)
THREADED_LOAD_PLUGINS = ("envmap",)


def _needs_threads(props) -> bool:
    """A parsed scene-file node whose loading deadlocks with one Dr.Jit thread: an ``envmap`` emitter,
    or a ``bitmap`` of an OpenEXR file."""
    name = props.plugin_name()
    if name in THREADED_LOAD_PLUGINS:
        return True
    return name == "bitmap" and "filename" in props and str(props["filename"]).lower().endswith(".exr")


def _has_envmap(d) -> bool:
    """Does the scene dict ``d`` hold a plugin of :data:`THREADED_LOAD_PLUGINS` (at any depth)?"""
    return isinstance(d, dict) and (d.get("type") in THREADED_LOAD_PLUGINS
                                    or any(_has_envmap(v) for v in d.values()))


@dataclass(frozen=True)
class BuiltinScene:
    """A procedural scene of :mod:`.scenes` on a ``size`` x ``size`` film."""
    name: str
    size: int
    variant: str

    @property
    def label(self) -> str:
        return self.name

    @property
    def key(self) -> str:
        # scalar renders: Mitsuba's block size (scalar_block_size) changes the images of seeded samplers
        blocks = f"_b{tiled_block_size(self.resolution)}" if self.variant.startswith("scalar") else ""
        return f"{self.name}_v{scenes.SCENE_VERSION}_{self.size}px_{self.variant}{blocks}"

    @property
    def resolution(self) -> tuple[int, int]:
        return self.size, self.size

    @property
    def description(self) -> str:
        return scenes.DESCRIPTIONS.get(self.name, "")

    def load(self, sampler: dict, assets_dir):
        d = scenes.scene_dict(self.name, self.size, sampler, assets_dir)
        block = scalar_block_size(self.resolution)
        if block is not None:
            d["integrator"]["block_size"] = block
        with load_threads(_has_envmap(d)):
            return entries.load_scene(d)


@dataclass(frozen=True)
class SceneSpec:
    """A user's scene file as asked for: path, Mitsuba parameters, film size and crop, reference.

    ``params``: ``((key, value), ...)`` for the file's ``$key`` parameters (``-D key=value``);
    ``film``: ``(width, height)`` of the film, or None for the harness size (``--size N``: width N,
    the height keeping the film's aspect ratio); ``crop``: ``(x, y, width, height)`` in pixels of
    that film, or None for the whole film; ``reference``: an OpenEXR file to use as the reference
    instead of rendering one.
    """
    path: str
    params: tuple = ()
    film: tuple | None = None
    crop: tuple | None = None
    reference: str | None = None


@dataclass(frozen=True)
class FileScene:
    """A checked user scene file (:func:`prepare_file`): everything a worker needs to render it."""
    label: str
    path: str
    params: tuple
    film: tuple
    crop: tuple | None
    variant: str
    digest: str
    files: tuple = field(default=(), compare=False)
    reference: str | None = None

    @property
    def key(self) -> str:
        w, h = self.resolution
        return f"{self.label}_{w}x{h}_{self.digest[:16]}"

    @property
    def resolution(self) -> tuple[int, int]:
        return (self.crop[2], self.crop[3]) if self.crop else tuple(self.film)

    @property
    def description(self) -> str:
        extra = [f"parameters {', '.join(f'{k}={v}' for k, v in self.params)}"] if self.params else []
        w, h = self.film
        extra.append(f"film {w}x{h}" + (f", crop {self.crop[2]}x{self.crop[3]} at ({self.crop[0]}, "
                                       f"{self.crop[1]})" if self.crop else ""))
        return f"scene file `{self.path}` ({'; '.join(extra)}; {len(self.files)} files hashed)"

    def load(self, sampler: dict, assets_dir=None):
        with load_threads(False):
            state, config, nodes = _parse(self.path, self.params)
            _absolute_paths(state, Path(self.path).parent)
            _set_film(state.nodes[nodes["film"]], self.film, self.crop)
            _set_scalar_blocks(state, self.resolution)
            _set_sampler(state, nodes, sampler)
        with load_threads(any(_needs_threads(n.props) for n in state.nodes)):
            return _instantiate(state, config, self.path)


# --------------------------------------------------------------------------------------------------
# parsing (Mitsuba's own parser: the files it reads, the scene graph before instantiation)

def parse_define(text: str) -> tuple[str, str]:
    """``"key=value"`` (a ``-D`` argument) -> ``("key", "value")``."""
    key, eq, value = str(text).partition("=")
    key = key.strip()
    if not eq or not re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", key):
        raise ValueError(f"-D must be key=value with a parameter name as key, got {text!r}")
    return key, value.strip()


def parse_defines(texts) -> tuple:
    """Every ``-D`` argument of ``texts`` parsed (:func:`parse_define`); a key given twice is refused
    (Mitsuba would take the last one, and the order would not reach the cache key)."""
    out = tuple(parse_define(t) for t in texts)
    keys = [k for k, _ in out]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise ValueError(f"-D {twice[0]} is given more than once; give each parameter once")
    return out


def _mi_message(exc) -> str:
    """Mitsuba's error text without its ``[file.cpp:123]`` prefixes, on one line."""
    lines = [_MI_LOCATION.sub("", ln).strip() for ln in str(exc).splitlines()]
    lines = [ln for ln in lines if ln and not ln.startswith("- $")] or [str(exc)]
    # a message and its list ("Found 1 unreferenced property in ...:", "- float "fovv": 45") read as one line
    first = next((i for i, ln in enumerate(lines) if ln.startswith("- ")), len(lines))
    text = " ".join(lines[max(0, first - 1):]) if first < len(lines) else lines[-1]
    unused = re.findall(r"- \$(\S+)", str(exc))
    if unused:
        text = f"unused parameters {', '.join(unused)} (-D must name a $parameter of the file)"
    return text


def _file_resolver():
    """This thread's Mitsuba file resolver."""
    import mitsuba as mi
    return mi.file_resolver() if hasattr(mi, "file_resolver") else mi.Thread.thread().file_resolver()


@contextlib.contextmanager
def _resolving_from(folder: Path):
    """Mitsuba's file resolver with ``folder`` first inside the block, as ``mi.load_file`` has it: the
    parser reads some files itself (a ``<spectrum filename=...>``) relative to the resolver, not to the
    scene file."""
    fr = _file_resolver()
    saved = [str(fr[i]) for i in range(len(fr))]
    fr.prepend(str(folder))
    try:
        yield
    finally:
        fr.clear()
        for entry in saved:
            fr.append(entry)


#: ``<spectrum ... filename="...">`` in a scene file: a file Mitsuba's parser reads itself (its name may
#: hold ``$parameters``); ``<default name=... value=...>``: a parameter's value when ``-D`` does not set it
_SPECTRUM_FILE = re.compile(r"<spectrum\b[^>]*\bfilename\s*=\s*[\"']([^\"']+)[\"']", re.S)
_DEFAULT = re.compile(r"<default\b[^>]*\bname\s*=\s*[\"'](\w+)[\"'][^>]*\bvalue\s*=\s*[\"']([^\"']*)[\"']", re.S)


def _spectrum_files(xml_files, params: tuple, scene_folder: Path) -> list[Path]:
    """The spectrum files the scene's XML files name, as the parser finds them: ``$parameters``
    substituted (``-D`` values, else the files' ``<default>`` values), a relative name looked up
    against the scene file's folder first and then Mitsuba's file resolver -- for a name in an included
    file too, as the parser does (missing ones are skipped: the parser has refused them)."""
    texts = [Path(x).read_text(errors="replace") for x in xml_files]
    values = {k: v for t in texts for k, v in _DEFAULT.findall(t)}
    values.update(dict(params))
    fr = _file_resolver()
    roots = [Path(scene_folder)] + [Path(str(fr[i])) for i in range(len(fr))]
    out = []
    for text in texts:
        for name in _SPECTRUM_FILE.findall(text):
            name = re.sub(r"\$(\w+)", lambda m: values.get(m.group(1), m.group(0)), name)
            found = next((r / name for r in roots if (r / name).is_file()), None)
            if found is not None:
                out.append(found.resolve())
    return out


def _parse(path: str, params: tuple, film: bool = True):
    """Parse ``path`` with ``params``: ``(state, config, nodes)`` (``film``: :func:`_structure`'s); ValueError
    with one line."""
    import mitsuba as mi
    import mitsuba.parser as mp
    config = mp.ParserConfig(mi.variant())
    config.parallel = False
    try:
        with _resolving_from(Path(path).parent):  # files the parser reads itself (<spectrum filename=...>)
            state = mp.parse_file(config, str(path), **dict(params))
        # not transform_all: its mesh merging (merge_meshes / merge_equivalent) made path-traced renders
        # of a PLY-mesh scene differ from process to process (3 different images in 4 processes)
        for step in (mp.transform_upgrade, mp.transform_resolve):
            step(config, state)
    except RuntimeError as exc:
        raise ValueError(f"scene file {path}: {_mi_message(exc)}") from None
    return state, config, _structure(state, path, film)


def _refs(props) -> list[int]:
    import mitsuba as mi
    return [props[k].index() for k in props.keys()
            if props.type(k) == mi.Properties.Type.ResolvedReference]


def _structure(state, path, film: bool = True) -> dict:
    """Indices in ``state.nodes`` of the first sensor, its film and its sampler (None without one);
    ValueError when a part the harness needs is missing (``film=False``: any film, or none, will do --
    the film is then None).

    Indices, not nodes: a ``SceneNode`` (and its ``props``) taken from ``state.nodes`` is a view into
    the C++ ``std::vector``, and appending a node can reallocate it, leaving every view taken before
    pointing at freed memory (a scene file without a ``<sampler>`` crashed the worker so: segfault).
    Take a node with ``state.nodes[i]`` where it is used, after any append.
    """
    import mitsuba as mi
    types = [n.type for n in state.nodes]
    sensors = [i for i, t in enumerate(types) if t == mi.ObjectType.Sensor]
    if not sensors:
        raise ValueError(f"scene file {path}: no <sensor> (the harness renders the first sensor)")
    if mi.ObjectType.Integrator not in types:
        raise ValueError(f"scene file {path}: no <integrator> (say which one, e.g. <integrator type=\"path\"/>)")
    sensor = sensors[0]
    children = _refs(state.nodes[sensor].props)
    films = [i for i in children if types[i] == mi.ObjectType.Film]
    samplers = [i for i in children if types[i] == mi.ObjectType.Sampler]
    if film:
        if not films:
            raise ValueError(f"scene file {path}: the sensor has no <film> (add <film type=\"hdrfilm\"> with "
                             "width and height)")
        kind = state.nodes[films[0]].props.plugin_name()
        if kind != "hdrfilm":
            raise ValueError(f"scene file {path}: the film must be an hdrfilm (RGB), got {kind!r}")
    return {"sensor": sensor, "film": films[0] if films else None, "sampler": samplers[0] if samplers else None}


def _file_props(state):
    """``(node, key)`` of every string property naming a file (``filename`` and ``*_filename``)."""
    import mitsuba as mi
    for node in state.nodes:
        p = node.props
        for k in p.keys():
            if (k == "filename" or k.endswith("_filename")) and p.type(k) == mi.Properties.Type.String:
                yield node, k


def _loaded_files(state, path) -> list[Path]:
    """Every file the scene loads, resolved against the scene's folder; ValueError for a missing one."""
    import mitsuba.parser as mp
    folder = Path(path).parent
    out = []
    for node, k in _file_props(state):
        f = folder / node.props[k]
        if not f.is_file():
            raise ValueError(f"scene file {path}: {node.props.plugin_name()} {k} {node.props[k]!r} "
                             f"({mp.file_location(state, node)}) does not exist (relative paths resolve "
                             f"against {folder})")
        out.append(f.resolve())
    return out


def _absolute_paths(state, folder: Path) -> None:
    for node, k in _file_props(state):
        node.props[k] = str((folder / node.props[k]).resolve())


def _film_size(film_node) -> tuple[int, int]:
    p = film_node.props
    return int(p["width"]) if "width" in p else 768, int(p["height"]) if "height" in p else 576


def _set_film(film_node, film: tuple, crop: tuple | None) -> None:
    p = film_node.props
    for k in ("crop_offset_x", "crop_offset_y", "crop_width", "crop_height"):
        if k in p:
            p.remove_property(k)
    p["width"], p["height"] = int(film[0]), int(film[1])
    p["pixel_format"] = "rgb"
    p["component_format"] = "float32"
    if crop:
        p["crop_offset_x"], p["crop_offset_y"], p["crop_width"], p["crop_height"] = (int(c) for c in crop)


def _set_sampler(state, nodes, sampler: dict) -> None:
    """Make the plugin dict ``sampler`` the sampler of the sensor ``nodes["sensor"]`` (indices of
    :func:`_structure`): it replaces the sensor's sampler node, or is appended as a new node that the
    sensor references."""
    import mitsuba as mi
    import mitsuba.parser as mp
    props = mi.Properties(sampler["type"])
    for k, v in sampler.items():
        if k != "type":
            props[k] = v
    if nodes["sampler"] is not None:
        node = state.nodes[nodes["sampler"]]
        props.set_id(node.props.id())
        node.props = props
        return
    sensor = state.nodes[nodes["sensor"]]
    node = mp.SceneNode()
    node.type = mi.ObjectType.Sampler
    node.file_index, node.offset = sensor.file_index, sensor.offset  # errors point at the sensor
    node.props = props
    del sensor  # a view into state.nodes: the append below may free what it points at
    state.nodes.append(node)
    sensor = state.nodes[nodes["sensor"]].props
    key = next(k for k in (f"_arg_{i}_sampler" for i in range(len(sensor.keys()) + 1)) if k not in sensor)
    sensor[key] = mi.Properties.ResolvedReference(len(state.nodes) - 1)


def scalar_block_size(resolution, block_size=None):
    """The integrator ``block_size`` the harness renders with in scalar variants (None elsewhere): the given
    one (or Mitsuba's default, 32) lowered to a power of two that tiles the rendered ``(width, height)``,
    so that every render seed names pixels of the film (the screen-space samplers' scalar seeding,
    :func:`vcsampler.samplers.binding.decode_scalar_seed`).  The block size changes the order in which
    Mitsuba renders the pixels (and the random numbers of samplers it seeds per block, such as
    ``independent``), not the distribution of any image."""
    import drjit as dr
    import mitsuba as mi
    return None if dr.is_jit_v(mi.Float) else tiled_block_size(resolution, block_size)


def tiled_block_size(resolution, block_size=None) -> int:
    """``block_size`` (or Mitsuba's default, 32) rounded up as Mitsuba does, then lowered to a power of two
    that tiles ``(width, height)``: what :func:`scalar_block_size` gives in scalar variants."""
    from ..samplers.binding import DEFAULT_BLOCK_SIZE, rounded_block_size, tiling_block_size
    start = rounded_block_size(block_size) if block_size else DEFAULT_BLOCK_SIZE
    return tiling_block_size(int(resolution[0]), int(resolution[1]), start)


#: integrators without a ``block_size`` property (the particle tracer renders by work ranges)
NO_BLOCK_SIZE = ("ptracer",)


def _set_scalar_blocks(state, resolution) -> None:
    import mitsuba as mi

    from ..samplers import parsed_block_size
    block = scalar_block_size(resolution, parsed_block_size(state))
    if block is None:
        return
    for node in state.nodes:
        if node.type == mi.ObjectType.Integrator and node.props.plugin_name() not in NO_BLOCK_SIZE:
            node.props["block_size"] = block


def _instantiate(state, config, path):
    import mitsuba as mi
    import mitsuba.parser as mp

    from .. import samplers
    if mi.variant() not in samplers._registered:
        samplers.register()
    try:
        scene = mp.instantiate(config, state)
    except RuntimeError as exc:
        raise ValueError(f"scene file {path}: {_mi_message(exc)}") from None
    try:
        return samplers.bind(scene, samplers.parsed_block_size(state))
    except samplers.UnboundSamplerError as exc:  # e.g. the particle tracer in a scalar variant
        raise ValueError(f"scene file {path}: {exc}") from None


def load_with_sampler(path, sampler: dict, keep: tuple = (), params: tuple = ()):
    """The scene file ``path`` loaded as the harness loads it -- Mitsuba's parser without its merging of
    identical objects, file paths made absolute, on the Dr.Jit threads its plugins need, the samplers
    bound -- with the first sensor's sampler replaced by the plugin dict ``sampler`` (the old sampler's
    properties named in ``keep`` carried over where ``sampler`` does not set them; ``params``: ``((key,
    value), ...)`` for the file's ``$key`` parameters).  ValueError with one line when the file cannot be
    loaded, has no sensor or no integrator."""
    with load_threads(False):
        state, config, nodes = _parse(str(path), tuple(params), film=False)
        _absolute_paths(state, Path(path).parent)
        if keep and nodes["sampler"] is not None:
            old = state.nodes[nodes["sampler"]].props
            sampler = {**{k: old[k] for k in keep if k in old}, **sampler}
        _set_sampler(state, nodes, sampler)
    with load_threads(any(_needs_threads(n.props) for n in state.nodes)):
        return _instantiate(state, config, str(path))


# --------------------------------------------------------------------------------------------------
# preparing a user's scene file

def _check_crop(crop, film) -> tuple | None:
    if crop is None:
        return None
    if len(crop) != 4:
        raise ValueError(f"--crop must be X Y WIDTH HEIGHT, got {list(crop)}")
    x, y, w, h = (int(c) for c in crop)
    fw, fh = film
    if x < 0 or y < 0 or w < scenes.MIN_SIZE or h < scenes.MIN_SIZE or x + w > fw or y + h > fh:
        raise ValueError(f"--crop X Y WIDTH HEIGHT must lie inside the {fw}x{fh} film with width and "
                         f"height >= {scenes.MIN_SIZE}, got {x} {y} {w} {h}")
    return x, y, w, h


#: integrators whose image is not (only) radiance: AOVs, moments, Stokes components
AOV_INTEGRATORS = ("aov", "moment", "stokes")


def _check_radiance(state, path) -> None:
    """The harness measures the luminance of a radiance image: refuse integrators that write other channels."""
    import mitsuba as mi
    for node in state.nodes:
        if node.type == mi.ObjectType.Integrator and node.props.plugin_name() in AOV_INTEGRATORS:
            raise ValueError(f"scene file {path}: its integrator {node.props.plugin_name()!r} writes channels "
                             f"other than radiance (AOVs), which the harness cannot measure; give the scene a "
                             f"radiance integrator (path, direct, volpath, ...; for 'aov', the one it nests)")


def scene_source(arg: str, size: int, variant: str):
    """The source of ``arg``, a built-in scene name (:data:`.scenes.SCENES`) or a scene file (``.xml``,
    :func:`prepare_file` with the file's own parameters), at film width ``size``: what the diagnostic
    scripts of ``eval/`` take as ``--scene``.  One clear ValueError for an unknown name."""
    if str(arg).endswith(".xml"):
        return prepare_file(SceneSpec(str(Path(arg).resolve())), size, variant)
    scenes.check_scene(arg)
    return BuiltinScene(arg, size, variant)


def prepare_file(spec: SceneSpec, size: int, variant: str, label: str | None = None) -> FileScene:
    """Check the scene file of ``spec`` and hash what it depends on (one clear ValueError otherwise).

    ``size``: the harness film width when ``spec.film`` is None (the height keeps the aspect ratio
    of the file's film).  Needs the active Mitsuba variant ``variant``.
    """
    path = Path(spec.path)
    if not path.is_file():
        raise FileNotFoundError(f"--scene: scene file {str(path)!r} does not exist")
    path = path.resolve()
    state, _, nodes = _parse(str(path), tuple(spec.params))
    _check_radiance(state, path)
    loaded = _loaded_files(state, path)
    if spec.film is not None:
        w, h = (scenes.check_size(int(v)) for v in spec.film)
    else:
        w0, h0 = _film_size(state.nodes[nodes["film"]])
        w = scenes.check_size(size)
        h = scenes.check_size(max(scenes.MIN_SIZE, min(scenes.MAX_SIZE, round(w * h0 / w0))))
    crop = _check_crop(spec.crop, (w, h))
    xml = [Path(str(f)).resolve() for f in state.files]
    files = tuple(dict.fromkeys(xml + loaded + _spectrum_files(xml, tuple(spec.params), path.parent)))
    digest = hashlib.sha256()
    blocks = ""
    if variant.startswith("scalar"):  # Mitsuba's block size changes the images of seeded samplers
        from ..samplers import parsed_block_size
        blocks = f"; blocks {tiled_block_size((crop[2], crop[3]) if crop else (w, h), parsed_block_size(state))}"
    digest.update(f"format {FILE_FORMAT_VERSION}; variant {variant}; film {w}x{h}; crop {crop}; "
                  f"params {sorted(spec.params)}{blocks}\n".encode())
    for f in files:
        digest.update(f"{f.relative_to(path.parent) if f.is_relative_to(path.parent) else f}\n".encode())
        digest.update(hashlib.sha256(f.read_bytes()).digest())
    ref = str(Path(spec.reference).resolve()) if spec.reference else None
    scene = FileScene(label=label or _LABEL.sub("_", path.stem), path=str(path), params=tuple(spec.params),
                      film=(w, h), crop=crop, variant=variant, digest=digest.hexdigest(),
                      files=tuple(str(f) for f in files), reference=ref)
    scene.load({"type": "independent", "sample_count": 1})  # what only instantiation finds (a mistyped
    return scene                                            # property), before any work


def unique_labels(names: list[str], taken=()) -> list[str]:
    """``names`` made unique (and distinct from ``taken``) by appending ``-2``, ``-3``, ..."""
    seen, out = set(taken), []
    for n in names:
        cand, k = n, 2
        while cand in seen:
            cand, k = f"{n}-{k}", k + 1
        seen.add(cand)
        out.append(cand)
    return out
