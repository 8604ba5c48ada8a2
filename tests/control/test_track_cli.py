"""``uavbench track``: outputs, exit codes, and nothing written on bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from uavbench.cli import main

#: the default world's trajectory as the main job writes it (committed with the example report)
DEFAULT_TRAJECTORY = Path(__file__).parents[2] / "reports" / "example" / "trajectory" / "traj.json"
#: largest position error allowed from pulse end + T to the end of the default track: the
#: undisturbed flight's own level is ~2e-7 m, so this says the pulse left nothing behind
RECOVERED_BOUND_M = 1e-5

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
    assert metrics["disturbance_label"] == "pulse 10-11 s"
    assert metrics["disturbance_params"]["duration_s"] == 1.0
    assert metrics["max_position_error_during_disturbance_m"] > 0


@pytest.mark.parametrize("disturbance", [True, False])
def test_default_track_of_the_default_trajectory_completes(tmp_path, capsys, disturbance):
    out = tmp_path / "run"
    argv = ["track", "--trajectory", str(DEFAULT_TRAJECTORY), "--out", str(out)]
    rc = main(argv if disturbance else [*argv, "--no-disturbance"])
    printed = capsys.readouterr().out
    metrics = json.loads((out / "metrics.json").read_text())
    assert rc == 0, metrics["reason"]
    assert metrics["status"] == "completed" and metrics["reason"] == ""
    assert metrics["controller"] == "prescribed" and metrics["disturbance"] is disturbance
    assert metrics["limits_name"] == "none" and metrics["limits"]["max_thrust_n"] is None
    assert metrics["controller_params"]["feedforward"] == "model"
    d_end = metrics["windows_s"]["during_disturbance"][1]
    assert metrics["windows_s"]["after_recovery"][0] == pytest.approx(d_end + 5.0)
    assert metrics["max_position_error_after_recovery_m"] < RECOVERED_BOUND_M
    if disturbance:  # the pulse did act
        assert metrics["max_position_error_during_disturbance_m"] > 100 * RECOVERED_BOUND_M
    assert "from pulse end + T" in printed


def test_track_options_reach_the_metrics(traj_file, tmp_path):
    out = tmp_path / "run"
    rc = main(
        ["track", "--trajectory", str(traj_file), "--out", str(out), "--duration", "12",
         "--rate", "500", "--limits", "realistic", "--feedforward", "measured",
         "--disturbance-duration", "persistent"]
    )  # fmt: skip
    metrics = json.loads((out / "metrics.json").read_text())
    assert rc == (0 if metrics["status"] == "completed" else 1)
    assert metrics["limits_name"] == "realistic"
    assert metrics["limits"]["thrust_to_weight"] == pytest.approx(2.0)
    assert metrics["controller_params"]["feedforward"] == "measured"
    assert "stress test" in metrics["disturbance_label"]
    assert metrics["windows_s"]["after_recovery"] is None
    if metrics["status"] == "saturated":
        assert metrics["saturation"] and metrics["reason"]


def test_infeasible_trajectory_is_written_with_exit_1(quintic_traj, tmp_path):
    # a 10 m drop in 1 s needs 58 m/s² downwards: more than free fall
    traj = tmp_path / "drop.json"
    traj.write_text(json.dumps(quintic_traj([[0, 0, 10, 0], [0, 0, 0, 0]], [1.0])))
    out = tmp_path / "run"
    rc = main(["track", "--trajectory", str(traj), "--out", str(out), "--no-disturbance"])
    assert rc == 1
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] in ("saturated", "diverged")
    # the reason names what happened: a bound and when, or a limit and how many steps
    if metrics["status"] == "diverged":
        assert metrics["divergence"]["bound"] and metrics["divergence"]["t_s"] > 0
    else:
        assert all(v["steps"] > 0 for v in metrics["saturation"].values())
    assert metrics["reason"] and metrics["reason"] == metrics["message"]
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
        ["--trajectory", t, "--disturbance-duration", "0"],
        ["--trajectory", t, "--disturbance-duration", "soon"],
        ["--trajectory", t, "--limits", "tight"],
        ["--trajectory", t, "--feedforward", "guess"],
        ["--trajectory", t, "--controller", "baseline", "--feedforward", "model"],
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
