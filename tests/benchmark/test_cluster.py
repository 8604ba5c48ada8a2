"""Sweeps on Dask: a LocalCluster, a real multi-process cluster, lost workers, SLURM scripts."""

from __future__ import annotations

import dataclasses
import json
import socket
import subprocess

import pytest
from distributed import Client

from uavbench.benchmark.blocks import parse_log
from uavbench.benchmark.config import ConfigError, load_config
from uavbench.benchmark.engines import make_slurm_cluster, run_block
from uavbench.benchmark.runner import plan_sweep, run_sweep, validate_sweep

#: results of a first-solution planner that depend on its seed only, never on the clock
SEEDED_COLUMNS = {
    "solved": "solved BOOLEAN",
    "solution_length": "solution length REAL",
    "solution_segments": "solution segments INTEGER",
    "first_solution_length": "first solution length REAL",
    "state_checks": "state checks INTEGER",
    "segment_checks": "segment checks INTEGER",
    "graph_states": "graph states INTEGER",
    "exact_clearance": "exact clearance REAL",
}
#: RRTConnect stops at its first solution, in milliseconds here: its runs never meet
#: the time limit, so they are a function of the block seed alone
FIRST_SOLUTION = dict(planners=["RRTConnect"], runs=4, runs_per_shard=2, time=2.0)


def _direct_rows(cfg) -> tuple[list[dict[str, str]], list]:
    """Each block run by the task function itself, in this process, in reverse order."""
    specs = plan_sweep(cfg, validate_sweep(cfg))
    done = {}
    for spec in reversed(specs):  # another completion order than any cluster's
        out = run_block(spec)
        assert out["status"] == "ok", out["stderr"]
        done[spec["name"]] = out
    rows, paths = [], []
    for spec in specs:
        sec = parse_log(done[spec["name"]]["log"].decode()).planners[0]
        rows += [dict(zip(sec.run_props, r, strict=True)) for r in sec.runs]
        paths += json.loads(done[spec["name"]]["side"])["paths"]
    return rows, paths


def _assert_same_runs(runs, rows, stored_paths, paths):
    assert len(runs) == len(rows)
    for (_, r), ref in zip(runs.iterrows(), rows, strict=True):
        for col, prop in SEEDED_COLUMNS.items():
            assert float(r[col]) == pytest.approx(float(ref[prop]), rel=1e-9, abs=1e-12), col
    assert stored_paths == paths


def _stored_paths(out, runs):
    from uavbench.benchmark.blocks import stored_path

    return [
        stored_path(out, r.experiment, "RRTConnect", i) for i, r in enumerate(runs.itertuples())
    ]


def test_local_cluster_records_every_run_like_a_direct_run(tmp_path, db_runs, h):
    cfg = load_config(**h.SMALL, **FIRST_SOLUTION, workers=2, out=str(tmp_path / "lc"))
    res = run_sweep(cfg, show_progress=False)
    assert not res.failed_shards and res.runs_done == 4 and len(res.shards) == 2
    runs = db_runs(res.db)
    assert len(runs) == 4 and runs["solved"].all()
    rows, paths = _direct_rows(cfg)
    _assert_same_runs(runs, rows, _stored_paths(res.out, runs), paths)
    config = h.config_of(res.out)
    assert config["engine"]["engine"] == "local" and config["engine"]["workers"] == 2
    for b in config["blocks"]:
        prov = b["provenance"]
        assert prov["worker"].startswith("tcp://127.0.0.1:") and prov["cores"] >= 1
        assert prov["host"] == socket.gethostname() and prov["cpu_model"]
        assert prov["start"] <= prov["end"]
    assert len({b["ompl_seed"] for b in config["blocks"]}) == 2
    assert config["hosts"] == [socket.gethostname()] and len(config["cpu_models"]) == 1
    md = res.write_report().read_text()
    assert "1 host" in md and "1 CPU model" in md


