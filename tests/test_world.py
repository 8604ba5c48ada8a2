"""World generation, JSON round trip, and validation errors that name the field."""

import json
import math

import numpy as np
import pytest

from uavbench.benchmark import world as world_mod
from uavbench.benchmark.collision import ExactChecker
from uavbench.benchmark.world import (
    DEFAULT_3D_SEED,
    CylinderWorld,
    WorldError,
    check_goal_tolerance,
    default_world,
    generate_world,
    load_world,
    save_world,
    world_from_dict,
    world_to_dict,
)


def test_generator_is_deterministic_per_seed():
    a = generate_world(3)
    b = generate_world(3)
    c = generate_world(4)
    assert a == b
    assert a != c
    assert len(a.cylinders) == 250
    assert a.dim == 3


def test_generator_follows_spec_rules():
    w = generate_world(11)
    for c in w.cylinders:
        assert 1.0 <= c.radius <= 2.0
        assert (c.z_min, c.z_max) == (0.0, 30.0)
        for p in (w.start, w.goal):
            assert math.hypot(c.x - p[0], c.y - p[1]) >= c.radius + 4.0
    assert w.start == (10.0, 10.0, 5.0) and w.goal == (75.0, 75.0, 25.0)
    assert w.straight_line_m == pytest.approx(94.074, abs=1e-3)
    w2 = generate_world(0, dim=2)
    assert w2.dim == 2 and len(w2.cylinders) == 60
    assert w2.straight_line_m == pytest.approx(24.042, abs=1e-3)


def test_default_world_needs_a_detour():
    w = default_world("dense250")
    assert w.seed == DEFAULT_3D_SEED
    assert not ExactChecker(w).segment_valid(w.start, w.goal)
    w2 = default_world("dense2d")
    assert w2.dim == 2


@pytest.mark.parametrize("dim", [2, 3])
def test_json_round_trip_is_exact(tmp_path, dim):
    w = generate_world(5, dim=dim)
    path = tmp_path / "w.json"
    save_world(w, path)
    back = load_world(path)
    assert back == w
    assert world_to_dict(back) == world_to_dict(w)
    assert json.loads(path.read_text())["cylinders"][0]["x"] == w.cylinders[0].x


def test_extra_keys_are_allowed_and_preserved(tmp_path):
    d = world_to_dict(generate_world(1))
    d["comment"] = "made by hand"
    w = world_from_dict(d)
    assert w.extra["comment"] == "made by hand"
    assert world_to_dict(w)["comment"] == "made by hand"


def _base() -> dict:
    return {
        "bounds": {"low": [0, 0, 0], "high": [20, 20, 10]},
        "cylinders": [{"x": 10, "y": 10, "radius": 1.0, "z_min": 0, "z_max": 10}],
        "start": [2, 2, 5],
        "goal": [18, 18, 5],
        "uav_radius": 0.25,
        "safety_margin": 0.5,
    }


def _set(d, path, value):
    cur = d
    for key in path[:-1]:
        cur = cur[key]
    if value is _DELETE:
        del cur[path[-1]]
    else:
        cur[path[-1]] = value
    return d


_DELETE = object()

BAD_CASES = [
    # (path into the dict, new value, text the error must contain)
    (("cylinders", 0, "radius"), -1.0, "cylinders[0].radius"),
    (("cylinders", 0, "radius"), 0.0, "cylinders[0].radius"),
    (("start",), [-1, 2, 5], "start"),
    (("goal",), [18, 18, 11], "goal"),
    (("start",), [10, 11.5, 5], "start: collides"),
    (("goal",), [10, 10, 5], "goal: collides"),
    (("goal",), _DELETE, "goal: missing"),
    (("bounds", "low"), _DELETE, "bounds.low: missing"),
    (("cylinders", 0, "z_max"), _DELETE, "cylinders[0].z_max: missing"),
    (("uav_radius",), "0.25", "uav_radius: must be a number"),
    (("cylinders",), {"x": 1}, "cylinders: must be a list"),
    (("start",), [2, 2], "start: must have 3"),
    (("cylinders", 0, "x"), True, "cylinders[0].x: must be a number"),
    (("safety_margin",), -0.1, "safety_margin"),
    (("bounds", "high"), [0, 20, 10], "bounds"),
    (("cylinders", 0, "z_min"), 12, "z_min"),
]


