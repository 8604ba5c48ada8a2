"""Type-check with mypy the ``uavbench.*`` packages that pyproject.toml's ``[tool.mypy]`` lists.

The rooms sit at the top level (``planners/``, ``core/``, ...) and setuptools'
``package-dir`` installs them as ``uavbench.planners``, ``uavbench.core``, ...; they import
each other relatively (``from ..core.loader import load_object``). mypy resolves modules
from folder names only: given the folders it checks ``planners`` as a top-level package,
finds no ``..core`` above it, and types every name imported from the core as ``Any``
(silently, under ``ignore_missing_imports``). It cannot follow the editable install either
(setuptools maps the folders with an import hook, which mypy does not run).

So this script builds the installed layout from ``package-dir``, as symbolic links under
mypy's cache folder (``.mypy_cache/uavbench-layout/uavbench/planners -> planners/``, ...),
points ``MYPYPATH`` at it and runs mypy with the settings in pyproject.toml, rewriting the
linked paths in mypy's report back to the repository's own paths.

Usage: ``python scripts/typecheck.py [mypy arguments]``; the exit code is mypy's.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAYOUT = ROOT / ".mypy_cache" / "uavbench-layout"
PACKAGE = "uavbench"


def package_dirs() -> dict[str, str]:
    """setuptools' ``package-dir``: package name -> folder, relative to the repository."""
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)["tool"]["setuptools"]["package-dir"]


def _rooms(dirs: dict[str, str]) -> dict[str, str]:
    """The subpackages ``package-dir`` maps: ``{"planners": "planners", ...}``."""
    prefix = f"{PACKAGE}."
    return {name.removeprefix(prefix): folder for name, folder in dirs.items() if name != PACKAGE}


def _link(link: Path, target: Path) -> None:
    if link.is_symlink() and link.resolve() == target.resolve():
        return
    if link.is_symlink():
        link.unlink()
    link.symlink_to(target, target_is_directory=target.is_dir())


def build_layout(dirs: dict[str, str]) -> Path:
    """Create (or refresh) the linked ``uavbench`` package; return the folder holding it."""
    package = LAYOUT / PACKAGE
    package.mkdir(parents=True, exist_ok=True)
    rooms = _rooms(dirs)
    own = ROOT / dirs[PACKAGE]
    for link in package.iterdir():  # a module since removed or renamed
        if link.is_symlink() and not link.exists():
            link.unlink()
    for entry in own.iterdir():  # the package root's own modules and subpackages
        if entry.name not in rooms and entry.name != "__pycache__":
            _link(package / entry.name, entry)
    for room, folder in rooms.items():
        _link(package / room, ROOT / folder)
    return LAYOUT


def _real_paths(report: str, layout: Path, dirs: dict[str, str]) -> str:
    """The report with linked paths replaced by the repository's (mypy names files as it
    found them: absolute, or relative to the working folder)."""
    linked = layout / PACKAGE
    for prefix in (linked, linked.relative_to(ROOT)):
        for room, folder in _rooms(dirs).items():
            report = report.replace(f"{prefix / room}{os.sep}", f"{folder}{os.sep}")
        report = report.replace(f"{prefix}{os.sep}", f"{dirs[PACKAGE]}{os.sep}")
    return report


def main(argv: list[str]) -> int:
    dirs = package_dirs()
    layout = build_layout(dirs)
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", *argv],
        cwd=ROOT,
        env=dict(os.environ, MYPYPATH=str(layout)),
        capture_output=True,
        text=True,
        check=False,
    )
    sys.stdout.write(_real_paths(proc.stdout, layout, dirs))
    sys.stderr.write(_real_paths(proc.stderr, layout, dirs))
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
