"""``uavbench planners``: every planner a name resolves to, with language, origin, parameters."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..errors import input_phase

HELP = "list the planners (OMPL's, ours, installed plug-ins): language, origin, parameters"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "names",
        nargs="*",
        metavar="NAME",
        help="only these planners (any name a command accepts: X+greedy, module:Class)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print a JSON list of objects (name, language, source, params, ...)",
    )


def _origin(d: dict[str, Any]) -> str:
    dist = " ".join(x for x in (d["distribution"], d["version"]) if x)
    if d["source"] == "ompl":
        return f"OMPL built-in ({dist})"
    if d["source"] == "entry-point":
        return f"plug-in from {dist}"
    if d["source"] == "import-path":
        return "import path"
    return dist


def _language(d: dict[str, Any]) -> str:
    inner = d.get("inner_language")
    return (
        d["language"] if not inner or inner == d["language"] else f"{d['language']} around {inner}"
    )


def _text(rows: list[dict[str, Any]]) -> str:
    lines: list[str] = []
    for d in rows:
        head = f"{d['name']}  [{_language(d)}; {_origin(d)}]"
        lines.append(head + (f"  {d['description']}" if d["description"] else ""))
        if d["params"] is None:
            lines.append("    (declares no parameters)")
        for p in d["params"] or []:
            default = "none" if p["default"] is None else p["default"]
            if isinstance(default, bool):
                default = "true" if default else "false"
            unit = "" if p["unit"] == "1" else f" {p['unit']}"
            lines.append(
                f"    {p['name']}: {p['type']} = {default}{unit}, {p['range']}"
                + (f"; {p['description']}" if p["description"] else "")
            )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from ..planners import registry

    with input_phase():
        if args.names:
            entries = [registry.resolve(n) for n in args.names]
        else:
            entries = registry.all_entries()
    rows = [registry.describe(e) for e in entries]
    if not args.names:
        rows += registry.describe_modifiers()
        for line in registry.plugin_problems():
            print(f"uavbench planners: warning: {line}", file=sys.stderr)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print(_text(rows))
    return 0
