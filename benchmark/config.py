"""Benchmark configuration: a TOML (or config.json) file plus command-line overrides.

Schema (every key optional; unknown keys are errors)::

    planners = ["RRTstar", "InformedRRTstar", "BDIPRRTstar+greedy"]
    runs = 20                 # runs per planner and world
    time = 1.0                # seconds per run (a safety cap when budget_checks is set)
    budget_checks = 20000     # end each run at this many collision checks (state + segment)
    workers = 1               # local Dask worker processes (when no scheduler is given)
    runs_per_shard = 10       # runs per block (one task, one fresh process, one seed)
    out = "reports/bench"     # output folder
    seed = 1                  # base seed; every block's OMPL seed derives from it
    goal_tolerance = 0.5      # m
    checker = "exact"         # collision checker strategy (exact | fcl)
    memory_mb = 4096.0        # OMPL's per-run memory limit
    progress_interval = 0.05  # s, grid of progress rows between solution events
    simplify = false          # let OMPL simplify solutions after each run (off: the paper's setup)

    # worlds: any mix of built-in names / files, and generated seeds
    worlds = ["dense250", "my_world.json"]
    seeds = [0, 1, 2]
    cylinders = 250
    dim = 3

    [params.BDIPRRTstar]      # planner parameters by registry name
    k_e = 1.5

    [sweep.BDIPRRTstar]       # a grid: the cartesian product, appended to planners
    k_e = [1.1, 1.3, 1.5]     # (lists, "a:b:step" ranges or one fixed value; variants.py)

Planner labels may be variants, ``Name[k=v,...]``, with ``k=a:b:step`` ranges; ranges and
grids are expanded when the configuration is loaded (``benchmark/variants.py``), so
``planners`` holds one label per configuration and a written ``config.json`` reruns the
same sweep. ``planners`` given as an override (``--planners``) replaces the file's
``planners`` and ``sweep`` together.

    # where the blocks run (at most one of these three; default: a local cluster)
    scheduler = "tcp://10.0.0.5:8786"     # an existing Dask scheduler
    scheduler_file = "scheduler.json"     # or its scheduler file
    [cluster]                             # or SLURM jobs started by dask-jobqueue
    cores = 8                             # per job; one single-threaded worker per core
    memory = "16GB"                       # per job
    walltime = "02:00:00"
    partition = "compute"                 # (or queue = ...)
    jobs = 4
    job_extra_directives = ["--exclusive"]
    job_script_prologue = ["source ~/venvs/uavbench/bin/activate"]

Nothing about where blocks run changes what they compute: the engine keys are not part of
a block's specification, so a sweep resumed on another engine keeps its finished blocks.

A ``config.json`` written by a previous ``uavbench bench`` is also accepted (its
``bench`` object has this schema), so one command reruns an experiment.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from . import variants
from .blocks import safe_name
from .variants import VariantError, expand_variants
from .world import BUILTIN_WORLDS, CylinderWorld, WorldError, generate_world, load_world

__all__ = [
    "DEFAULT_PLANNERS",
    "BenchConfig",
    "ConfigError",
    "WorldSpec",
    "load_config",
    "split_variant",
]

#: The quick preset's planners, also ``bench``'s default.
DEFAULT_PLANNERS = (
    "RRTstar",
    "InformedRRTstar",
    "BiTRRT",
    "RRTConnect+greedy",
    "AORRTC",
    "PRRTstar+greedy",
    "BDIPRRTstar+greedy",
)


#: Largest accepted time limit per run, s (about 11.6 days). OMPL's clock arithmetic wraps
#: for limits between 1e15 and 1e18 s (a 1e18 s limit gave runs of a few milliseconds,
#: measured); far below that, nothing a planning benchmark needs is refused.
MAX_TIME_S = 1e6
#: Largest accepted seed: seeds are 64-bit unsigned integers (numpy and OMPL).
MAX_SEED = 2**64 - 1
#: Smallest progress-row interval, s: below it the progress table grows by the thousands
#: of rows per run second and OMPL's log reader drops rows it sees as duplicates.
MIN_PROGRESS_INTERVAL_S = 1e-3


def _is_number(v: Any) -> bool:
    """A real number from a config: int or float, never a bool (TOML ``time = true``)."""
    return isinstance(v, int | float) and not isinstance(v, bool)


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


class ConfigError(ValueError):
    """A malformed or inconsistent benchmark configuration (names the key)."""


#: ``runs_per_shard`` default: a block of 10 runs costs one process start (about 0.3 s of
#: imports and problem set-up, 3 % of ten 1 s runs), loses at most 10 runs to a crash or
#: an interrupt, and splits the presets' 20 and 50 runs into 2 and 5 blocks so that two
#: or more workers stay busy to the end (docs/harness.md).
DEFAULT_RUNS_PER_SHARD = 10

_SCHEDULER = re.compile(r"^(?:(tcp|tls)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")

#: the ``[cluster]`` table (dask-jobqueue's SLURMCluster) — key: (type, required)
CLUSTER_KEYS: dict[str, tuple[type, bool]] = {
    "cores": (int, True),
    "memory": (str, True),
    "processes": (int, False),
    "walltime": (str, False),
    "queue": (str, False),
    "partition": (str, False),
    "account": (str, False),
    "jobs": (int, False),
    "job_extra_directives": (list, False),
    "job_script_prologue": (list, False),
    "python": (str, False),
    "local_directory": (str, False),
    "log_directory": (str, False),
    "interface": (str, False),
}
_WALLTIME = re.compile(r"^(\d+-)?\d{1,3}:\d{2}(:\d{2})?$")


def validate_scheduler(address: str) -> str:
    """``tcp://HOST:PORT``, ``tls://HOST:PORT`` or ``HOST:PORT`` (then tcp); returns the URL."""
    m = _SCHEDULER.match(address.strip()) if isinstance(address, str) else None
    if not m or not 0 < int(m.group(3)) < 65536:
        raise ConfigError(
            f"scheduler: expected tcp://HOST:PORT or tls://HOST:PORT (port 1-65535), "
            f"got {address!r}"
        )
    return f"{m.group(1) or 'tcp'}://{m.group(2)}:{m.group(3)}"


