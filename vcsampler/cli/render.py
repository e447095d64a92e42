"""``vcsampler render SCENE.xml``: render a Mitsuba scene, optionally with another sampler.

The C++ ``mitsuba`` command cannot load Python plugins; this verb is its replacement for scenes that
use the project's samplers.  Everything is checked before the render starts: the scene file, the
options, the output path and the scene itself (it loads, has an integrator and a sensor).  Scenes are
loaded on one thread (``parallel=False``), so that the same scene, options and seed give the same
image in every process -- up to the last bits of a few pixels, which Mitsuba's parallel accumulation
into the film can change from run to run when it renders on several threads (the harness renders
each image on one thread for bit-identical numbers: 12 of 400 renders differed with 2 threads).
"""
from __future__ import annotations

from pathlib import Path

from . import add_jobs, add_output, add_variant, check_jobs, set_threads

HELP = "render a Mitsuba scene XML (optionally switching its sampler) to an image file"
DESCRIPTION = (
    "Render a Mitsuba 3 scene file with the vcsampler plugins registered and bound to the film (the C++ "
    "'mitsuba' command cannot load Python plugins). --sampler replaces the first sensor's sampler by "
    "SPEC, 'name[:key=value,...]' or a JSON object, keeping the scene's sample_count and seed (other "
    "properties of the old sampler are dropped, since they belong to its type). The same scene, options "
    "and seed give the same image in every run.")

#: sampler properties kept when --sampler replaces the scene's sampler
SAMPLER_KEEP = ("sample_count", "seed")
#: output formats: linear (written as float32) and 8-bit sRGB
LINEAR_SUFFIXES = (".exr", ".hdr", ".pfm")
IMAGE_SUFFIXES = (*LINEAR_SUFFIXES, ".png", ".jpg", ".jpeg")


def add_arguments(parser) -> None:
    parser.add_argument("scene", help="Mitsuba scene XML file")
    from ..samplers import BUILTIN, PLUGINS
    parser.add_argument("--sampler", default=None, metavar="SPEC",
                        help=f"sampler to use instead of the scene's: 'name[:key=value,...]' or a JSON object, "
                             f"e.g. vcsampler:pattern=net (plugins: {', '.join((*PLUGINS, *BUILTIN))})")
    parser.add_argument("--spp", type=int, default=0, help="samples per pixel (default: 0, the scene's)")
    parser.add_argument("--seed", type=int, default=0, help="render seed")
    add_output(parser, "output image: .exr, .hdr, .pfm (linear) or .png, .jpg (sRGB) (default: SCENE with .exr)")
    add_variant(parser)
    add_jobs(parser, "render threads (default: one per core)")


def _sampler_child(state, sensor):
    """``(key, index)`` of the sampler among the children of the sensor node, or ``None``."""
    import mitsuba as mi
    props = sensor.props
    for key in props.keys():
        kind = props.type(key)
        if kind == mi.Properties.Type.ResolvedReference:
            index = props.get(key).index()
        elif kind == mi.Properties.Type.Reference:
            index = state.id_to_index.get(props.get(key).id())
        else:
            continue
        if index is not None and state.nodes[index].type == mi.ObjectType.Sampler:
            return key, index
    return None


def switch_sampler(state, sampler) -> None:
    """Give the first sensor of a parsed scene (``mi.parser.ParserState``) the sampler ``sampler`` (a spec,
    see :mod:`vcsampler.samplers.spec`), keeping the old one's ``sample_count`` and ``seed``.

    A new node: a sampler the sensor shares with others (``<ref>``) stays theirs.  Mitsuba's own parser
    read the file, so includes, comments and ``$`` parameters are what ``mi.load_file`` sees.
    """
    import mitsuba as mi

    from ..samplers.spec import parse_sampler
    name, opts = parse_sampler(sampler)
    sensor = next((n for n in state.nodes if n.type == mi.ObjectType.Sensor), None)
    if sensor is None:
        raise ValueError("--sampler: the scene has no <sensor> whose sampler could be replaced")
    props = mi.Properties(name)
    found = _sampler_child(state, sensor)
    if found is not None:
        key, index = found
        old = state.nodes[index].props
        for kept in SAMPLER_KEEP:
            if kept in old:
                props[kept] = old[kept]
        del sensor.props[key]
    for k, v in opts.items():
        props[k] = v
    node = mi.parser.SceneNode()
    node.type, node.props = mi.ObjectType.Sampler, props
    node.file_index, node.offset = sensor.file_index, sensor.offset  # where errors about it point
    state.nodes.append(node)
    sensor.props["sampler"] = mi.Properties.ResolvedReference(len(state.nodes) - 1)


