"""The distribution lists every package (a non-editable `pip install .` would miss one)."""

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_package_directory_is_declared():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    declared = set(cfg["packages"])
    mapping = cfg["package-dir"]
    found = set()
    for pkg, folder in mapping.items():
        base = ROOT / folder
        for init in base.rglob("__init__.py"):
            rel = init.parent.relative_to(base)
            name = ".".join([pkg, *rel.parts]) if rel.parts else pkg
            if name not in mapping or name == pkg:
                found.add(name)
    assert found == declared, f"undeclared: {found - declared}; missing: {declared - found}"


def test_a_checkout_on_pythonpath_finds_every_room(tmp_path):
    """PYTHONPATH=<repo root> with nothing installed: every room resolves into the checkout."""
    import os
    import subprocess
    import sys

    code = (
        "import importlib.util as u\n"
        "for room in ('core', 'planners', 'benchmark', 'trajectory', 'control', 'commands'):\n"
        "    print(u.find_spec('uavbench.' + room).origin)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(ROOT)
    # -S: no site-packages, so no installed uavbench (editable or not) can answer instead
    proc = subprocess.run(
        [sys.executable, "-S", "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    origins = [Path(line) for line in proc.stdout.split()]
    assert len(origins) == 6 and all(ROOT in o.parents for o in origins), origins