def validate_cluster(table: Any) -> dict[str, Any]:
    """Check a ``[cluster]`` table (types, required keys, ranges); returns a copy."""
    if not isinstance(table, dict):
        raise ConfigError("cluster: must be a table ([cluster])")
    unknown = sorted(set(table) - set(CLUSTER_KEYS))
    if unknown:
        raise ConfigError(
            f"cluster.{unknown[0]}: unknown key (known: {', '.join(sorted(CLUSTER_KEYS))})"
        )
    for key, (typ, required) in CLUSTER_KEYS.items():
        if key not in table:
            if required:
                raise ConfigError(f"cluster.{key}: required")
            continue
        v = table[key]
        if isinstance(v, bool) or not isinstance(v, typ):
            raise ConfigError(f"cluster.{key}: must be {typ.__name__}, got {v!r}")
        if typ is int and v <= 0:
            raise ConfigError(f"cluster.{key}: must be a positive integer, got {v!r}")
        if typ is list and not all(isinstance(x, str) for x in v):
            raise ConfigError(f"cluster.{key}: must be a list of strings")
    if "queue" in table and "partition" in table:
        raise ConfigError("cluster.partition: give queue or partition, not both")
    if table.get("processes", 1) > table["cores"]:
        raise ConfigError(
            f"cluster.processes: at most cores ({table['cores']}), got {table['processes']}"
        )
    if "walltime" in table and not _WALLTIME.match(table["walltime"]):
        raise ConfigError(f"cluster.walltime: expected [D-]HH:MM[:SS], got {table['walltime']!r}")
    from dask.utils import parse_bytes

    try:
        if parse_bytes(table["memory"]) <= 0:
            raise ValueError
    except ValueError:
        raise ConfigError(
            f"cluster.memory: expected a size such as '16GB', got {table['memory']!r}"
        ) from None
    return {k: list(v) if isinstance(v, list) else v for k, v in table.items()}


def split_variant(label: str) -> tuple[str, dict[str, str]]:
    """``"BDIPRRTstar[k_e=1.1,shell_p=0.9]"`` → ``("BDIPRRTstar", {...})``.

    :func:`uavbench.benchmark.variants.split_variant`, raising :class:`ConfigError`.
    """
    try:
        return variants.split_variant(label)
    except VariantError as exc:
        raise ConfigError(str(exc)) from None


