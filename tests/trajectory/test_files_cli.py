"""traj.json / traj.csv formats, load_trajectory, the reference contract, the CLI."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from uavbench.cli import main
from uavbench.trajectory.files import csv_header, load_trajectory, trajectory_coefficients
from uavbench.trajectory.generate import solve_trajectory
from uavbench.trajectory.timing import allocate_times

REQUIRED = (
    "order",
    "segment_times_s",
    "coefficients",
    "control_points",
    "status",
    "min_clearance_m",
    "max_speed_mps",
    "max_acceleration_mps2",
    "max_jerk_mps3",
    "max_snap_mps4",
    "max_thrust_n",
    "max_tilt_rad",
    "solver",
    "solve_time_s",
)


@pytest.fixture
def traj(corner):
    _, _, _, cps, _ = corner
    t, _, _ = solve_trajectory(cps, allocate_times(cps).segment_times_s)
    return t


def test_coefficients_are_ascending_local_time_and_round_trip(traj):
    coeffs = trajectory_coefficients(traj)
    T = traj.segment_times
    cp = traj.control_points
    for i, Ti in enumerate(T):
        for d, ax in enumerate(("x", "y", "z", "yaw")):
            c = np.array(coeffs[ax][i])
            assert c[0] == pytest.approx(cp[i, d], abs=1e-9)  # value at tau = 0
            end = np.polynomial.polynomial.polyval(Ti, c)  # ascending powers of tau
            assert end == pytest.approx(cp[i + 1, d], abs=1e-7)
    data = json.loads(
        json.dumps(
            {
                "order": 7,
                "segment_times_s": T.tolist(),
                "coefficients": coeffs,
                "control_points": cp.tolist(),
            }
        )
    )
    back = load_trajectory(data)
    ts = np.linspace(-1, traj.duration + 1, 777)
    for a, b in zip(back.sample(ts, 4), traj.sample(ts, 4), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-9)


def test_reference_contract(traj):
    pos, yaw = traj.evaluate(0.5 * traj.duration)
    assert pos.shape == (5, 3) and yaw.shape == (5,)
    p_end, _ = traj.evaluate(traj.duration + 10.0)  # clamped
    np.testing.assert_allclose(p_end[0], traj.control_points[-1, :3], atol=1e-9)
    np.testing.assert_allclose(p_end[1:4], 0.0, atol=1e-9)
    p2, y2 = traj.evaluate(1.0, order=2)
    assert p2.shape == (3, 3) and y2.shape == (3,)


def test_load_refuses_a_file_without_trajectory():
    with pytest.raises(ValueError, match="no trajectory"):
        load_trajectory(
            {"order": 7, "segment_times_s": [], "coefficients": {}, "status": "solver-failure"}
        )
    with pytest.raises(ValueError, match="shape"):
        load_trajectory(
            {
                "order": 7,
                "segment_times_s": [1.0],
                "coefficients": {a: [[0.0] * 5] for a in ("x", "y", "z", "yaw")},
            }
        )


@pytest.fixture
def planned(planned_dense250):
    return planned_dense250[0]


def test_cli_writes_json_csv_and_plot(planned, tmp_path):
    out, samples, plot = tmp_path / "t.json", tmp_path / "t.csv", tmp_path / "t.png"
    code = main(
        [
            "trajectory",
            "--path",
            str(planned / "path.json"),
            "--world",
            str(planned / "world.json"),
            "--out",
            str(out),
            "--samples",
            str(samples),
            "--plot",
            str(plot),
            "--timing",
            "trapezoid",
            "--lambda-snap",
            "1",
            "--lambda-jerk",
            "2",
            "--speed",
            "2",
        ]
    )
    data = json.loads(out.read_text())
    for key in REQUIRED:
        assert key in data, key
    assert code == (0 if data["status"] == "feasible" else 1)
    assert data["lambda_jerk"] == 2.0 and data["timing"] == "trapezoid"
    assert data["min_clearance_m"] >= data["min_clearance_lower_bound_m"]
    traj = load_trajectory(out)
    assert traj.duration == pytest.approx(sum(data["segment_times_s"]))
    with samples.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == csv_header(4)
    assert float(rows[-1][0]) == pytest.approx(traj.duration)
    p, y = traj.evaluate(float(rows[10][0]))
    np.testing.assert_allclose([float(v) for v in rows[10][1:5]], [*p[0], y[0]], rtol=1e-12)
    assert plot.stat().st_size > 10_000


def test_cli_bad_input_writes_nothing(planned, tmp_path, capsys):
    out = tmp_path / "t.json"
    base = ["trajectory", "--world", str(planned / "world.json"), "--out", str(out)]
    assert main([*base, "--path", str(tmp_path / "missing.json")]) == 2
    other = tmp_path / "other.json"
    other.write_text(
        json.dumps({"waypoints": [[10, 10, 5], [20, 20, 5]], "world_name": "dense250_s99"})
    )
    assert main([*base, "--path", str(other)]) == 2
    assert "planned on world" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"waypoints": [[10, 10, 5]]}))
    assert main([*base, "--path", str(bad)]) == 2
    outside = tmp_path / "outside.json"
    outside.write_text(json.dumps({"waypoints": [[10, 10, 5], [200, 20, 5]]}))
    assert main([*base, "--path", str(outside)]) == 2
    assert main([*base, "--path", str(planned / "path.json"), "--order", "2"]) == 2
    assert (
        main(
            [
                *base,
                "--path",
                str(planned / "path.json"),
                "--constraints",
                "corridor",
                "--solver",
                "kkt",
            ]
        )
        == 2
    )
    with pytest.raises(SystemExit) as exc:
        main([*base, "--path", str(planned / "path.json"), "--lambda-snap", "-1"])
    assert exc.value.code == 2
    assert not out.exists()


def test_cli_infeasible_result_is_written_with_exit_1(tmp_path):
    from uavbench.benchmark.world import Cylinder, CylinderWorld, save_world

    world = CylinderWorld(
        low=(-5.0, -5.0, 0.0),
        high=(30.0, 30.0, 10.0),
        cylinders=(Cylinder(18.2, 1.8, 1.0, 0.0, 10.0),),
        start=(0.0, 0.0, 5.0),
        goal=(20.0, 20.0, 5.0),
        name="corner",
    )
    save_world(world, tmp_path / "w.json")
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"waypoints": [[0, 0, 5], [20, 0, 5], [20, 20, 5]]}))
    out = tmp_path / "t.json"
    code = main(
        [
            "trajectory",
            "--path",
            str(path),
            "--world",
            str(tmp_path / "w.json"),
            "--out",
            str(out),
            "--speed",
            "9",
        ]
    )  # 9 m/s average: too fast for 10 m/s
    data = json.loads(out.read_text())
    assert data["status"] == "infeasible-dynamics"
    assert code == 1
    assert data["violations"]


def test_cli_records_the_boundary_order_and_the_ends_are_at_rest(planned, tmp_path):
    base = ["trajectory", "--path", str(planned / "path.json")]
    base += ["--world", str(planned / "world.json")]
    out = tmp_path / "auto.json"
    main([*base, "--out", str(out)])
    data = json.loads(out.read_text())
    assert data["boundary_order_requested"] == "auto"
    assert data["boundary_order"] == (4 if len(data["segment_times_s"]) > 1 else 3)
    traj = load_trajectory(out)
    for t in (0.0, traj.duration):
        p, y = traj.evaluate(t)
        np.testing.assert_allclose(p[1 : data["boundary_order"] + 1], 0.0, atol=1e-9)
        np.testing.assert_allclose(y[1 : data["boundary_order"] + 1], 0.0, atol=1e-9)
    out2 = tmp_path / "two.json"
    main([*base, "--out", str(out2), "--boundary-order", "2"])
    data2 = json.loads(out2.read_text())
    assert data2["boundary_order"] == data2["boundary_order_requested"] == 2
    assert np.abs(load_trajectory(out2).evaluate(0.0)[0][3]).max() > 1e-6  # jerk is free


def test_cli_refuses_a_sample_step_that_would_fill_the_disk(planned, tmp_path, capsys):
    out, samples = tmp_path / "t.json", tmp_path / "t.csv"
    args = ["trajectory", "--path", str(planned / "path.json")]
    args += ["--world", str(planned / "world.json"), "--out", str(out), "--samples", str(samples)]
    assert main([*args, "--sample-dt", "1e-12"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--sample-dt" in err[0] and "10,000,000" in err[0]
    assert not out.exists() and not samples.exists()
    assert list(tmp_path.iterdir()) == []
    # a step the pre-check cannot rule out (it knows only a lower bound of the duration,
    # at most 1/sqrt(3) of the real one): refused after solving, still before writing
    from uavbench.trajectory.files import MAX_SAMPLE_ROWS
    from uavbench.trajectory.generate import duration_lower_bound

    waypoints = json.loads((planned / "path.json").read_text())["waypoints"]
    dt = 1.2 * duration_lower_bound(waypoints) / MAX_SAMPLE_ROWS
    assert main([*args, "--sample-dt", repr(dt)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert (
        len(err) == 1 and "--sample-dt" in err[0] and "samples for a trajectory of at" not in err[0]
    )
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="sample-dt"):
        from uavbench.trajectory.files import sample_count

        sample_count(100.0, 1e-6)


def test_cli_refuses_a_boundary_order_the_path_cannot_meet(planned, tmp_path, capsys):
    out = tmp_path / "t.json"
    base = ["trajectory", "--world", str(planned / "world.json"), "--out", str(out)]
    straight = tmp_path / "straight.json"  # one segment: order 7 holds rest up to jerk only
    straight.write_text(json.dumps({"waypoints": [[10, 10, 5], [10, 10, 25]]}))
    assert main([*base, "--path", str(straight), "--boundary-order", "4"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "boundary_order: 4 cannot be met by 1 segment" in err[0]
    assert main([*base, "--path", str(planned / "path.json"), "--boundary-order", "7"]) == 2
    assert "boundary_order: must be an integer in [0, 6]" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main([*base, "--path", str(planned / "path.json"), "--boundary-order", "-1"])
    assert exc.value.code == 2
    assert not out.exists()
    assert main([*base, "--path", str(straight)]) == 0  # auto: rest up to jerk, feasible
    assert json.loads(out.read_text())["boundary_order"] == 3
