"""Run blocks: the unit of work of a sweep, and the OMPL logs they produce.

A *block* is ``runs_per_shard`` consecutive runs of one planner on one world, run by one
task in one fresh process with its own derived OMPL seed. Its specification is a plain
dict (:func:`block_spec`): everything the worker needs and nothing about where it runs,
so the same seeds give the same runs whatever the engine, the worker count or the order
in which blocks finish. A block's ``spec_hash`` covers every key that changes its
results; resume keeps a block whose files on disk carry the same hash.

This module also reads, checks and merges OMPL benchmark logs. OMPL's own reader
(``readBenchmarkLog``) trusts its input: a truncated log makes it raise ``StopIteration``
half-way through a database. :func:`parse_log` checks the whole structure first (every
count, every row's width), so a damaged block is found before anything is merged, and
:func:`merge_experiment` writes one experiment from its blocks in a fixed order (planners
as configured, blocks in run order), whatever order they finished in.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.atomic import write_bytes_atomic

__all__ = [
    "BLOCK_START_S",
    "RUN_MARGIN_S",
    "RUN_OVERRUN",
    "LogError",
    "OmplLog",
    "block_name",
    "block_seed",
    "block_spec",
    "block_timeout",
    "run_timeout",
    "load_block",
    "merge_experiment",
    "parse_log",
    "plan_blocks",
    "safe_name",
    "stored_path",
    "write_block",
]

#: seconds a block's process may take to start: interpreter, imports of numpy/scipy/ompl
#: (seconds from a network file system, tens of seconds on an oversubscribed node: a stress
#: run of 8 workers on 2 busy cores took over a minute), problem construction
BLOCK_START_S = 300.0
#: a run may overrun its time limit by this factor (Python planners check the clock once
#: per iteration; the wheel's planners overrun by up to ~15 %) ...
RUN_OVERRUN = 1.5
#: ... plus this many seconds of per-run work (OMPL's set-up before the first run, result
#: extraction, our exact verification of the path, progress rows) on a loaded node
RUN_MARGIN_S = 10.0

#: keys of the bench configuration copied into every block spec as they are (extend
#: here: a new key reaches the worker and the spec hash with no other change)
SPEC_KEYS = (
    "time",
    "budget_checks",
    "memory_mb",
    "goal_tolerance",
    "checker",
    "progress_interval",
    "simplify",
)

_SAFE = re.compile(r"[^A-Za-z0-9_.+-]")


def safe_name(name: str) -> str:
    """A file-name-safe form of an experiment or planner name."""
    return _SAFE.sub("_", name)


def block_name(experiment: str, planner: str, block: int) -> str:
    """The file stem of block ``block`` of ``planner`` on ``experiment``."""
    return f"{safe_name(experiment)}__{safe_name(planner)}__b{block}"


def block_seed(base: int, experiment: str, planner: str, block: int) -> int:
    """Deterministic OMPL seed of one block (> 0: OMPL ignores 0)."""
    return zlib.crc32(f"{base}:{experiment}:{planner}:{block}".encode()) % 2_000_000_000 + 1


def run_timeout(time_s: float) -> float:
    """Longest a single run may take, s: its limit × overrun + margin."""
    return time_s * RUN_OVERRUN + RUN_MARGIN_S


def block_timeout(runs: int, time_s: float) -> float:
    """Wall-clock limit of a block's process, s: start-up + runs × the run limit.

    The task also enforces the parts: :data:`BLOCK_START_S` until the process reports it
    is ready, then :func:`run_timeout` between two finished runs, so a hung planner is
    stopped one run's allowance after its last run, not at the end of the whole budget.
    """
    return BLOCK_START_S + runs * run_timeout(time_s)


def _hash(spec: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]


def block_spec(
    cfg,
    experiment: str,
    world: dict[str, Any],
    world_spec: dict[str, Any],
    planner: str,
    block: int,
    first_run: int,
    runs: int,
    experiment_parameters: list,
) -> dict[str, Any]:
    """The plain-dict specification of one block (what a worker process receives).

    ``name``, the ``*timeout_s`` limits and (set on the worker) ``log`` are not hashed:
    they do not change what the block computes.
    """
    s: dict[str, Any] = {
        "experiment": experiment,
        "world": world,
        "world_spec": world_spec,
        "planner": planner,
        "params": cfg.params.get(planner, {}),
        "block": block,
        "first_run": first_run,
        "runs": runs,
        **{k: getattr(cfg, k) for k in SPEC_KEYS},
        "ompl_seed": block_seed(cfg.seed, experiment, planner, block),
        "experiment_parameters": experiment_parameters,
    }
    s["spec_hash"] = _hash(s)
    s["name"] = block_name(experiment, planner, block)
    s["timeout_s"] = block_timeout(runs, float(cfg.time))
    s["start_timeout_s"] = BLOCK_START_S
    s["run_timeout_s"] = run_timeout(float(cfg.time))
    return s


def plan_blocks(runs: int, per_block: int) -> list[tuple[int, int]]:
    """``(first_run, count)`` of each block: ``per_block`` runs each, the last one shorter."""
    n = math.ceil(runs / per_block)
    return [(k * per_block, min(per_block, runs - k * per_block)) for k in range(n)]


# ---------------------------------------------------------------------------- OMPL logs


class LogError(ValueError):
    """An OMPL benchmark log that is truncated or malformed (names the line)."""


@dataclass
class PlannerSection:
    name: str
    common: list[str]
    run_props: list[str]
    runs: list[list[str]]
    progress_props: list[str] | None = None
    progress: list[list[list[str]]] = field(default_factory=list)


@dataclass
class OmplLog:
    header: list[str]  # every line before "N planners", without newlines
    planners: list[PlannerSection]

    @property
    def experiment(self) -> str:
        return next(ln[len("Experiment ") :] for ln in self.header if ln.startswith("Experiment "))

    @property
    def total_time(self) -> float:
        for ln in self.header:
            m = _TOTAL.fullmatch(ln)
            if m:
                return float(m.group(1))
        return 0.0

    def text(self) -> str:
        out = [*self.header, f"{len(self.planners)} planners"]
        for p in self.planners:
            out += [p.name, f"{len(p.common)} common properties", *p.common]
            out += [f"{len(p.run_props)} properties for each run", *p.run_props]
            out.append(f"{len(p.runs)} runs")
            out += ["".join(f"{v}; " for v in row) for row in p.runs]
            if p.progress_props is not None:
                out += [f"{len(p.progress_props)} progress properties for each run"]
                out += p.progress_props
                out.append(f"{len(p.progress)} runs")
                out += ["".join("".join(f"{v}," for v in s) + ";" for s in r) for r in p.progress]
            out.append(".")
        return "\n".join(out) + "\n"


_COUNT = {
    "planners": re.compile(r"(\d+) planners"),
    "common": re.compile(r"(\d+) common properties"),
    "props": re.compile(r"(\d+) properties for each run"),
    "runs": re.compile(r"(\d+) runs"),
    "progress": re.compile(r"(\d+) progress properties for each run"),
}
_TOTAL = re.compile(r"([-+0-9.eE]+) seconds spent to collect the data")
_PER_PLANNER = re.compile(r"(\d+) runs per planner")
#: a property: a name and an SQL type (``INTEGER``, ``REAL``, ``VARCHAR(16)``, ...)
_PROP = re.compile(r"\S.* [A-Z]+(?:\(\d+\))?")


class _LogReader:
    """Line-by-line reader of an OMPL log; every check names the line it failed on."""

    def __init__(self, text: str) -> None:
        lines = text.split("\n")
        if not lines or lines[-1] != "":
            raise LogError("the log does not end with a newline (truncated)")
        lines.pop()
        self.lines = lines
        self.pos = 0

    def take(self, what: str) -> str:
        if self.pos >= len(self.lines):
            raise LogError(f"line {self.pos + 1}: ended before {what} (truncated)")
        self.pos += 1
        return self.lines[self.pos - 1]

    def count(self, kind: str) -> int:
        ln = self.take(f"the {kind} count")
        m = _COUNT[kind].fullmatch(ln)
        if not m:
            want = _COUNT[kind].pattern.replace("(\\d+)", "<n>")
            raise LogError(f"line {self.pos}: expected '{want}', got {ln[:60]!r}")
        return int(m.group(1))

    def header(self) -> list[str]:
        lines = self.lines
        if not lines or not lines[0].startswith("OMPL version"):
            raise LogError("line 1: not an OMPL benchmark log")
        k = next((i for i, ln in enumerate(lines) if _COUNT["planners"].fullmatch(ln)), None)
        if k is None:
            raise LogError("no planner count line (truncated header)")
        header = lines[:k]
        if not any(ln.startswith("Experiment ") for ln in header):
            raise LogError("header: no 'Experiment <name>' line")
        if not any(_TOTAL.fullmatch(ln) for ln in header):
            raise LogError("header: no 'seconds spent to collect the data' line")
        self.pos = k
        return header

    def section(self) -> PlannerSection:
        name = self.take("a planner name")
        if not name or _COUNT["common"].fullmatch(name):
            raise LogError(f"line {self.pos}: expected a planner name, got {name!r}")
        common = [self.take("a common property") for _ in range(self.count("common"))]
        props = [self.take("a run property name") for _ in range(self.count("props"))]
        for i, p in enumerate(props):
            if not _PROP.fullmatch(p):
                raise LogError(f"line {self.pos - len(props) + i + 1}: bad property name {p!r}")
        runs = []
        for _ in range(self.count("runs")):
            values = self.take("a run").split("; ")
            if values[-1] != "" or len(values) - 1 != len(props):
                raise LogError(
                    f"line {self.pos}: a run row with {len(values) - 1} values, "
                    f"expected {len(props)}"
                )
            runs.append(values[:-1])
        section = PlannerSection(name, common, props, runs)
        if self.take("'.' or the progress properties") != ".":
            self.pos -= 1
            self.progress(section)
        return section

    def progress(self, section: PlannerSection) -> None:
        section.progress_props = [
            self.take("a progress property") for _ in range(self.count("progress"))
        ]
        n = self.count("runs")
        if n != len(section.runs):
            raise LogError(f"line {self.pos}: progress of {n} runs, expected {len(section.runs)}")
        width = len(section.progress_props)
        for _ in range(n):
            ln = self.take("a progress row")
            samples = []
            for chunk in ln.split(";")[:-1] if ln else []:
                vals = chunk.split(",")
                if vals[-1] != "" or len(vals) - 1 != width:
                    raise LogError(f"line {self.pos}: a progress sample of the wrong width")
                samples.append(vals[:-1])
            if ln and not ln.endswith(";"):
                raise LogError(f"line {self.pos}: a progress row is cut short")
            section.progress.append(samples)
        if self.take("'.'") != ".":
            raise LogError(f"line {self.pos}: expected '.' after the progress rows")


def parse_log(text: str) -> OmplLog:
    """Parse and check an OMPL benchmark log; raises :class:`LogError` naming the line."""
    reader = _LogReader(text)
    header = reader.header()
    planners = [reader.section() for _ in range(reader.count("planners"))]
    if reader.pos != len(reader.lines):
        raise LogError(f"line {reader.pos + 1}: unexpected text after the last planner")
    return OmplLog(header, planners)


def _merge_sections(sections: list[PlannerSection]) -> PlannerSection:
    """One planner's blocks as one section: runs concatenated, columns united."""
    first = sections[0]
    props: list[str] = []
    for s in sections:
        props += [p for p in s.run_props if p not in props]
    runs = []
    for s in sections:
        idx = {p: i for i, p in enumerate(s.run_props)}
        runs += [[row[idx[p]] if p in idx else "" for p in props] for row in s.runs]
    pprops: list[str] | None = None
    for s in sections:
        if s.progress_props is not None:
            pprops = (pprops or []) + [p for p in s.progress_props if p not in (pprops or [])]
    progress: list[list[list[str]]] = []
    if pprops is not None:
        for s in sections:
            if s.progress_props is None:
                progress += [[] for _ in s.runs]
                continue
            idx = {p: i for i, p in enumerate(s.progress_props)}
            progress += [
                [[smp[idx[p]] if p in idx else "" for p in pprops] for smp in run]
                for run in s.progress
            ]
    return PlannerSection(first.name, first.common, props, runs, pprops, progress)


