"""``vcsampler check``: the statistical test battery of a sampler (see :mod:`vcsampler.check`)."""
from __future__ import annotations

HELP = "statistical test battery of Mitsuba samplers (uniformity, pairs, strata, seeds, contract)"
DESCRIPTION = (
    "Draw the first DIMS dimensions of each sampler for a WIDTH x HEIGHT film at SPP samples per pixel "
    "over SEEDS seeds, as Mitsuba's wavefront integrator does, and test uniformity, independence of "
    "every pair of dimensions, per-pixel stratification, pixel alignment, seeds, neighbour pixels and "
    "the sampler contract (replay, clone, no recompilation).  A test FAILs when it is significant at "
    "the family-wise ALPHA (Holm) and its effect size exceeds a threshold of practical relevance.  "
    "Exit status 1 when any test fails.")


def add_arguments(parser) -> None:
    parser.add_argument("--sampler", default="stratified",
                        help="Mitsuba sampler plugin(s), comma separated (e.g. independent,stratified,"
                             "vcsampler), or a JSON dict such as '{\"type\": \"stratified\", \"jitter\": false}'")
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
    parser.add_argument("--json", metavar="FILE", default=None, help="write every result to FILE (JSON)")


def _parse_samplers(text: str):
    import json
    text = text.strip()
    if text.startswith("{"):
        try:
            d = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"--sampler: invalid JSON dict: {exc}") from None
        return [d]
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise ValueError("--sampler: give at least one plugin name")
    return names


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
    from ..io import write_text

    specs = _parse_samplers(args.sampler)
    pattern = _parse_pattern(args.pattern)
    if not (0 < args.alpha < 1):
        raise ValueError(f"--alpha: must be in (0, 1), got {args.alpha}")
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
    if args.json:
        payload = json.dumps([r.to_dict() for r in reports] if len(reports) > 1 else reports[0].to_dict(),
                             indent=1)
        write_text(args.json, payload)
        print(f"wrote {args.json}")
    return 0 if all(r.passed for r in reports) else 1
