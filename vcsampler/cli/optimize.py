"""``vcsampler optimize``: optimise rotation masks for the ``vcsampler`` plugin and write them to a file."""
from __future__ import annotations

import json
import time

HELP = "optimise the rotation masks of the vcsampler plugin (blue-noise error at each sample count)"
DESCRIPTION = (
    "Optimise, for each sample count, the masks of per-pixel rotations (lattice shifts; digital shifts of "
    "a searched (0,m,2)-net for the film position at powers of two) that the vcsampler plugin "
    "reads for its 2D dimensions (mask 0: film position; the others: lens, time, BSDF and emitter "
    "pairs), starting from the void-and-cluster rank mask and swapping values to minimise the squared "
    "error after a Gaussian screen-space filter over random edges, image-row and -column edges and "
    "smooth bumps. Every mask stays a permutation of its value grid, so every sample stays exactly "
    "uniform. Without options this rebuilds the set shipped in the package (vcsampler/data/rotations.npz). "
    "Use the file with <string name=\"rotation_masks\" value=\"FILE\"/> in the sampler.")


def parse_counts(text: str, name: str = "--counts") -> list[int]:
    """``"1-16,32,64"`` -> ``[1, ..., 16, 32, 64]``; ValueError naming ``name`` otherwise (every count,
    and both ends of a range before it is expanded, in ``[1, MAX_COUNT]``)."""
    from ..optimize.rotations import MAX_COUNT
    out = []
    for part in str(text).split(","):
        part = part.strip()
        try:
            lo, hi = (int(x) for x in part.split("-", 1)) if "-" in part[1:] else (int(part), int(part))
        except ValueError:
            raise ValueError(f"{name}: expected comma-separated counts or ranges such as '1-64,128,256', "
                             f"got {part!r}") from None
        if lo > hi or not (1 <= lo and hi <= MAX_COUNT):
            raise ValueError(f"{name}: counts must be in [1, {MAX_COUNT}] (ranges low-high), got {part!r}")
        out.extend(range(lo, hi + 1))
    return out


#: TrainingConfig's field names -> the options that set them (for the error lines)
OPTION_OF = {"side": "--side", "masks": "--masks", "masks_1d": "--masks-1d", "sigma": "--sigma",
             "iterations": "--iterations", "seed": "--seed", "reversed_counts": "--reversed",
             "diagonal_steps": "--diagonal-steps", "staircases": "--staircases"}