@pytest.mark.parametrize(("path", "value", "needle"), BAD_CASES)
def test_malformed_world_names_the_field(path, value, needle):
    d = _set(_base(), path, value)
    with pytest.raises(WorldError) as info:
        world_from_dict(d)
    assert needle in str(info.value)


def test_good_base_world_loads():
    w = world_from_dict(_base())
    assert isinstance(w, CylinderWorld) and w.dim == 3


def test_unreadable_and_non_json_files(tmp_path):
    with pytest.raises(WorldError, match="file not found"):
        load_world(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(WorldError, match="not valid JSON"):
        load_world(bad)
    arr = tmp_path / "arr.json"
    arr.write_text("[1, 2]")
    with pytest.raises(WorldError, match="top level"):
        load_world(arr)


# --------------------------------------------------------------------------- degenerate input


def _scalar_generator(seed, n, dim):
    """The generator as a plain loop (one candidate at a time): the reference."""
    preset = world_mod.DENSE3D if dim == 3 else world_mod.DENSE2D
    rng = np.random.default_rng(seed)
    (r_lo, r_hi), keep = preset["radius_range_m"], preset["keep_clear_m"]
    out = []
    while len(out) < n:
        r = float(rng.uniform(r_lo, r_hi))
        x = float(rng.uniform(preset["low"][0], preset["high"][0]))
        y = float(rng.uniform(preset["low"][1], preset["high"][1]))
        ends = (preset["start"], preset["goal"])
        if any(math.hypot(x - p[0], y - p[1]) < r + keep for p in ends):
            continue
        out.append((x, y, r))
    return out


@pytest.mark.parametrize(("seed", "n", "dim"), [(6, 250, 3), (0, 60, 2), (3, 1500, 3), (9, 0, 3)])
def test_vectorised_generator_makes_the_scalar_loops_world(seed, n, dim):
    w = generate_world(seed, n, dim)
    assert [(c.x, c.y, c.radius) for c in w.cylinders] == _scalar_generator(seed, n, dim)


def test_sized_generator_scales_start_goal_and_bounds():
    w = generate_world(2, 500, size=(1000.0, 800.0, 60.0))
    assert w.high == (1000.0, 800.0, 60.0)
    assert w.start == pytest.approx((100.0, 80.0, 10.0))
    assert w.goal == pytest.approx((750.0, 600.0, 50.0))
    assert w.name == "dense500_1000x800x60_s2"
    assert all(0 <= c.x <= 1000 and 0 <= c.y <= 800 and 1 <= c.radius <= 2 for c in w.cylinders)
    assert all((c.z_min, c.z_max) == (0.0, 60.0) for c in w.cylinders)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"n_cylinders": world_mod.MAX_CYLINDERS + 1}, "cylinders: count must be in"),
        ({"n_cylinders": 10**400}, "cylinders: count must be in"),
        ({"n_cylinders": -1}, "cylinders: count must be in"),
        ({"seed": 2**63}, "seed: must be in"),
        ({"size": (0.0, 5.0, 5.0)}, "size[0]"),
        ({"size": (1e308, 5.0, 5.0)}, "size[0]"),
        ({"size": (math.nan, 5.0, 5.0)}, "size[0]: must be finite"),
        ({"size": (5.0, 5.0)}, "size: must be 3 extents"),
    ],
)
def test_generator_refuses_before_any_work(kwargs, needle):
    args = {"seed": 1} | kwargs
    with pytest.raises(WorldError) as info:
        generate_world(args.pop("seed"), **args)
    assert needle in str(info.value)