@dataclass(frozen=True)
class WorldSpec:
    """Where a world comes from: a built-in name, a file, or a generator seed."""

    kind: str  # "builtin" | "file" | "seed"
    value: str | int
    cylinders: int | None = None
    dim: int = 3

    def load(self) -> CylinderWorld:
        if self.kind == "builtin":
            from .world import default_world

            return default_world(str(self.value))
        if self.kind == "file":
            return load_world(self.value)
        return generate_world(int(self.value), self.cylinders, self.dim)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class BenchConfig:
    """The effective configuration of a sweep (see the module docstring)."""

    planners: tuple[str, ...] = DEFAULT_PLANNERS
    runs: int = 20
    time: float = 1.0
    budget_checks: int | None = None
    workers: int = 1
    out: str = "reports/bench"
    seed: int = 1
    goal_tolerance: float = 0.5
    checker: str = "exact"
    memory_mb: float = 4096.0
    progress_interval: float = 0.05
    simplify: bool = False
    worlds: tuple[WorldSpec, ...] = (WorldSpec("builtin", "dense250"),)
    params: dict[str, dict[str, Any]] = field(default_factory=dict)
    runs_per_shard: int = DEFAULT_RUNS_PER_SHARD
    scheduler: str | None = None
    scheduler_file: str | None = None
    cluster: dict[str, Any] | None = None

    @property
    def engine(self) -> str:
        """Where blocks run: ``scheduler``, ``scheduler_file``, ``cluster`` or ``local``."""
        for key in ("scheduler", "scheduler_file", "cluster"):
            if getattr(self, key) is not None:
                return key
        return "local"

    def validate(self) -> None:
        """Raise :class:`ConfigError` naming the first bad key."""
        if not self.planners:
            raise ConfigError("planners: at least one planner is needed")
        if len(set(self.planners)) != len(self.planners):
            raise ConfigError("planners: a planner is listed twice")
        self._validate_numbers()
        self._validate_engine()
        if self.checker not in ("exact", "fcl"):
            raise ConfigError(f"checker: must be 'exact' or 'fcl', got {self.checker!r}")
        if not self.worlds:
            raise ConfigError("worlds: at least one world is needed")
        for name in self.params:
            if name not in self.planners:
                raise ConfigError(f"params.{name}: planner {name!r} is not in planners")

    def _validate_numbers(self) -> None:
        for key in ("runs", "workers", "runs_per_shard"):
            v = getattr(self, key)
            if not (_is_int(v) and v > 0):
                raise ConfigError(f"{key}: must be a positive integer, got {v!r}")
        for key in ("time", "goal_tolerance", "memory_mb", "progress_interval"):
            v = getattr(self, key)
            if not (_is_number(v) and math.isfinite(v) and v > 0):
                raise ConfigError(f"{key}: must be a positive number, got {v!r}")
        if self.time > MAX_TIME_S:
            raise ConfigError(f"time: at most {MAX_TIME_S:g} s per run, got {self.time!r}")
        if self.progress_interval < MIN_PROGRESS_INTERVAL_S:
            raise ConfigError(
                f"progress_interval: at least {MIN_PROGRESS_INTERVAL_S:g} s, "
                f"got {self.progress_interval!r}"
            )
        b = self.budget_checks
        if b is not None and not (_is_int(b) and 0 < b <= MAX_SEED):
            raise ConfigError(f"budget_checks: must be a positive integer, got {b!r}")
        if not (_is_int(self.seed) and 0 <= self.seed <= MAX_SEED):
            raise ConfigError(f"seed: must be an integer in [0, 2^64 - 1], got {self.seed!r}")

    def _validate_engine(self) -> None:
        given = [k for k in ("scheduler", "scheduler_file", "cluster") if getattr(self, k)]
        if len(given) > 1:
            raise ConfigError(f"{given[1]}: give only one of scheduler, scheduler_file, cluster")
        if self.scheduler is not None:
            validate_scheduler(self.scheduler)
        if self.scheduler_file is not None and not (
            isinstance(self.scheduler_file, str) and self.scheduler_file.strip()
        ):
            raise ConfigError(f"scheduler_file: must be a file path, got {self.scheduler_file!r}")
        if self.cluster is not None:
            validate_cluster(self.cluster)

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["planners"] = list(self.planners)
        d["worlds"] = [w.to_json() for w in self.worlds]
        return d


#: keys copied as they are (validated by BenchConfig.validate)
_SCALARS = (
    "runs",
    "time",
    "budget_checks",
    "workers",
    "out",
    "seed",
    "goal_tolerance",
    "checker",
    "memory_mb",
    "progress_interval",
    "simplify",
    "runs_per_shard",
    "scheduler",
    "scheduler_file",
)
#: where blocks run; giving one (in a file or as an override) replaces the others
ENGINE_KEYS = ("workers", "scheduler", "scheduler_file", "cluster")
_KEYS = {
    *_SCALARS,
    "planners",
    "worlds",
    "seeds",
    "cylinders",
    "dim",
    "params",
    "sweep",
    "cluster",
}


