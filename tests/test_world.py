"""World generation, JSON round trip, and validation errors that name the field."""

import json
import math

import pytest

from uavbench.benchmark.collision import ExactChecker
from uavbench.benchmark.world import (
    DEFAULT_3D_SEED,
    CylinderWorld,
    WorldError,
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