@pytest.mark.parametrize(
    ("goal", "ok"),
    [([2, 2, 5], False), ([2.3, 2.2, 5.1], False), ([2.5, 2.2, 5.0], True)],
)
def test_start_and_goal_must_be_apart(goal, ok):
    d = _set(_base(), ("goal",), goal)
    if ok:
        assert world_from_dict(d).straight_line_m > world_mod.MIN_START_GOAL_M
    else:
        with pytest.raises(WorldError, match="goal: must be more than 0.5 m from start"):
            world_from_dict(d)


def test_goal_tolerance_must_be_below_the_start_goal_distance():
    w = world_from_dict(_set(_base(), ("goal",), [4, 2, 5]))  # 2 m from start
    assert check_goal_tolerance(w, 1.9) == 1.9
    for bad in (2.0, 5.0, 0.0, -1.0, math.inf, math.nan):
        with pytest.raises(WorldError, match="goal_tolerance"):
            check_goal_tolerance(w, bad)


HUGE_INT = int("9" * 400)

NUMBER_CASES = [
    (("bounds", "high"), [HUGE_INT, 20, 10], "bounds.high[0]: must be finite"),
    (("bounds", "low"), [-1e308, 0, 0], "bounds.low[0]: must be finite and within"),
    (("bounds", "high"), [1e308, 20, 10], "bounds.high[0]: must be finite and within"),
    (("cylinders", 0, "x"), HUGE_INT, "cylinders[0].x: must be finite"),
    (("cylinders", 0, "radius"), 1e300, "cylinders[0].radius: must be finite and within"),
    (("cylinders", 0, "z_min"), -1e300, "cylinders[0].z_min: must be finite and within"),
    (("uav_radius",), HUGE_INT, "uav_radius: must be finite"),
    (("safety_margin",), 1e200, "safety_margin: must be finite and within"),
    (("start",), [2, math.inf, 5], "start[1]: must be finite"),
    (("goal",), [18, 18, math.nan], "goal[2]: must be finite"),
    (("seed",), 2**64, "seed: must be in"),
    (("seed",), -3, "seed: must be in"),
]


@pytest.mark.parametrize(("path", "value", "needle"), NUMBER_CASES)
def test_numbers_out_of_range_name_the_field(path, value, needle):
    with pytest.raises(WorldError) as info:
        world_from_dict(_set(_base(), path, value))
    assert needle in str(info.value)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ('"radius": 1e400', "cylinders[0].radius: must be finite"),
        ('"radius": NaN', "cylinders[0].radius: must be finite"),
        ('"radius": Infinity', "cylinders[0].radius: must be finite"),
        ('"radius": ' + "7" * 5000, "integer too long"),
        ('"radius": ' + "[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ],
)
def test_json_literals_that_are_no_usable_number(tmp_path, text, needle):
    raw = json.dumps(_base()).replace('"radius": 1.0', text)
    path = tmp_path / "w.json"
    path.write_text(raw)
    with pytest.raises(WorldError) as info:
        load_world(path)
    assert needle in str(info.value)


def test_too_many_cylinders_in_a_file_are_refused(monkeypatch):
    monkeypatch.setattr(world_mod, "MAX_CYLINDERS", 3)
    d = _base()
    d["cylinders"] = [{"x": 10.0, "y": 1.0, "radius": 0.1, "z_min": 0, "z_max": 1}] * 4
    with pytest.raises(WorldError, match="cylinders: at most 3 cylinders, got 4"):
        world_from_dict(d)


def test_obstacle_free_world_loads_and_round_trips(tmp_path):
    d = _set(_base(), ("cylinders",), [])
    w = world_from_dict(d)
    save_world(w, tmp_path / "free.json")
    assert load_world(tmp_path / "free.json") == w and w.cylinder_rows.shape == (0, 5)


def test_save_world_leaves_nothing_half_written(tmp_path):
    target = tmp_path / "a_folder"
    target.mkdir()
    with pytest.raises(OSError):
        save_world(generate_world(1), target)  # a folder where the file must go
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_folder"]