def _world_specs_from(
    worlds: list[Any] | None, seeds: list[Any] | None, cylinders: Any, dim: Any, base: Path
) -> tuple[WorldSpec, ...]:
    specs: list[WorldSpec] = []
    for key, value in (("cylinders", cylinders), ("dim", dim)):
        if value is not None and not seeds:
            raise ConfigError(f"{key}: needs seeds (it applies to generated worlds only)")
    if dim is None:
        dim = 3
    if dim not in (2, 3):
        raise ConfigError(f"dim: must be 2 or 3, got {dim!r}")
    if cylinders is not None and (
        isinstance(cylinders, bool) or not isinstance(cylinders, int) or cylinders < 0
    ):
        raise ConfigError(f"cylinders: must be an integer >= 0, got {cylinders!r}")
    for w in worlds or []:
        if isinstance(w, dict):  # the config.json form
            try:
                specs.append(WorldSpec(**w))
            except TypeError as exc:
                raise ConfigError(f"worlds: bad entry {w!r} ({exc})") from None
        elif isinstance(w, str) and w in BUILTIN_WORLDS:
            specs.append(WorldSpec("builtin", w))
        elif isinstance(w, str):
            p = Path(w)
            if not p.is_absolute():
                p = base / p
            specs.append(WorldSpec("file", str(p)))
        else:
            raise ConfigError(f"worlds: entries must be names or file paths, got {w!r}")
    for s in seeds or []:
        if not (_is_int(s) and 0 <= s <= MAX_SEED):
            raise ConfigError(f"seeds: must be integers in [0, 2^64 - 1], got {s!r}")
        specs.append(WorldSpec("seed", s, cylinders, dim))
    return tuple(specs)


def _table_of_tables(data: dict[str, Any], key: str) -> dict[str, dict[str, Any]]:
    """``[key.Name]`` tables (``params``, ``sweep``) as plain dicts."""
    value = data[key]
    if not isinstance(value, dict) or not all(isinstance(v, dict) for v in value.values()):
        raise ConfigError(f"{key}: must be a table of tables ([{key}.PlannerName])")
    return {k: dict(v) for k, v in value.items()}


def _engine_from(out: dict[str, Any], data: dict[str, Any], base: Path) -> None:
    """The engine keys of a file, checked; a relative scheduler file is the file's."""
    if data.get("cluster") is not None:
        out["cluster"] = validate_cluster(data["cluster"])
    for key in ("scheduler", "scheduler_file"):
        if key in out and not isinstance(out[key], str):
            raise ConfigError(f"{key}: must be a string, got {out[key]!r}")
    if "scheduler" in out:
        out["scheduler"] = validate_scheduler(out["scheduler"])
    if "scheduler_file" in out and not Path(out["scheduler_file"]).is_absolute():
        out["scheduler_file"] = str(base / out["scheduler_file"])


def _check_scalar_types(out: dict[str, Any]) -> None:
    for key in ("runs", "workers", "seed", "runs_per_shard"):
        if key in out and not _is_int(out[key]):
            raise ConfigError(f"{key}: must be an integer, got {out[key]!r}")
    if "simplify" in out and not isinstance(out["simplify"], bool):
        raise ConfigError("simplify: must be true or false")
    if "out" in out and not isinstance(out["out"], str):
        raise ConfigError("out: must be a string")


def _from_mapping(data: dict[str, Any], base: Path) -> dict[str, Any]:
    written = "bench" in data and isinstance(data["bench"], dict) and "planners" not in data
    if written:
        data = data["bench"]  # a config.json written by a previous run
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise ConfigError(f"{unknown[0]}: unknown key (known: {', '.join(sorted(_KEYS))})")
    out: dict[str, Any] = {}
    for key in _SCALARS:
        if key in data and not (data[key] is None and key in ENGINE_KEYS):
            out[key] = data[key]
    if "planners" in data:
        p = data["planners"]
        if not isinstance(p, list) or not all(isinstance(x, str) for x in p):
            raise ConfigError("planners: must be a list of planner names")
        out["planners"] = tuple(p)
    if any(k in data for k in ("worlds", "seeds", "cylinders", "dim")):
        for key in ("worlds", "seeds"):
            if key in data and not isinstance(data[key], list):
                raise ConfigError(f"{key}: must be a list")
        out["worlds"] = _world_specs_from(
            data.get("worlds"), data.get("seeds"), data.get("cylinders"), data.get("dim"), base
        )
    for key in ("params", "sweep"):
        if key in data:
            out[key] = _table_of_tables(data, key)
    _engine_from(out, data, base)
    _check_scalar_types(out)
    if written and "out" in out and not Path(out["out"]).is_absolute():
        # a config.json names its own folder relatively (the folder can be moved)
        out["out"] = str(base / out["out"])
    return out


