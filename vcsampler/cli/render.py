"""``vcsampler render SCENE.xml``: render a Mitsuba scene, optionally with another sampler."""
from __future__ import annotations

from pathlib import Path

HELP = "render a Mitsuba scene XML (optionally switching its sampler) to an image file"
DESCRIPTION = (
    "Render a Mitsuba 3 scene file with the vcsampler plugins registered and bound to the film. "
    "--sampler replaces the type of the first sensor's sampler (keeping its sample_count and seed; "
    "other sampler properties are dropped, since they belong to the old type).")

SAMPLER_KEEP = ("sample_count", "seed")


def add_arguments(parser) -> None:
    parser.add_argument("scene", help="Mitsuba scene XML file")
    from ..samplers import BUILTIN, PLUGINS
    parser.add_argument("--sampler", default=None,
                        help=f"sampler plugin to use instead of the scene's ({', '.join((*PLUGINS, *BUILTIN))})")
    parser.add_argument("--spp", type=int, default=0, help="samples per pixel (0: the scene's)")
    parser.add_argument("--seed", type=int, default=0, help="render seed")
    parser.add_argument("-o", "--output", default=None, help="output image (.exr, .png, ...; default SCENE.exr)")
    parser.add_argument("--variant", default=None, help="Mitsuba variant (default: vcsampler.variant())")


def switch_sampler(xml_text: str, sampler: str) -> str:
    """The scene XML with the first sensor's sampler replaced by ``sampler`` (keeping sample_count, seed)."""
    import xml.etree.ElementTree as ET
    root = ET.fromstring(xml_text)
    sensor = root.find("sensor")
    if sensor is None:
        raise ValueError("render: the scene has no <sensor> to switch the sampler of")
    old = sensor.find("sampler")
    new = ET.Element("sampler", {"type": sampler})
    if old is not None:
        for child in old:
            if child.get("name") in SAMPLER_KEEP:
                new.append(child)
        sensor.insert(list(sensor).index(old), new)
        sensor.remove(old)
    else:
        sensor.append(new)
    return ET.tostring(root, encoding="unicode")


def run(args) -> int:
    scene_path = Path(args.scene)
    if not scene_path.exists():
        raise FileNotFoundError(f"scene file {str(scene_path)!r} does not exist")
    if args.spp < 0:
        raise ValueError(f"--spp must be >= 0 (0: the scene's sample count), got {args.spp}")
    if args.seed < 0:
        raise ValueError(f"--seed must be >= 0, got {args.seed}")
    out = Path(args.output) if args.output else scene_path.with_suffix(".exr")

    import mitsuba as mi

    from .. import samplers
    from ..io import atomic_write
    from ..variants import variant
    variant(args.variant)
    samplers.register()

    resolver = mi.file_resolver() if hasattr(mi, "file_resolver") else mi.Thread.thread().file_resolver()
    resolver.prepend(str(scene_path.resolve().parent))
    try:
        if args.sampler:
            scene = mi.load_string(switch_sampler(scene_path.read_text(), args.sampler))
        else:
            scene = mi.load_file(str(scene_path))
    except RuntimeError as exc:  # Mitsuba's parser errors: unknown plugin, bad property, ...
        raise ValueError(f"cannot load {str(scene_path)!r}: {exc}") from None
    samplers.bind(scene)
    img = mi.render(scene, spp=args.spp, seed=args.seed)
    bitmap = mi.Bitmap(img)
    if out.suffix.lower() not in (".exr", ".hdr", ".pfm", ".rgbe"):  # 8-bit formats: sRGB
        bitmap = bitmap.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, srgb_gamma=True)
    atomic_write(out, lambda tmp: bitmap.write(str(tmp)))  # synchronous (write_bitmap is async)
    sampler = scene.sensors()[0].sampler()
    name = getattr(sampler, "PLUGIN", None) or sampler.class_name()
    print(f"{out}: {img.shape[1]}x{img.shape[0]}, sampler {name}, {sampler.sample_count()} spp, seed {args.seed}")
    return 0
