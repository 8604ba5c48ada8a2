"""The ``uavbench`` command line: one subcommand per module in ``uavbench.commands``.

Each command module defines ``HELP`` (one line), ``add_arguments(parser)`` and
``run(args) -> int``. Bad input raises :class:`uavbench.errors.InputError` (or is
converted to it inside :func:`uavbench.errors.input_phase`), which becomes one line on
stderr and exit code 2, before anything is written.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys

from . import __version__
from .errors import InputError

#: subcommand -> module under uavbench.commands
COMMANDS = {
    "world": "world",
    "plan": "plan",
    "bench": "bench",
    "report": "report",
    "compare": "compare",
    "bench-perf": "bench_perf",
    "planners": "planners",
    "trajectory": "trajectory",
    "track": "track",
    "run": "run",
}


def _available() -> dict[str, object]:
    mods = {}
    for cmd, mod in COMMANDS.items():
        name = f"uavbench.commands.{mod}"
        try:
            mods[cmd] = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:  # a real missing dependency inside the module
                raise
    return mods


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2 (argparse's own convention)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser(command: str | None = "*") -> argparse.ArgumentParser:
    """The parser; only ``command``'s arguments are declared ("*": every command's).

    Declaring a command's arguments can import its room (choices come from there), so
    ``uavbench --help`` and ``uavbench plan ...`` declare no other command's.
    """
    parser = _Parser(prog="uavbench", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"uavbench {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for cmd, mod in _available().items():
        p = sub.add_parser(cmd, help=mod.HELP, description=mod.HELP)
        if command in ("*", cmd):
            mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def _command(argv: list[str]) -> str | None:
    """The subcommand named on the command line (None: none named, e.g. ``--help``)."""
    return next((a for a in argv if not a.startswith("-")), None)


def _log_to_stdout() -> None:
    """Library code logs (``logging``); the command line shows its INFO lines plainly."""
    logger = logging.getLogger("uavbench")
    if not logger.handlers:
        handler = logging.StreamHandler(sys.stdout)
        handler.setFormatter(logging.Formatter("%(message)s"))
        logger.addHandler(handler)
        logger.setLevel(logging.INFO)
        logger.propagate = False


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    _log_to_stdout()
    # user planners given as module.path:ClassName are importable from the working
    # directory, as with `python -m` (appended: never shadows installed packages)
    if os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(_command(argv)).parse_args(argv)
    try:
        code = int(args._run(args))
    except InputError as exc:
        print(f"uavbench {args.command}: error: {exc}", file=sys.stderr)
        code = 2
    except OSError as exc:  # an output that could not be written after the work was done
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"uavbench {args.command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        code = 1
    except KeyboardInterrupt:
        print(f"uavbench {args.command}: interrupted", file=sys.stderr)
        code = 130
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