def test_real_cluster_by_scheduler_file(tmp_path, dask_cluster, bench, db_runs, h):
    cluster = dask_cluster(2)
    out = tmp_path / "rc"
    proc = bench(
        "--seeds", 0, "--cylinders", 60, "--planners", "RRTConnect", "--runs", 4,
        "--runs-per-shard", 2, "--time", 2.0, "--scheduler-file", cluster.file,
        "--out", out, "--no-report", cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no noise from distributed
    config = h.config_of(out)
    assert config["engine"] == {
        "engine": "scheduler_file",
        "file": str(cluster.file),
        "address": json.loads(cluster.file.read_text())["address"],
    }
    assert {b["provenance"]["worker"] for b in config["blocks"]} <= set(cluster.addresses)
    # the same seeds give the same runs on another engine
    runs = db_runs(out / "benchmark.db")
    cfg = load_config(**h.SMALL, **FIRST_SOLUTION, out=str(tmp_path / "unused"))
    rows, paths = _direct_rows(cfg)
    _assert_same_runs(runs, rows, _stored_paths(out, runs), paths)


def test_sigkill_of_a_dask_worker_mid_sweep_loses_no_run(tmp_path, dask_cluster, db_runs, h):
    cluster = dask_cluster(2)
    out = tmp_path / "k"
    # each block is one process start (about a second), so both workers are busy
    cmd = h.bench_cmd(
        "--seeds", 0, "--cylinders", 60, "--planners", "RRTConnect,RRTstar", "--runs", 4,
        "--runs-per-shard", 1, "--time", 0.2, "--scheduler-file", cluster.file,
        "--out", out, "--no-report",
    )  # fmt: skip
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    shards = out / "logs" / "shards"
    h.wait_for(lambda: shards.is_dir() and any(shards.glob("*.log")), "a first block")
    victim, survivor = cluster.addresses
    with Client(scheduler_file=str(cluster.file), timeout=30) as c:
        h.wait_for(lambda: c.processing().get(victim), "a block running on the victim")
        cluster.kill_worker(0)  # the Dask worker, its nanny and the block's process
    stdout, stderr = proc.communicate(timeout=h.PROCESS_WAIT_S)
    assert proc.returncode == 0, stderr.decode()
    assert stderr == b""  # the scheduler reran the lost block: nothing to tell the user
    runs = db_runs(out / "benchmark.db")
    assert runs.groupby("planner").size().to_dict() == {
        "geometric_RRTConnect": 4,
        "geometric_RRTstar": 4,
    }
    config = h.config_of(out)
    assert all(b["status"] == "complete" for b in config["blocks"])
    assert config["database"]["runs"] == 8
    ran_on = [b["provenance"]["worker"] for b in config["blocks"]]
    assert survivor in ran_on and set(ran_on) <= {victim, survivor}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("engine", ["address", "file"])
def test_unreachable_scheduler_exits_2_and_writes_nothing(tmp_path, bench, engine):
    if engine == "address":
        where = ["--scheduler", f"tcp://127.0.0.1:{_free_port()}"]
    else:
        f = tmp_path / "sched.json"
        f.write_text(json.dumps({"address": f"tcp://127.0.0.1:{_free_port()}"}))
        where = ["--scheduler-file", f]
    out = tmp_path / "o"
    proc = bench("--planners", "RRTConnect", "--runs", 1, *where, "--out", out, cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "not reachable" in lines[0] and "Traceback" not in proc.stderr
    assert not out.exists()


def test_missing_scheduler_file_exits_2(tmp_path, bench):
    proc = bench("--planners", "RRTConnect", "--scheduler-file", tmp_path / "none.json",
                 "--out", tmp_path / "o", cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 2 and "none.json" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not (tmp_path / "o").exists()


SLURM = {
    "cores": 8,
    "memory": "16GB",
    "walltime": "02:00:00",
    "partition": "compute",
    "account": "proj42",
    "jobs": 4,
    "job_extra_directives": ["--exclusive", "--constraint=avx2"],
    "job_script_prologue": ["source /opt/uavbench/bin/activate"],
}


def test_slurm_job_script_from_the_cluster_table(tmp_path):
    p = tmp_path / "b.toml"
    lines = [f"{k} = {json.dumps(v)}" for k, v in SLURM.items()]
    p.write_text('planners = ["RRTConnect"]\n[cluster]\n' + "\n".join(lines) + "\n")
    cfg = load_config(p)
    assert cfg.engine == "cluster" and cfg.cluster == SLURM
    cluster = make_slurm_cluster(cfg.cluster, scheduler_options={"host": "127.0.0.1"})
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    directives = [ln for ln in script.splitlines() if ln.startswith("#SBATCH")]
    for want in (
        "#SBATCH -p compute",
        "#SBATCH -A proj42",
        "#SBATCH --cpus-per-task=8",
        "#SBATCH -t 02:00:00",
        "#SBATCH --exclusive",
        "#SBATCH --constraint=avx2",
    ):
        assert want in directives, (want, directives)
    assert any(d.startswith("#SBATCH --mem=") for d in directives)
    body = script.split("\n#SBATCH --constraint=avx2\n", 1)[1]
    assert body.startswith("source /opt/uavbench/bin/activate\n")
    worker = next(ln for ln in script.splitlines() if "distributed.cli.dask_worker" in ln)
    # one single-threaded Dask worker per core, talking to this process's scheduler
    assert "--nthreads 1" in worker and "--nworkers 8" in worker
    assert "tcp://127.0.0.1:" in worker


@pytest.mark.parametrize(
    "table, field",
    [
        ({"memory": "4GB"}, "cluster.cores"),
        ({"cores": 4}, "cluster.memory"),
        ({"cores": 0, "memory": "4GB"}, "cluster.cores"),
        ({"cores": 4, "memory": "lots"}, "cluster.memory"),
        ({"cores": 4, "memory": "4GB", "walltime": "2h"}, "cluster.walltime"),
        ({"cores": 4, "memory": "4GB", "processes": 5}, "cluster.processes"),
        ({"cores": 4, "memory": "4GB", "queue": "a", "partition": "b"}, "cluster.partition"),
        ({"cores": 4, "memory": "4GB", "nodes": 3}, "cluster.nodes"),
        ({"cores": 4, "memory": "4GB", "job_extra_directives": "--x"}, "cluster.job_extra"),
    ],
)
def test_bad_cluster_tables_name_the_key(table, field):
    with pytest.raises(ConfigError, match=field):
        load_config(cluster=table)


def test_engine_keys_exclude_each_other_and_the_command_line_wins(tmp_path):
    p = tmp_path / "b.toml"
    p.write_text('scheduler = "10.1.2.3:8786"\nruns_per_shard = 4\n')
    cfg = load_config(p)
    assert cfg.engine == "scheduler" and cfg.scheduler == "tcp://10.1.2.3:8786"
    assert cfg.runs_per_shard == 4
    assert load_config(p, workers=3).engine == "local"  # --workers runs it here
    assert load_config(p, scheduler_file="s.json").engine == "scheduler_file"
    with pytest.raises(ConfigError, match="scheduler_file: give only one"):
        load_config(scheduler="h:1", scheduler_file="s.json")
    for bad in ("h", "h:0", "h:70000", "http://h:1"):
        with pytest.raises(ConfigError, match="scheduler: expected"):
            load_config(scheduler=bad)
    # config.json round trip keeps the engine; a relative ``out`` is read
    # against the file's own folder, so the run folder stays relocatable
    j = tmp_path / "config.json"
    j.write_text(json.dumps({"bench": cfg.to_json()}))
    back = load_config(j)
    assert back.out == str(tmp_path / cfg.out)
    assert dataclasses.replace(back, out=cfg.out) == cfg


def test_workers_with_other_versions_are_named():
    from uavbench.benchmark.engines import version_mismatches

    mine = {"uavbench": "0.1.0", "ompl": "2.0.1", "numpy": "2.0"}
    versions = {
        "client": {"packages": mine},
        "workers": {
            "tcp://a:1": {"packages": {**mine, "numpy": "1.0"}},  # only ours matter
            "tcp://b:2": {"packages": {**mine, "uavbench": None}},
            "tcp://c:3": {"packages": {**mine, "ompl": "1.7.0"}},
        },
    }
    assert version_mismatches(versions) == [
        "tcp://b:2 has uavbench not installed",
        "tcp://c:3 has ompl 1.7.0",
    ]
