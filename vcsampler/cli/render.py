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
    "and seed give the same image in every run with -j 1; with several threads the last bits of some "
    "pixels can vary where Mitsuba adds one pixel's samples from several threads, with any sampler: with "
    "a reconstruction filter wider than a pixel (Mitsuba's default Gaussian) and at very high sample "
    "counts (65536 spp); a box filter at ordinary counts gives the same bytes.")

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
    parser.add_argument("-D", dest="defines", action="append", default=[], metavar="KEY=VALUE",
                        help="a $KEY parameter of the scene file, as mitsuba -D (repeatable)")
    add_output(parser, "output image: .exr, .hdr, .pfm (linear) or .png, .jpg (sRGB) (default: SCENE with .exr)")
    add_variant(parser)
    add_jobs(parser, "render threads (default: one per core)")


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
    from ..harness.sources import parse_defines
    args.params = parse_defines(args.defines)
    from ..samplers import LOADER_OPTIONS
    for key, _ in args.params:
        if key in LOADER_OPTIONS:
            raise ValueError(f"-D {key}: {key!r} is an option of Mitsuba's loader, not a $parameter of the scene")
    if args.sampler is not None:
        try:
            parse_sampler(args.sampler)
        except ValueError as exc:
            raise ValueError(f"--sampler: {exc}") from None
    out = Path(args.output) if args.output else scene_path.with_suffix(".exr")
    return scene_path, check_output(out, "-o/--output", IMAGE_SUFFIXES)


def load_scene(scene_path: Path, sampler=None, params=()):
    """The scene of ``scene_path``, loaded on one thread with the plugins registered and bound; with
    ``sampler`` (a spec, :mod:`vcsampler.samplers.spec`) its first sensor's sampler replaced, keeping the
    old one's ``sample_count`` and ``seed`` -- through Mitsuba's own parser, as the harness loads a file
    (includes, comments and shared samplers as Mitsuba reads them).  ``ValueError`` with Mitsuba's reason
    when it cannot load, has no integrator or no sensor.  ``params``: ``((key, value), ...)`` for the file's
    ``$key`` parameters."""
    import mitsuba as mi

    from .. import samplers
    samplers.register()
    if sampler:
        from ..harness.sources import load_with_sampler
        from ..samplers.spec import parse_sampler
        name, opts = parse_sampler(sampler)
        try:
            scene = load_with_sampler(scene_path, {"type": name, **opts}, SAMPLER_KEEP, params)
        except ValueError as exc:
            raise ValueError(f"cannot load {str(scene_path)!r}: {exc}") from None
    else:
        try:
            scene = samplers.load_file(scene_path, parallel=False, **dict(params))
        except RuntimeError as exc:  # Mitsuba's parser errors: unknown plugin, bad property, ...
            raise ValueError(f"cannot load {str(scene_path)!r}: {samplers.mitsuba_error(exc)}") from None
    if not isinstance(scene, mi.Scene):
        raise ValueError(f"{str(scene_path)!r} is not a scene (its root is a {type(scene).__name__})")
    if scene.integrator() is None:
        raise ValueError(f"{str(scene_path)!r} has no <integrator>: add one, e.g. <integrator type=\"path\"/>")
    if not scene.sensors():
        raise ValueError(f"{str(scene_path)!r} has no <sensor>")
    return scene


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

    from .. import interrupt
    from ..io import atomic_write
    from ..samplers import mitsuba_error
    from ..variants import variant
    variant(args.variant)
    scene = load_scene(scene_path, args.sampler, args.params)
    _check_spp(scene, args.spp)
    aovs = list(scene.integrator().aov_names())
    if aovs and out.suffix.lower() != ".exr":
        raise ValueError(f"-o/--output: the integrator writes {len(aovs)} AOV channels ({', '.join(aovs[:6])}"
                         f"{', ...' if len(aovs) > 6 else ''}), which only an .exr file keeps; got {str(out)!r}")
    # -j applies to the render only: Mitsuba's OpenEXR reader (an envmap) and writer hang when Dr.Jit
    # has a single thread
    threads = set_threads(args.jobs)
    try:
        img = interrupt.render(scene, spp=args.spp, seed=args.seed)
    except (RuntimeError, ValueError) as exc:  # e.g. a sampler that cannot serve this film or count
        raise ValueError(f"cannot render {str(scene_path)!r}: {mitsuba_error(exc)}") from None
    finally:
        set_threads(threads)
    # with AOVs the film's bitmap, whose channels carry their names (mi.Bitmap(img) numbers them)
    bitmap = scene.sensors()[0].film().bitmap() if aovs else mi.Bitmap(img)
    if out.suffix.lower() not in LINEAR_SUFFIXES:  # 8-bit formats: sRGB
        bitmap = bitmap.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, srgb_gamma=True)
    atomic_write(out, lambda tmp: bitmap.write(str(tmp)))  # synchronous (write_bitmap is async)
    sampler = scene.sensors()[0].sampler()
    name = getattr(sampler, "PLUGIN", None) or sampler.class_name()
    print(f"{out}: {img.shape[1]}x{img.shape[0]}, sampler {name}, {sampler.sample_count()} spp, seed {args.seed}")
    return 0
