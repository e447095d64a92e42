"""``vcsampler paper``: reproduce the paper's Table 1 and Figures 1-5 (PNGs + report.md)."""
from __future__ import annotations

from . import add_jobs, add_output, check_jobs, option_message

HELP = "reproduce the paper's Table 1 and Figures 1-5 into a folder (PNGs, table1.csv, report.md)"
DESCRIPTION = (
    "Regenerate the paper's evidence: Table 1 (relative radius of best candidate, void-and-cluster "
    "thresholding and binned best candidate at 1,035 ... 52,429 points), Figure 1 (dot patterns, RAPS, "
    "anisotropy), Figure 2 (filter sigma), Figure 3 (grey ramp) and Figures 4-5 (adaptive sampling of "
    "Balzer's density), into DIR as PNGs, table1.csv and report.md (which records this command line). "
    "Masks and best-candidate sets are cached in $VCSAMPLER_CACHE.")


def add_arguments(p):
    add_output(p, "output folder", metavar="DIR", required=True)
    p.add_argument("--quick", action="store_true", help="2 instances, 1 mask per sigma (for tests and the README)")
    p.add_argument("--size", type=int, default=512, help="mask side (the paper: 512; counts keep its densities)")
    p.add_argument("--instances", type=int, default=None, help="instances for Table 1 / Figure 1 (default 10, quick 2)")
    p.add_argument("--initial-density", type=float, default=0.1,
                   help="initial pattern density of the masks (the paper used 0.2)")
    add_jobs(p, "processes generating the best-candidate sets", default=1)
    p.add_argument("--candidates", type=float, default=None,
                   help="best-candidate factor m: ceil(m k) candidates for the (k+1)-th point")


#: PaperConfig's field names (and the mask shape's) -> the options that set them, for the error lines
OPTION_OF = {"size": "--size", "instances": "--instances", "candidates": "--candidates",
             "initial_density": "--initial-density", "shape": "--size"}


def run(args) -> int:
    import shlex

    from ..io import check_output_dir
    from ..paper import PaperConfig, reproduce
    from ..points import DEFAULT_CANDIDATES

    check_output_dir(args.output, "-o/--output")
    check_jobs(args.jobs)
    kw = {"size": args.size, "initial_density": args.initial_density,
          "candidates": DEFAULT_CANDIDATES if args.candidates is None else args.candidates, "jobs": args.jobs}
    if args.instances is not None:
        kw["instances"] = args.instances
    try:
        cfg = (PaperConfig.quick(**kw) if args.quick else PaperConfig(**kw)).check()
        from ..masks import normalize_shape
        normalize_shape(cfg.size)  # the mask's own limit (2**31 cells)
    except ValueError as exc:  # PaperConfig names its fields; the command line names its options
        raise ValueError(option_message(str(exc), OPTION_OF)) from None
    command = shlex.join(["vcsampler", *getattr(args, "argv", ["paper"])])
    reproduce(args.output, cfg, command=command)
    return 0