def add_arguments(p):
    from ..optimize.rotations import DEFAULT_COUNTS, TrainingConfig
    d = TrainingConfig()
    default_counts = f"1-64,{','.join(str(n) for n in DEFAULT_COUNTS if n > 64)}"
    p.add_argument("-o", "--output", default="rotations.npz",
                   help="output file (.npz); its log (timings, energies per mask) is written beside it as .json")
    p.add_argument("--counts", default=default_counts,
                   help="sample counts to optimise: comma-separated counts and ranges, each in [1, 4096]")
    p.add_argument("--side", type=int, default=d.side, help="mask side M, a power of two in [8, 256]")
    p.add_argument("--masks", type=int, default=d.masks,
                   help="masks per count (>= 1): mask 0 for the film position, the rest for other 2D dimensions")
    p.add_argument("--masks-1d", type=int, default=d.masks_1d,
                   help="1D masks per count (>= 0; 0: the 1D dimensions read the rank mask, as in the shipped set)")
    p.add_argument("--sigma", type=float, default=d.sigma,
                   help="screen-space Gaussian of the energy, pixels (> 0, at most 8; the time grows as sigma^2)")
    p.add_argument("--iterations", type=int, default=d.iterations, help="proposed swaps per mask (>= 0)")
    p.add_argument("--nets", choices=("film", "all", "none"), default=d.nets,
                   help="which 2D dimensions move a searched (0,m,2)-net instead of the lattice at the powers of two "
                        "where it integrates edges, bumps and pixel-sized disks better (4 and 16 spp): the film "
                        "position, every dimension, or none")
    p.add_argument("--net-check", action="store_true",
                   help="keep a film net only where its optimised mask also has the lower held-out blurred energy "
                        "(the previous shipped set: a film net at 4 spp only)")
    p.add_argument("--reversed", default=None, metavar="COUNTS",
                   help="counts (powers of two >= 4 among --counts, comma-separated, or 'none') whose shading masks "
                        "are also made for the reversed lattice, which the plugin moves instead of the lattice in "
                        "scenes whose emitters sample no image (its property shading_set); default: "
                        f"{','.join(map(str, d.reversed_counts)) or 'none'}, those of them among --counts, with "
                        "--masks >= 2")
    p.add_argument("--diagonal-steps", type=int, default=d.diagonal_steps, metavar="N",
                   help="also train the film-position mask on N diagonal image edges each way (x - y and x + y "
                        "constant, scored along the two diagonals of pixels each crosses; default "
                        f"{d.diagonal_steps}, the shipped set)")
    p.add_argument("--staircases", type=int, default=d.staircases, metavar="N",
                   help="also train every mask but the film's on N light selections (piecewise-constant functions "
                        f"of the pair's first coordinate; default {d.staircases}, the shipped set; 0: as the sets "
                        "before them)")
    p.add_argument("--seed", type=int, default=d.seed,
                   help="seed of integrands, initial masks and search (an integer in [0, 2^32 - 1])")
    p.add_argument("-j", "--jobs", type=int, default=2, help="worker processes (an integer in [1, 256])")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def run(args) -> int:
    from ..io import check_output
    from ..optimize.rotations import TrainingConfig, optimize_rotations
    from . import check_jobs, option_message

    out = check_output(args.output, "--output", (".npz",))  # before minutes of work: the file and its log
    log = check_output(out.with_suffix(".json"), "--output's log file (beside it)", (".json",))
    counts = parse_counts(args.counts)
    check_jobs(args.jobs)
    default_rev = TrainingConfig().reversed_counts
    if args.reversed is None:  # the default: those of its counts being built, where there are shading masks
        rev = tuple(n for n in default_rev if n in counts) if args.masks >= 2 else ()
    else:
        rev = () if args.reversed.strip().lower() == "none" else tuple(parse_counts(args.reversed, "--reversed"))
        missing = [n for n in rev if n not in counts]
        if missing:
            raise ValueError(f"--reversed: {', '.join(map(str, missing))} not among --counts")
        if rev and args.masks < 2:
            raise ValueError("--reversed needs --masks >= 2 (the reversed lattice has masks for the dimensions "
                             "after the film's)")
    try:
        cfg = TrainingConfig(side=args.side, masks=args.masks, masks_1d=args.masks_1d, sigma=args.sigma,
                             iterations=args.iterations, seed=args.seed, nets=args.nets,
                             net_check=args.net_check, reversed_counts=rev, diagonal_steps=args.diagonal_steps,
                             staircases=args.staircases)
    except ValueError as exc:
        raise ValueError(option_message(str(exc), OPTION_OF)) from None
    t0 = time.perf_counter()
    rset = optimize_rotations(counts, cfg, jobs=args.jobs, progress=not args.no_progress)
    elapsed = time.perf_counter() - t0
    rset.save(out)
    stats = rset.stats
    per_mask = [s["seconds"] for s in stats.values()]
    extra = [n for n in rset.counts if rset.get(n).reversed is not None]
    print(f"wrote {out}: {len(rset.counts)} sample counts x ({cfg.masks} 2D + {cfg.masks_1d} 1D) masks of "
          f"{cfg.side}x{cfg.side}"
          f"{f', and {cfg.masks - 1} for the reversed lattice at {extra}' if extra else ''} in "
          f"{elapsed:.1f} s ({sum(per_mask) / max(1, len(per_mask)):.2f} s per mask, {args.jobs} jobs)")
    drop = [1.0 - s["energy"] / s["energy_initial"] for s in stats.values() if s["energy_initial"] > 0]
    if drop:
        print(f"filtered-error energy below the void-and-cluster start: {100 * min(drop):.0f}-"
              f"{100 * max(drop):.0f} % (median {100 * sorted(drop)[len(drop) // 2]:.0f} %)")
    from ..io import write_text
    write_text(log, json.dumps({"seconds": elapsed, "jobs": args.jobs, "stats": stats}, indent=1))
    return 0