def _read_file(path: str | Path) -> dict[str, Any]:
    """The fields of a TOML or JSON config file (errors name the file)."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ConfigError(f"config: cannot read {p}: {exc.strerror or exc}") from None
    try:
        data = json.loads(raw) if p.suffix == ".json" else tomllib.loads(raw.decode("utf-8"))
    except (json.JSONDecodeError, tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"config: {p} is malformed ({exc})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"config: {p} must hold a table/object")
    return _from_mapping(data, p.parent)


def _override_worlds(fields: dict[str, Any], overrides: dict[str, Any]) -> None:
    world_keys = {k: overrides.pop(k, None) for k in ("worlds", "seeds", "cylinders", "dim")}
    if world_keys["worlds"] or world_keys["seeds"]:
        fields["worlds"] = _world_specs_from(
            world_keys["worlds"],
            world_keys["seeds"],
            world_keys["cylinders"],
            world_keys["dim"],
            Path.cwd(),
        )
        return
    for key in ("cylinders", "dim"):
        if world_keys[key] is not None:
            raise ConfigError(f"{key}: needs seeds (it applies to generated worlds only)")


def _expand_planners(fields: dict[str, Any], overrides: dict[str, Any]) -> None:
    """Variants and ``[sweep]`` grids into one label per configuration."""
    sweep = fields.pop("sweep", None)
    if overrides.get("planners") is not None:
        fields["planners"], sweep = overrides.pop("planners"), None
    if "planners" in fields or sweep:
        try:
            fields["planners"] = expand_variants(fields.get("planners", ()), sweep)
        except VariantError as exc:
            raise ConfigError(str(exc)) from None


def load_config(path: str | Path | None = None, **overrides: Any) -> BenchConfig:
    """Read a TOML/JSON config (optional), apply non-None ``overrides``, validate.

    ``overrides`` use the same keys as the file (``worlds``/``seeds``/``cylinders``/``dim``
    given together replace the file's worlds).
    """
    fields: dict[str, Any] = _read_file(path) if path is not None else {}
    _override_worlds(fields, overrides)
    _expand_planners(fields, overrides)
    if any(overrides.get(k) is not None for k in ENGINE_KEYS):
        # an engine chosen on the command line replaces the file's (e.g. --workers 4 runs
        # locally a sweep whose config.json was written on a cluster)
        for key in ENGINE_KEYS[1:]:
            fields.pop(key, None)
    for key, value in overrides.items():
        if value is not None:
            if key == "scheduler":
                value = validate_scheduler(value)
            if key == "cluster":
                value = validate_cluster(value)
            fields[key] = value
    cfg = replace(BenchConfig(), **fields)
    cfg.validate()
    return cfg


def _source(spec: WorldSpec) -> str:
    return {"builtin": "built-in", "file": "file", "seed": "seed"}[spec.kind] + f" {spec.value}"


def load_worlds(cfg: BenchConfig) -> list[tuple[str, CylinderWorld, WorldSpec]]:
    """Load every world (errors name the world); each becomes one experiment.

    Experiment names are the worlds' names. Two worlds whose names are equal, or differ
    only in characters that file names cannot hold (``a b`` and ``a_b``), would share
    their experiment's files, so they are refused, naming both sources.
    """
    out: list[tuple[str, CylinderWorld, WorldSpec]] = []
    seen: dict[str, WorldSpec] = {}
    for spec in cfg.worlds:
        try:
            world = spec.load()
        except WorldError as exc:
            raise ConfigError(f"worlds: {exc}") from None
        key = safe_name(world.name)
        if key in seen:
            raise ConfigError(
                f"worlds: {_source(seen[key])} and {_source(spec)} both give the experiment "
                f"name {key!r}; give the worlds distinct names"
            )
        seen[key] = spec
        out.append((world.name, world, spec))
    return out
