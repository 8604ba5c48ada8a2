"""``uavbench track``: outputs, exit codes, and nothing written on bad input."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from uavbench.cli import main

CSV_COLUMNS = [
    "t", "x", "y", "z", "phi", "theta", "psi", "x_d", "y_d", "z_d",
    "phi_d", "theta_d", "psi_d", "F", "tau_x", "tau_y", "tau_z",
]  # fmt: skip
METRIC_KEYS = [
    "status", "rmse_position_m", "max_position_error_m", "max_position_error_after_T_m",
    "rmse_attitude_rad", "max_thrust_n", "disturbance", "controller",
]  # fmt: skip


@pytest.mark.parametrize("controller", ["prescribed", "baseline"])
def test_track_writes_csv_metrics_and_figure(traj_file, tmp_path, capsys, controller):
    out = tmp_path / "run"
    rc = main(
        ["track", "--trajectory", str(traj_file), "--out", str(out), "--controller", controller,
         "--no-disturbance", "--duration", "6", "--rate", "500"]
    )  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    df = pd.read_csv(out / "track.csv")
    assert all(c in df.columns for c in CSV_COLUMNS)
    assert len(df) == 3001 and df["t"].iloc[-1] == pytest.approx(6.0)
    metrics = json.loads((out / "metrics.json").read_text())
    assert all(k in metrics for k in METRIC_KEYS)
    assert metrics["status"] == "completed" and metrics["controller"] == controller
    assert metrics["disturbance"] is False
    assert metrics["max_position_error_after_T_m"] is not None
    assert (out / "tracking.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert controller in capsys.readouterr().out


def test_track_with_disturbance_reports_it(traj_file, tmp_path):
    out = tmp_path / "run"
    rc = main(["track", "--trajectory", str(traj_file), "--out", str(out), "--duration", "11"])
    assert rc == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["disturbance"] is True
    assert metrics["max_position_error_during_disturbance_m"] > 0


def test_infeasible_trajectory_is_written_with_exit_1(quintic_traj, tmp_path):
    # a 10 m drop in 1 s needs 58 m/s² downwards: more than free fall
    traj = tmp_path / "drop.json"
    traj.write_text(json.dumps(quintic_traj([[0, 0, 10, 0], [0, 0, 0, 0]], [1.0])))
    out = tmp_path / "run"
    rc = main(["track", "--trajectory", str(traj), "--out", str(out), "--no-disturbance"])
    assert rc == 1
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] in ("saturated", "diverged")
    assert (out / "track.csv").exists()


def _bad_inputs(tmp_path, traj_file):
    bad_json = tmp_path / "bad.json"
    bad_json.write_text("{not json")
    no_key = tmp_path / "nokey.json"
    no_key.write_text(json.dumps({"segment_times_s": [1.0]}))
    a_file = tmp_path / "file"
    a_file.write_text("")
    t = str(traj_file)
    return [
        ["--trajectory", str(tmp_path / "missing.json")],
        ["--trajectory", str(bad_json)],
        ["--trajectory", str(no_key)],
        ["--trajectory", t, "--rate", "10"],
        ["--trajectory", t, "--duration", "-1"],
        ["--trajectory", t, "--controller", "pid"],
        ["--trajectory", t, "--out", str(a_file)],
    ]


def test_bad_input_exits_2_and_writes_nothing(traj_file, tmp_path, capsys):
    for args in _bad_inputs(tmp_path, traj_file):
        out = tmp_path / "never"
        argv = ["track", *args] if "--out" in args else ["track", *args, "--out", str(out)]
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse rejects bad types and choices itself
            rc = exc.code
        assert rc == 2, args
        assert not out.exists(), args
        err = capsys.readouterr().err.strip()
        assert err and len(err.splitlines()) == 1, (args, err)
