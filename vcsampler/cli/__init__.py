"""``vcsampler`` command line: one verb per module of this package.

Each command module defines ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``
and imports its heavy dependencies (numba, Mitsuba) inside ``run`` so that ``--help`` stays fast.

One grammar for every verb (the helpers below): ``-o/--output`` names what a verb writes,
``--variant`` and ``-j/--jobs`` are spelt alike wherever Mitsuba runs, a sampler is written
``name[:key=value,...]`` or as a JSON object (:mod:`vcsampler.samplers.spec`).  Bad input ends with one
line ``vcsampler VERB: error: ...`` and exit status 2, before any long work; a mistyped option prints
the verb's usage.
"""
from __future__ import annotations

import argparse
import difflib
import importlib
import sys

from .. import interrupt

# verb -> module of this package; the order is the order of `vcsampler --help`
COMMANDS = {
    "mask": "mask",
    "optimize": "optimize",
    "paper": "paper",
    "render": "render",
    "eval": "evaluate",
    "check": "check",
    "envlights": "envlights",
}


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Appends ``(default: X)`` to an option's help only where the help does not already say its default
    and the default is a value (not ``None`` or ``False``)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text.lower() or any(action.default is v for v in (None, False, argparse.SUPPRESS)):
            return text
        if action.option_strings or action.nargs in (argparse.OPTIONAL, argparse.ZERO_OR_MORE):
            return text + " (default: %(default)s)"
        return text


class _DeprecatedAlias(argparse.Action):
    """An old spelling of an option: stores into the new option's ``dest`` and says it is deprecated."""

    def __init__(self, option_strings, dest, new: str = "", **kw):
        self.new = new
        super().__init__(option_strings, dest, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"{parser.prog}: warning: {option_string} is deprecated, use {self.new}", file=sys.stderr)
        setattr(namespace, self.dest, values)


def add_output(parser, help: str, *, default=None, metavar: str = "PATH", required: bool = False,
               deprecated: tuple[str, ...] = ()):
    """``-o/--output`` (plus hidden, deprecated old spellings storing into ``output``: the verb checks that
    one of them was given)."""
    parser.add_argument("-o", "--output", default=default, metavar=metavar, required=required, help=help)
    for old in deprecated:
        parser.add_argument(old, dest="output", action=_DeprecatedAlias, new="-o/--output", metavar=metavar,
                            help=argparse.SUPPRESS)


def add_variant(parser) -> None:
    """``--variant``: the Mitsuba variant (default: :func:`vcsampler.variant`'s choice)."""
    parser.add_argument("--variant", default=None,
                        help="Mitsuba variant, e.g. llvm_ad_rgb or scalar_rgb (default: the active one, "
                             "$VCSAMPLER_VARIANT, else llvm_ad_rgb; scalar_rgb where libLLVM is too old)")


def add_jobs(parser, help: str, default=None) -> None:
    """``-j/--jobs``."""
    parser.add_argument("-j", "--jobs", type=int, default=default, metavar="N", help=help)


def check_jobs(jobs, name: str = "--jobs"):
    """``jobs`` (``None`` kept) as an integer in [1, 256]; ``ValueError`` naming the option otherwise."""
    if jobs is not None and not 1 <= jobs <= 256:
        raise ValueError(f"{name} must be an integer in [1, 256], got {jobs}")
    return jobs


def set_threads(jobs) -> int:
    """Use ``jobs`` threads for Mitsuba and Dr.Jit (``None``: their default, one per core); returns the
    previous count, to restore it with."""
    import drjit as dr
    old = int(dr.thread_count())
    if jobs is not None:
        dr.sync_thread()
        dr.set_thread_count(int(jobs))
    return old


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, argparse.ArgumentParser]]:
    """The ``vcsampler`` parser and its verbs' parsers (``{verb: parser}``)."""
    parser = argparse.ArgumentParser(
        prog="vcsampler",
        description="Blue-noise sampling from a void-and-cluster rank mask: masks, point sets, "
                    "Mitsuba sampler plugins and their evaluation.")
    from .. import __version__
    parser.add_argument("--version", action="version", version=f"vcsampler {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    verbs = {}
    for verb, modname in COMMANDS.items():
        mod = importlib.import_module(f".{modname}", __name__)
        p = sub.add_parser(verb, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP),
                           formatter_class=HelpFormatter)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
        verbs[verb] = p
    return parser, verbs


def _unknown(verb_parser: argparse.ArgumentParser, extra: list[str]) -> str:
    """``unrecognized arguments: ...``, with the closest option of the verb for a mistyped one."""
    text = f"unrecognized arguments: {' '.join(extra)}"
    options = [s for a in verb_parser._actions for s in a.option_strings if a.help != argparse.SUPPRESS]
    for word in extra:
        if word.startswith("-"):
            close = difflib.get_close_matches(word.split("=")[0], options, n=1)
            if close:
                return f"{text} (did you mean {close[0]}?)"
    return text


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if a in COMMANDS), None)
    with interrupt.terminating():  # SIGTERM cleans up as Ctrl-C does
        try:
            parser, verbs = build_parser()  # imports the verbs' modules: Ctrl-C may land here too
            args, extra = parser.parse_known_args(argv)
            args.argv = argv  # the command line as given (vcsampler paper records it)
            if extra:  # argparse would print the top-level usage: print the verb's
                verbs[args.command].error(_unknown(verbs[args.command], extra))
            command = args.command
            return int(args._run(args) or 0)
        except (ValueError, OSError) as exc:  # bad input, a missing or unwritable file: one line, no traceback
            if interrupt.interrupted(exc):
                return _interrupted(command, interrupt.cause(exc))
            message = " ".join(str(exc).split()) if isinstance(exc, ValueError) else _os_error(exc)
            print(f"vcsampler {command}: error: {message}", file=sys.stderr)
            return 2
        except KeyboardInterrupt as exc:  # Ctrl-C, also inside a render (vcsampler.interrupt): nothing half-done kept
            return _interrupted(command, exc)
        except Exception as exc:  # an import or a render that Ctrl-C stopped comes wrapped
            if interrupt.interrupted(exc):
                return _interrupted(command, interrupt.cause(exc))
            raise


def option_message(message: str, options: dict) -> str:
    """``message`` with a leading field name of a configuration object (``"seeds must be ..."``,
    ``"shape: ..."``) replaced by the command-line option that sets it (``options``: field -> option)."""
    for field_, option in options.items():
        if message.startswith(field_) and message[len(field_):len(field_) + 1] in (" ", ":"):
            return option + message[len(field_):]
    return message


def _interrupted(command, exc=None) -> int:
    """One line and the shell's code for the signal: 130 for Ctrl-C (SIGINT), 143 for SIGTERM."""
    term = isinstance(exc, interrupt.Terminated)
    print(f"vcsampler{f' {command}' if command else ''}: {'terminated' if term else 'interrupted'}", file=sys.stderr)
    return 143 if term else 130


def _os_error(exc: OSError) -> str:
    if exc.filename is not None and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
