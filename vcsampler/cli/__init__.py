"""``vcsampler`` command line: one verb per module of this package.

Each command module defines ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``
and imports its heavy dependencies (numba, Mitsuba) inside ``run`` so that ``--help`` stays fast.
"""
from __future__ import annotations

import argparse
import importlib
import sys

# verb -> module of this package; the order is the order of `vcsampler --help`
COMMANDS = {
    "mask": "mask",
    "paper": "paper",
    "render": "render",
    "eval": "evaluate",
    "check": "check",
    "envlights": "envlights",
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vcsampler",
        description="Blue-noise sampling from a void-and-cluster rank mask: masks, point sets, "
                    "Mitsuba sampler plugins and their evaluation.")
    from .. import __version__
    parser.add_argument("--version", action="version", version=f"vcsampler {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for verb, modname in COMMANDS.items():
        mod = importlib.import_module(f".{modname}", __name__)
        p = sub.add_parser(verb, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP),
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except ValueError as exc:  # bad input: a clear message, no traceback
        print(f"vcsampler {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        print(f"vcsampler {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