def _check_args(args) -> tuple[Path, Path]:
    """The scene and output paths once every option is known to be valid (nothing is loaded yet)."""
    from ..io import check_output
    from ..samplers.spec import parse_sampler
    scene_path = Path(args.scene)
    if not scene_path.is_file():
        raise FileNotFoundError(f"scene file {str(scene_path)!r} does not exist")
    if not 0 <= args.spp < 2 ** 31:
        raise ValueError(f"--spp must be an integer in [0, 2**31) (0: the scene's sample count), got {args.spp}")
    if not 0 <= args.seed < 2 ** 32:
        raise ValueError(f"--seed must be an integer in [0, 2**32), got {args.seed}")
    check_jobs(args.jobs)
    if args.sampler is not None:
        try:
            parse_sampler(args.sampler)
        except ValueError as exc:
            raise ValueError(f"--sampler: {exc}") from None
    out = Path(args.output) if args.output else scene_path.with_suffix(".exr")
    return scene_path, check_output(out, "-o/--output", IMAGE_SUFFIXES)


def load_scene(scene_path: Path, sampler=None):
    """The scene of ``scene_path`` (its sampler switched to ``sampler`` if given), loaded on one thread
    with the plugins registered and bound; ``ValueError`` with Mitsuba's reason when it cannot load, has
    no integrator or no sensor."""
    import mitsuba as mi

    from .. import samplers
    samplers.register()
    try:
        if sampler:
            config = mi.parser.ParserConfig(mi.variant())
            config.parallel = False
            state = mi.parser.parse_file(config, str(scene_path))
            switch_sampler(state, sampler)
            mi.parser.transform_all(config, state)
            resolver = mi.file_resolver()
            scoped = mi.FileResolver(resolver)  # the scene's folder first, as mi.load_file has it
            scoped.prepend(str(scene_path.resolve().parent))
            mi.set_file_resolver(scoped)
            try:
                scene = mi.parser.instantiate(config, state)
            finally:
                mi.set_file_resolver(resolver)
            block_size = samplers.parsed_block_size(state)
        else:
            scene = mi.load_file(str(scene_path), parallel=False)
            block_size = samplers.file_block_size(scene_path)
    except RuntimeError as exc:  # Mitsuba's parser errors: unknown plugin, bad property, ...
        raise ValueError(f"cannot load {str(scene_path)!r}: {samplers.mitsuba_error(exc)}") from None
    if not isinstance(scene, mi.Scene):
        raise ValueError(f"{str(scene_path)!r} is not a scene (its root is a {type(scene).__name__})")
    if scene.integrator() is None:
        raise ValueError(f"{str(scene_path)!r} has no <integrator>: add one, e.g. <integrator type=\"path\"/>")
    if not scene.sensors():
        raise ValueError(f"{str(scene_path)!r} has no <sensor>")
    return samplers.bind(scene, block_size)


def _check_spp(scene, spp: int) -> None:
    """Can the scene's sampler take ``spp`` samples per pixel (``vcsampler`` pattern ``net``: powers of two)?"""
    if spp:
        from ..samplers import mitsuba_error
        try:
            scene.sensors()[0].sampler().clone().set_sample_count(spp)
        except (RuntimeError, ValueError) as exc:
            raise ValueError(f"--spp {spp}: {mitsuba_error(exc)}") from None


def run(args) -> int:
    scene_path, out = _check_args(args)

    import mitsuba as mi

    from ..io import atomic_write
    from ..samplers import mitsuba_error
    from ..variants import variant
    variant(args.variant)
    threads = set_threads(args.jobs)
    scene = load_scene(scene_path, args.sampler)
    _check_spp(scene, args.spp)
    try:
        img = mi.render(scene, spp=args.spp, seed=args.seed)
    except (RuntimeError, ValueError) as exc:  # e.g. a sampler that cannot serve this film or count
        raise ValueError(f"cannot render {str(scene_path)!r}: {mitsuba_error(exc)}") from None
    set_threads(threads)  # Mitsuba's OpenEXR writer hangs when Dr.Jit has a single thread (-j 1)
    bitmap = mi.Bitmap(img)
    if out.suffix.lower() not in LINEAR_SUFFIXES:  # 8-bit formats: sRGB
        bitmap = bitmap.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, srgb_gamma=True)
    atomic_write(out, lambda tmp: bitmap.write(str(tmp)))  # synchronous (write_bitmap is async)
    sampler = scene.sensors()[0].sampler()
    name = getattr(sampler, "PLUGIN", None) or sampler.class_name()
    print(f"{out}: {img.shape[1]}x{img.shape[0]}, sampler {name}, {sampler.sample_count()} spp, seed {args.seed}")
    return 0
