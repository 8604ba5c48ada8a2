"""The sweep engine's guarantees: one writer, nothing lost, nothing damaged, clean stops."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from uavbench.benchmark import blocks
from uavbench.benchmark.blocks import LogError, merge_experiment, parse_log, plan_blocks
from uavbench.benchmark.config import load_config
from uavbench.benchmark.lock import OutputLocked, output_lock
from uavbench.benchmark.runner import plan_sweep, run_sweep, validate_sweep


def test_blocks_partition_the_runs_and_seeds_ignore_the_engine():
    assert plan_blocks(25, 10) == [(0, 10), (10, 10), (20, 5)]
    assert plan_blocks(3, 10) == [(0, 3)]
    kw = dict(seeds=[0], cylinders=20, planners=["RRTConnect", "RRTstar"], runs=5)
    here = load_config(**kw, runs_per_shard=2, workers=3)
    local = plan_sweep(here, validate_sweep(here))
    remote = load_config(**kw, runs_per_shard=2, scheduler="tcp://127.0.0.1:8786")
    assert [s["spec_hash"] for s in local] == [
        s["spec_hash"] for s in plan_sweep(remote, validate_sweep(remote))
    ]
    assert [(s["planner"], s["first_run"], s["runs"]) for s in local] == [
        ("RRTConnect", 0, 2), ("RRTConnect", 2, 2), ("RRTConnect", 4, 1),
        ("RRTstar", 0, 2), ("RRTstar", 2, 2), ("RRTstar", 4, 1),
    ]  # fmt: skip
    assert len({s["ompl_seed"] for s in local}) == 6
    assert all(s["timeout_s"] == blocks.block_timeout(s["runs"], 1.0) for s in local)
    assert blocks.block_timeout(4, 1.0) == blocks.BLOCK_START_S + 4 * blocks.run_timeout(1.0)


@pytest.fixture(scope="module")
def small_sweep(tmp_path_factory):
    """RRTConnect and RRTstar, 4 runs each in blocks of 2, on one small world."""
    out = tmp_path_factory.mktemp("small") / "out"
    kw = dict(
        seeds=[0],
        cylinders=40,
        planners=["RRTConnect", "RRTstar"],
        runs=4,
        runs_per_shard=2,
        time=0.1,
        workers=2,
        out=str(out),
    )
    return run_sweep(load_config(**kw), show_progress=False), kw


def _block_logs(out: Path) -> list[Path]:
    return sorted((out / "logs" / "shards").glob("*.log"))


def test_every_truncation_of_a_block_log_is_detected(small_sweep):
    res, _ = small_sweep
    text = _block_logs(res.out)[0].read_text()
    assert parse_log(text).text() == text  # a faithful reader
    lines = text.split("\n")
    for n in range(1, len(lines) - 1):  # cut at every line boundary
        with pytest.raises(LogError):
            parse_log("\n".join(lines[:n]) + "\n")
    with pytest.raises(LogError, match="newline"):
        parse_log(text[: len(text) // 2])
    row = next(i for i, ln in enumerate(lines) if ln.endswith("; ") and ln.count("; ") > 5)
    broken = lines[:row] + [lines[row].rsplit("; ", 3)[0] + "; "] + lines[row + 1 :]
    with pytest.raises(LogError, match="values, expected"):
        parse_log("\n".join(broken))


def test_merged_runs_keep_a_fixed_order(small_sweep, db_runs):
    res, kw = small_sweep
    runs = db_runs(res.db)
    assert runs["planner"].tolist() == ["geometric_RRTConnect"] * 4 + ["geometric_RRTstar"] * 4
    # the experiment log is the blocks in spec order: merging them again gives it back
    logs = {p.stem: parse_log(p.read_text()) for p in _block_logs(res.out)}
    specs = plan_sweep(load_config(**kw), validate_sweep(load_config(**kw)))
    groups = [[logs[s["name"]] for s in specs if s["planner"] == p] for p in kw["planners"]]
    again = res.out / "again.log"
    merge_experiment(groups, again)
    merged = (res.out / "logs" / "dense40_s0.log").read_text()
    assert again.read_text() == merged
    again.unlink()
    section = parse_log(merged).planners[0]
    lengths = [r[section.run_props.index("solution length REAL")] for r in section.runs]
    block_lengths = []
    for s in specs[:2]:
        sec = logs[s["name"]].planners[0]
        block_lengths += [r[sec.run_props.index("solution length REAL")] for r in sec.runs]
    assert lengths == block_lengths
    assert "4 runs per planner" in merged


def test_damaged_block_is_reported_and_rerun_alone(tmp_path, db_runs):
    kw = dict(seeds=[0], cylinders=40, planners=["RRTConnect"], runs=4, runs_per_shard=2,
              time=0.1, workers=1, out=str(tmp_path / "d"))  # fmt: skip
    first = run_sweep(load_config(**kw), show_progress=False)
    b0, b1 = _block_logs(first.out)
    kept = b0.stat().st_mtime_ns
    text = b1.read_text()
    b1.write_text(text[: len(text) * 2 // 3])  # a disk that filled up, a killed copy
    for stray in (first.out / "benchmark.db.tmp", b1.with_name("x.log.tmp")):
        stray.write_text("half-written")
    notes = []
    again = run_sweep(load_config(**kw), show_progress=False, notify=notes.append)
    assert len(notes) == 1 and "b1" in notes[0] and "damaged" in notes[0]
    assert again.runs_done == 2 and not again.failed_shards
    assert [s.reused for s in again.shards] == [True, False]
    assert b0.stat().st_mtime_ns == kept and b1.read_text() != text[: len(text) * 2 // 3]
    assert len(db_runs(again.db)) == 4
    assert not list(first.out.rglob("*.tmp"))


def test_config_json_always_describes_the_database(tmp_path, plugin_env, db_runs, h):
    """A re-sweep at other settings never leaves config.json and the database disagreeing."""
    out = tmp_path / "c"
    kw = dict(seeds=[0], cylinders=40, runs=2, runs_per_shard=1, workers=2, out=str(out))
    run_sweep(load_config(planners=["RRTConnect"], time=0.1, **kw), show_progress=False)
    # other settings into the same folder; one planner's process dies on every try
    res = run_sweep(
        load_config(planners=["RRTConnect", "harness_plugins:KillsItsWorker"], time=0.2, **kw),
        show_progress=False,
    )
    assert not any(s.reused for s in res.shards)  # the old blocks are stale
    killed = [s for s in res.shards if not s.ok]
    assert len(killed) == 2 and all(s.signal == signal.SIGKILL for s in killed)
    assert all(s.status == "crashed" and s.attempts == 2 for s in killed)
    config = h.config_of(out)
    runs = db_runs(out / "benchmark.db")
    assert config["bench"]["time"] == 0.2 and set(runs["timelimit"]) == {0.2}
    assert config["database"]["runs"] == len(runs) == 2
    assert config["database"]["complete"] is False
    in_db = [b for b in config["blocks"] if b["in_database"]]
    assert {b["planner"] for b in in_db} == {"RRTConnect"}
    failed = [b for b in config["blocks"] if not b["in_database"]]
    assert all(b["signal"] == 9 and b["status"] == "crashed" for b in failed)


def test_a_hung_block_times_out_and_is_retried_once(tmp_path, plugin_env, monkeypatch):
    monkeypatch.setattr(blocks, "RUN_MARGIN_S", 1.0)  # the limits travel in the spec
    notes = []
    res = run_sweep(
        load_config(seeds=[0], cylinders=20, planners=["cluster_plugins:SleepsThroughItsLimit"],
                    runs=1, time=0.1, workers=1, out=str(tmp_path / "t")),
        show_progress=False,
        notify=notes.append,
    )  # fmt: skip
    (shard,) = res.shards
    assert shard.status == "timeout" and shard.attempts == 2 and not shard.ok
    assert "a run exceeded 1.15 s" in shard.message  # 1.5 x 0.1 s + 1 s after it started
    assert len(notes) == 1 and "once more" in notes[0]
    assert res.db is None and not (tmp_path / "t" / "benchmark.db").exists()


def test_a_block_that_keeps_killing_its_dask_worker_is_recorded(tmp_path, plugin_env, db_runs,
                                                               monkeypatch):  # fmt: skip
    from uavbench.benchmark import engines

    monkeypatch.setattr(engines, "ALLOWED_FAILURES", 1)  # Dask gives up after 2 deaths
    res = run_sweep(
        load_config(seeds=[0], cylinders=20, planners=["cluster_plugins:KillsItsDaskWorker",
                    "RRTConnect"], runs=1, time=0.1, workers=1, out=str(tmp_path / "kw")),
        show_progress=False,
    )  # fmt: skip
    lost, ok = res.shards
    assert lost.status == "worker-lost" and not lost.ok and "Dask worker died" in lost.message
    assert ok.ok and ok.status == "complete"  # the sweep went on, on the restarted worker
    assert db_runs(res.db)["planner"].tolist() == ["geometric_RRTConnect"]


# ---------------------------------------------------------------------------- the lock


#: holds a folder's lock in another process
HOLD = Path(__file__).parents[1] / "scripts" / "hold_lock.py"


def _hold(folder: Path, seconds: float) -> subprocess.Popen:
    p = subprocess.Popen(
        [sys.executable, str(HOLD), str(folder), str(seconds)], stdout=subprocess.PIPE, text=True
    )
    assert p.stdout.readline().strip() == "held"
    return p


def test_a_second_writer_exits_2_naming_the_holder(tmp_path, bench):
    out = tmp_path / "o"
    holder = _hold(out, 60)
    try:
        with pytest.raises(OutputLocked, match=f"pid {holder.pid}"):
            with output_lock(out):
                pass
        proc = bench("--planners", "RRTConnect", "--runs", 1, "--out", out, cwd=tmp_path)
        assert proc.returncode == 2
        (line,) = proc.stderr.strip().splitlines()
        assert f"pid {holder.pid}" in line and "holder-of-the-folder" in line and "--wait" in line
        assert sorted(p.name for p in out.iterdir()) == [".lock"]  # nothing written
        run = subprocess.run(  # the main job takes the same lock on its folder
            [sys.executable, "-m", "uavbench", "run", "--out", str(out)],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert run.returncode == 2, run.stderr
        (line,) = run.stderr.strip().splitlines()
        assert line.startswith("uavbench run: error:") and f"pid {holder.pid}" in line
        assert sorted(p.name for p in out.iterdir()) == [".lock"]
    finally:
        holder.kill()
        holder.wait()
    with output_lock(out):  # the kernel released a killed holder's lock
        pass


def test_wait_blocks_until_the_holder_is_done(tmp_path, db_runs, h):
    out = tmp_path / "w"
    holder = _hold(out, 600)
    args = ["--seeds", 0, "--cylinders", 40, "--planners", "RRTConnect,RRTstar", "--runs", 2,
            "--time", 0.1, "--workers", 2, "--no-report", "--out", out, "--wait"]  # fmt: skip
    waiter = subprocess.Popen(
        h.bench_cmd(*args), cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        line = waiter.stderr.readline()
        assert line.startswith("uavbench bench: waiting for") and f"pid {holder.pid}" in line
        time.sleep(0.5)
        assert waiter.poll() is None and not (out / "benchmark.db").exists()
    finally:
        holder.kill()
        holder.wait()
    stdout, stderr = waiter.communicate(timeout=h.PROCESS_WAIT_S)
    assert waiter.returncode == 0 and stderr == "", stderr
    assert db_runs(out / "benchmark.db").groupby("planner").size().to_dict() == {
        "geometric_RRTConnect": 2,
        "geometric_RRTstar": 2,
    }


# ---------------------------------------------------------------------------- signals


def _descendants(pid: int) -> list[psutil.Process]:
    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_to_the_main_process_stops_everything_and_resume_reruns_the_rest(
    tmp_path, sig, db_runs, h
):
    out = tmp_path / "s"
    args = ["--seeds", 0, "--cylinders", 40, "--planners", "RRTstar", "--runs", 4,
            "--runs-per-shard", 1, "--time", 0.3, "--workers", 2, "--out", out]  # fmt: skip
    proc = subprocess.Popen(
        h.bench_cmd(*args, "--no-report"),
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    shards = out / "logs" / "shards"
    h.wait_for(lambda: shards.is_dir() and any(shards.glob("*.log")), "a first block")
    children = _descendants(proc.pid)
    assert len(children) >= 2  # the local cluster's processes
    proc.send_signal(sig)  # the main process alone, not its group
    _, stderr = proc.communicate(timeout=h.PROCESS_WAIT_S)
    assert proc.returncode == 130
    assert stderr.strip().splitlines() == ["uavbench bench: interrupted"]
    gone, alive = psutil.wait_procs(children, timeout=20)
    assert not alive, [p.cmdline() for p in alive]
    # what was kept is consistent: config.json describes the database exactly
    config = h.config_of(out)
    kept = [b for b in config["blocks"] if b["in_database"]]
    assert config["database"]["interrupted"] is True
    assert 1 <= len(kept) < 4 and config["database"]["runs"] == len(kept)
    assert len(db_runs(out / "benchmark.db")) == len(kept)
    assert not list(out.rglob("*.tmp"))
    if sig != signal.SIGINT:
        return
    stamps = {b["log"]: (out / b["log"]).stat().st_mtime_ns for b in kept}
    t0 = time.time()
    res = run_sweep(load_config(**{
        "seeds": [0], "cylinders": 40, "planners": ["RRTstar"], "runs": 4, "runs_per_shard": 1,
        "time": 0.3, "workers": 2, "out": str(out),
    }), show_progress=False)  # fmt: skip
    assert res.runs_done == 4 - len(kept) and not res.failed_shards
    assert {str(s.log.relative_to(out)) for s in res.shards if s.reused} == set(stamps)
    assert all((out / k).stat().st_mtime_ns == v for k, v in stamps.items())
    assert all(s.provenance["start"] >= time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(t0))
               for s in res.shards if not s.reused)  # fmt: skip
    assert len(db_runs(res.db)) == 4
    assert json.loads((out / "config.json").read_text())["database"]["complete"] is True


# ---------------------------------------------------------------------------- progress


class _Bar:
    def __init__(self):
        self.n = 0

    def update(self, k):
        self.n += k


def test_progress_counts_runs_once_across_retries_and_late_events():
    from uavbench.benchmark.runner import _Progress

    bar = _Bar()
    p = _Progress(bar)
    for j in (1, 2, 2, 1):  # duplicates and reordering never count twice
        p.event((0.0, ["a", 1, j]))
    assert bar.n == 2
    p.retry("a", 2)  # its process died: the retry starts from zero
    assert bar.n == 0
    p.event((0.0, ["a", 1, 3]))  # a late event of the abandoned attempt
    p.event((0.0, ["a", 2, 1]))
    assert bar.n == 1
    p.done("a", 5)
    p.event((0.0, ["a", 2, 4]))  # after the result: ignored
    p.event((0.0, ["b", 1, 2]))
    assert bar.n == 7
    p.failed("b")
    assert bar.n == 5


def test_workers_report_every_run_as_a_dask_event(tmp_path):
    from distributed import as_completed

    from uavbench.benchmark.engines import open_engine, run_block

    cfg = load_config(seeds=[0], cylinders=20, planners=["RRTConnect"], runs=3, time=0.1,
                      workers=1, out=str(tmp_path / "e"))  # fmt: skip
    (spec,) = plan_sweep(cfg, validate_sweep(cfg))
    with open_engine(cfg) as engine:
        seen = []
        engine.client.subscribe_topic("t", seen.append)
        fut = engine.client.submit(run_block, spec, 1, "t", "stop-t", pure=False)
        (done,) = as_completed([fut])
        assert done.result()["status"] == "ok"
        events = [list(e[1]) for e in engine.client.get_events("t")]
    assert events == [[spec["name"], 1, j] for j in (1, 2, 3)]
    assert len(seen) <= 3  # the subscription saw at most these (delivery is asynchronous)
