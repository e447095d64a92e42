"""``vcsampler envlights``: directional lights for an environment map (see :mod:`vcsampler.envlight`)."""
from __future__ import annotations

from . import add_output

HELP = "importance-sampled directional lights for a lat-long environment map (dither array, Eq. 6)"
DESCRIPTION = (
    "Choose about COUNT texels of a lat-long RGB environment map (.exr, .hdr or .pfm) by thresholding its importance "
    "(luminance x solid angle) with the void-and-cluster dither array, toroidally shifted by a random "
    "offset from SEED (paper Section 6, Eq. 6), and write them as Mitsuba directional emitters with "
    "Horvitz-Thompson irradiance weights (their expected lighting equals the map's).  Also writes a PNG "
    "of the chosen directions over the map.  MAP may be 'sky' for the built-in procedural sky with a sun.")


def add_arguments(parser) -> None:
    parser.add_argument("map", help="lat-long RGB environment map, .exr, .hdr or .pfm (Mitsuba convention), or 'sky'")
    parser.add_argument("--count", type=int, default=256, help="expected number of lights")
    parser.add_argument("--seed", type=int, default=0, help="seed of the mask offset (same seed, same lights)")
    parser.add_argument("--method", default="dither", choices=["dither", "independent", "iid", "median_cut"],
                        help="dither = vcsampler (default); the others are the baselines")
    add_output(parser, "output: .xml (Mitsuba scene fragment) or .json (dict to merge into a scene)",
               default="lights.xml")
    parser.add_argument("--png", default=None,
                        help="picture of the lights over the map (default: OUTPUT with .png; 'none' to skip)")
    parser.add_argument("--png-width", type=int, default=1024, help="width of the picture in pixels")
    parser.add_argument("--blur", type=float, default=0.0, help="Gaussian blur (texels) of the importance")
    parser.add_argument("--clamp", type=float, default=None, help="upper bound of the luminance in the importance")
    parser.add_argument("--footprint", action="store_true",
                        help="draw each light's direction inside its texel's bilinear footprint (unbiased "
                             "for the continuous envmap emitter) instead of the texel centre")
    parser.add_argument("--mask-size", type=int, nargs="+", default=None, metavar="M",
                        help="dither array size M or M N (default: the map's size)")
    parser.add_argument("--mask-sigma", type=float, default=1.5, help="void-and-cluster sigma of the mask")
    parser.add_argument("--mask-seed", type=int, default=0, help="seed of the mask's generation")


def run(args) -> int:
    import json
    from pathlib import Path

    import numpy as np

    from ..envlight import draw_lights, env_lights, envmap
    from ..io import check_output, write_png, write_text
    from ..masks import cached_mask
    from ..validation import check_int, check_number, check_seed

    # every option and output path is checked before anything is computed or written
    out = check_output(args.output, "-o/--output", (".xml", ".json"))
    png = None if (args.png or "").lower() == "none" else Path(args.png) if args.png else out.with_suffix(".png")
    if png is not None:
        check_output(png, "--png", (".png",))
    check_int(args.png_width, "--png-width", 16)
    if args.mask_size is not None and len(args.mask_size) not in (1, 2):
        raise ValueError(f"--mask-size takes one or two integers, got {len(args.mask_size)}")
    if args.mask_size is not None and any(not 2 <= m <= 4096 for m in args.mask_size):
        sides = " ".join(map(str, args.mask_size))
        raise ValueError(f"--mask-size: each side must be an integer in [2, 4096], got {sides}")
    check_int(args.count, "--count", 1)
    check_seed(args.seed, "--seed")
    check_number(args.blur, "--blur", 0)
    if args.clamp is not None:
        check_number(args.clamp, "--clamp", 0, open_low=True)
    check_number(args.mask_sigma, "--mask-sigma", 0, open_low=True)
    check_seed(args.mask_seed, "--mask-seed")
    if args.footprint and args.method == "median_cut":
        raise ValueError("--footprint draws each light's direction inside its texel; --method median_cut "
                         "does not use it (choose one)")
    img = envmap.sky_envmap() if args.map == "sky" else envmap.read_envmap(args.map)
    mask = None
    if args.method == "dither" and (args.mask_size is not None or args.mask_sigma != 1.5 or args.mask_seed != 0):
        size = args.mask_size or list(img.shape[:2])
        mask = cached_mask(tuple(size) if len(size) == 2 else size[0], sigma=args.mask_sigma, seed=args.mask_seed)
    lights = env_lights(img, args.count, seed=args.seed, method=args.method, mask=mask,
                        blur=args.blur, clamp=args.clamp, footprint=args.footprint)
    picture = None if png is None else draw_lights(img, lights, width=args.png_width)
    if out.suffix.lower() == ".xml":
        lights.write_xml(out)
    else:
        write_text(out, json.dumps(lights.to_dict(), indent=1))
    if png is not None:
        write_png(png, picture)
    power = envmap.total_power(img)
    ratio = lights.total / power
    print(f"{len(lights)} lights ({args.method}, requested {args.count}, seed {args.seed}) -> {out}"
          + (f", picture -> {png}" if png else ""))
    print(f"map {img.shape[1]}x{img.shape[0]}; light power / map power (RGB): "
          + ", ".join(f"{r:.3f}" for r in np.asarray(ratio)))
    return 0