def merge_experiment(blocks: list[list[OmplLog]], out: Path) -> None:
    """Write one experiment's log from its blocks, grouped by planner, in the given order.

    The header is the first block's, with the planner count, the runs per planner (the
    largest count present) and the total time (the sum over blocks) fixed; the per-block
    seeds, hosts and times are in ``config.json``.
    """
    sections = [_merge_sections([b.planners[0] for b in group]) for group in blocks if group]
    first = next(b for group in blocks for b in group)
    total = sum(b.total_time for group in blocks for b in group)
    per_planner = max(len(s.runs) for s in sections)
    header = []
    for ln in first.header:
        if _TOTAL.fullmatch(ln):
            ln = f"{total!r} seconds spent to collect the data"
        elif _PER_PLANNER.fullmatch(ln):
            ln = f"{per_planner} runs per planner"
        header.append(ln)
    write_bytes_atomic(out, OmplLog(header, sections).text().encode())


# ---------------------------------------------------------------------------- storage


def check_block(spec: dict[str, Any], log: bytes, side: bytes) -> tuple[OmplLog, dict]:
    """Parse a block's log and side data and check them against its spec."""
    try:
        parsed = parse_log(log.decode("utf-8"))
    except UnicodeDecodeError:
        raise LogError("the log is not UTF-8 text") from None
    try:
        data = json.loads(side)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise LogError(f"side data: {exc}") from None
    if not isinstance(data, dict) or data.get("spec_hash") != spec["spec_hash"]:
        raise LogError("side data: written for another specification")
    if len(parsed.planners) != 1 or parsed.experiment != spec["experiment"]:
        raise LogError("the log holds another experiment or several planners")
    n = len(parsed.planners[0].runs)
    if n != spec["runs"] or data.get("runs") != n:
        raise LogError(f"the log holds {n} runs, expected {spec['runs']}")
    return parsed, data


