"""``vcsampler check``: the statistical test battery of a sampler (see :mod:`vcsampler.check`)."""
from __future__ import annotations

from . import add_jobs, add_output, add_variant, check_jobs, set_threads

HELP = "statistical test battery of Mitsuba samplers (uniformity, pairs, strata, seeds, contract)"
DESCRIPTION = (
    "Draw the first DIMS dimensions of each sampler for a WIDTH x HEIGHT film at SPP samples per pixel "
    "over SEEDS seeds, as Mitsuba's wavefront integrator does, and test uniformity, independence of "
    "every pair of dimensions, per-pixel stratification, pixel alignment, seeds, neighbour pixels and "
    "the sampler contract (replay, clone, no recompilation).  A test FAILs when it is significant at "
    "the family-wise ALPHA (Holm) and its effect size exceeds a threshold of practical relevance.  "
    "Exit status 1 when any test fails.")


def add_arguments(parser) -> None:
    parser.add_argument("--sampler", default="stratified", metavar="SPEC",
                        help="sampler(s), comma separated, each 'name' or 'name:key=value,...' (e.g. "
                             "independent,stratified,vcsampler:pattern=net), or a JSON object (or array) such "
                             "as '{\"type\": \"stratified\", \"jitter\": false}'")
    parser.add_argument("--spp", type=int, default=16, help="samples per pixel (the sampler may round it)")
    parser.add_argument("--dims", type=int, default=16, help="number of dimensions drawn")
    parser.add_argument("--seeds", type=int, default=200, help="number of seeds (0, 1, ...)")
    parser.add_argument("--first-seed", type=int, default=0, help="first seed")
    parser.add_argument("--width", type=int, default=8, help="film width in pixels")
    parser.add_argument("--height", type=int, default=8, help="film height in pixels")
    parser.add_argument("--pattern", default=None,
                        help="sizes of the sampler calls, e.g. 2,2,1,1 (1 = next_1d, 2 = next_2d), repeated "
                             "to DIMS dimensions (default: 2,2,1,1,2,2,1,1,2,2)")
    parser.add_argument("--alpha", type=float, default=0.001, help="family-wise significance level")
    parser.add_argument("--expect-neighbours", choices=["white", "blue"], default=None,
                        help="make the neighbour-pixel correlation a PASS/FAIL test with this expectation")
    parser.add_argument("--all", action="store_true", help="print every sub-test, not one row per test")
    parser.add_argument("--markdown", action="store_true", help="print markdown tables")
    add_output(parser, "write every result to this JSON file", metavar="FILE", deprecated=("--json",))
    add_variant(parser)
    add_jobs(parser, "Dr.Jit threads drawing the samples (default: one per core)")


def _parse_pattern(text):
    if text is None:
        return None
    try:
        pat = tuple(int(t) for t in text.split(",") if t.strip())
    except ValueError:
        raise ValueError(f"--pattern: expected comma-separated 1s and 2s, got {text!r}") from None
    if not pat or any(p not in (1, 2) for p in pat):
        raise ValueError(f"--pattern: expected comma-separated 1s and 2s, got {text!r}")
    return pat


def run(args) -> int:
    import json

    from ..check import check_sampler, summary_markdown
    from ..check.draw import load_sampler
    from ..io import check_output, write_text
    from ..samplers.spec import parse_samplers
    from ..variants import variant

    try:
        specs = parse_samplers(args.sampler)
    except ValueError as exc:
        raise ValueError(f"--sampler: {exc}") from None
    pattern = _parse_pattern(args.pattern)
    if not (0 < args.alpha < 1):
        raise ValueError(f"--alpha: must be in (0, 1), got {args.alpha}")
    for name, value, low in (("--spp", args.spp, 1), ("--dims", args.dims, 1), ("--seeds", args.seeds, 1),
                             ("--width", args.width, 1), ("--height", args.height, 1),
                             ("--first-seed", args.first_seed, 0)):
        if value < low:
            raise ValueError(f"{name} must be an integer >= {low}, got {value}")
    check_jobs(args.jobs)
    if args.output:
        check_output(args.output, "-o/--output", (".json",))
    variant(args.variant)
    set_threads(args.jobs)
    for spec in specs:  # every sampler loads (options, sample count) before the first is drawn
        try:
            load_sampler(spec, args.spp, args.width, args.height)
        except ValueError as exc:
            raise ValueError(f"--sampler: {exc}") from None
    reports = []
    for spec in specs:
        rep = check_sampler(spec, spp=args.spp, dims=args.dims, seeds=args.seeds, width=args.width,
                            height=args.height, pattern=pattern, first_seed=args.first_seed,
                            alpha=args.alpha, expect_neighbours=args.expect_neighbours)
        reports.append(rep)
        print(rep.to_markdown(args.all) if args.markdown else rep.format_table(args.all))
        print()
    if len(reports) > 1:
        print(summary_markdown(reports))
    if args.output:
        payload = json.dumps([r.to_dict() for r in reports] if len(reports) > 1 else reports[0].to_dict(),
                             indent=1)
        write_text(args.output, payload)
        print(f"wrote {args.output}")
    return 0 if all(r.passed for r in reports) else 1
