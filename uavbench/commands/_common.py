"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from ..core.atomic import write_text_atomic
from ..core.jsontext import strict_json
from ..errors import InputError, input_phase

__all__ = [
    "add_world_arguments",
    "check_out_dir",
    "check_plot",
    "check_writable",
    "nonneg_int",
    "parse_params",
    "positive_float",
    "positive_int",
    "seed_int",
    "time_limit",
    "world_from_args",
    "write_json",
]


def positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (v > 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text}")
    return v


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if v <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return v


def nonneg_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return v


def time_limit(text: str) -> float:
    """A per-run time limit, s: positive, finite, at most OMPL's safe maximum."""
    from ..benchmark.config import MAX_TIME_S

    v = positive_float(text)
    if v > MAX_TIME_S:
        raise argparse.ArgumentTypeError(f"at most {MAX_TIME_S:g} s, got {text}")
    return v


def seed_int(text: str) -> int:
    """A seed: an integer in [0, 2^64 - 1] (what numpy and OMPL accept)."""
    from ..benchmark.config import MAX_SEED

    v = nonneg_int(text)
    if v > MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be at most 2^64 - 1, got {text}")
    return v


def add_world_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("world (default: the built-in dense250)")
    g.add_argument(
        "--world",
        metavar="FILE",
        help="world JSON file, or a built-in name (dense250, dense2d)",
    )
    g.add_argument("--seed", type=seed_int, help="generate a world from this seed instead")
    g.add_argument("--cylinders", type=nonneg_int, help="cylinder count for --seed")
    g.add_argument("--dim", type=int, choices=(2, 3), default=3, help="dimension for --seed")


def command_line() -> list[str]:
    """The command as typed, for provenance: ``uavbench`` and its arguments (the path of
    the launcher script or ``__main__.py`` says nothing and is machine-specific)."""
    return ["uavbench", *sys.argv[1:]]


def add_budget_argument(p: argparse.ArgumentParser, each: str = "each run") -> None:
    """``--budget-checks N``: the hardware-independent end of a run."""
    p.add_argument(
        "--budget-checks",
        type=positive_int,
        metavar="N",
        help=f"end {each} at N collision checks (state + segment); --time stays a safety cap",
    )


def world_from_args(args: argparse.Namespace):
    from ..benchmark.world import resolve_world

    with input_phase():
        if args.world is not None and args.seed is not None:
            raise InputError("give --world or --seed, not both")
        if args.cylinders is not None and args.seed is None:
            raise InputError("--cylinders needs --seed")
        return resolve_world(args.world, seed=args.seed, n_cylinders=args.cylinders, dim=args.dim)


def world_label(args: argparse.Namespace, world) -> str:
    if args.world is not None:
        return os.path.basename(args.world)
    if args.seed is not None:
        return f"seed:{args.seed}"
    return world.name


def parse_params(items: list[str] | None) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise InputError(f"--param {item!r}: expected name=value")
        out[key.strip()] = value.strip()
    return out


def _creatable(p: Path, flag: str) -> None:
    """``p`` (file or folder) can be created: every existing ancestor is a folder and the
    nearest one accepts a new file (probed with a temporary file, removed at once)."""
    probe = p if p.is_dir() else p.parent
    probe = Path(os.path.abspath(probe))
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise InputError(f"{flag} {p}: {probe} is a file, not a folder")
    try:
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as exc:
        raise InputError(f"{flag} {p}: cannot write in {probe} ({exc.strerror or exc})") from None


def plot_formats() -> set[str]:
    """File suffixes matplotlib can write (``png``, ``pdf``, ``svg``, ...)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return set(FigureCanvasBase.get_supported_filetypes())


def check_writable(
    path: str | os.PathLike,
    flag: str = "--out",
    *,
    suffixes: set[str] | None = None,
) -> Path:
    """Validate an output *file* before any work: not a folder, its folder creatable and
    writable, and (if given) its suffix one of ``suffixes`` (without the dot)."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{flag} {p}: is a folder, a file name is needed")
    if suffixes is not None:
        ext = p.suffix.lower().lstrip(".")
        if ext not in suffixes:
            raise InputError(
                f"{flag} {p}: unknown file type {p.suffix or '(none)'!r} "
                f"(known: {', '.join(sorted(suffixes))})"
            )
    _creatable(p, flag)
    return p


def check_plot(path: str | os.PathLike, flag: str = "--plot") -> Path:
    """Validate a figure file: writable, and a format matplotlib can write."""
    return check_writable(path, flag, suffixes=plot_formats())


def check_out_dir(path: str | os.PathLike, flag: str = "--out") -> Path:
    """Validate an output *folder* before any work: a folder or creatable as one."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{flag} {p}: exists and is not a folder")
    _creatable(p, flag)
    return p


def write_json(path: str | os.PathLike, data: Any) -> None:
    """Write strict JSON atomically (no temporary file is left behind on failure)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(p, strict_json(data))