def write_block(folder: Path, spec: dict[str, Any], log: bytes, side: dict) -> None:
    """Store a finished block (side file first: the log's presence marks it complete)."""
    folder.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(folder / f"{spec['name']}.json", (json.dumps(side) + "\n").encode())
    write_bytes_atomic(folder / f"{spec['name']}.log", log)


def load_block(folder: Path, spec: dict[str, Any]) -> tuple[OmplLog, dict] | str:
    """A stored block, checked; or why it must run: ``"missing"``, ``"stale"``, a damage."""
    log_p, side_p = folder / f"{spec['name']}.log", folder / f"{spec['name']}.json"
    if not log_p.exists():
        return "missing"
    try:
        side = side_p.read_bytes()
        log = log_p.read_bytes()
    except OSError as exc:
        return f"unreadable ({exc.strerror or exc})"
    try:
        if json.loads(side).get("spec_hash") != spec["spec_hash"]:
            return "stale"
    except (json.JSONDecodeError, UnicodeDecodeError, AttributeError):
        pass  # reported as damage below
    try:
        return check_block(spec, log, side)
    except LogError as exc:
        return f"damaged: {exc}"


def stored_path(bench_out: str | Path, experiment: str, planner: str, index: int) -> list:
    """The stored final path of run ``index`` (in run order) of a planner on an experiment.

    ``index`` counts the planner's runs as the database lists them: the blocks that are in
    it (``config.json`` lists them, in order), so a failed block shifts later runs down.
    """
    bench_out = Path(bench_out)
    cfg = json.loads((bench_out / "config.json").read_text())
    seen = 0
    for b in cfg.get("blocks", []):
        if b["experiment"] != experiment or b["planner"] != planner or not b["in_database"]:
            continue
        if index < seen + b["runs"]:
            side = json.loads((bench_out / b["log"]).with_suffix(".json").read_text())
            paths = side.get("paths") or []
            if index - seen < len(paths) and paths[index - seen] is not None:
                return paths[index - seen]
            break
        seen += b["runs"]
    raise ValueError(f"no stored path for run {index} of {planner} on {experiment}")
