"""The planner registry: OMPL built-in parameters, strict setting, languages, the shared loader."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from ompl import geometric as og

from uavbench.benchmark.ompl_setup import build_problem, quiet_ompl
from uavbench.benchmark.world import default_world
from uavbench.core.loader import LoadError, load_object
from uavbench.planners import registry
from uavbench.planners.ompl_params import BUILTIN_SETTINGS

quiet_ompl("error")


@pytest.fixture(scope="module")
def problem():
    p = build_problem(default_world("dense2d"))
    yield p
    p.close()


def test_every_builtin_declares_parameters_the_wheel_binds():
    assert set(BUILTIN_SETTINGS) == set(registry.BUILTIN_PLANNERS)
    for name, settings in BUILTIN_SETTINGS.items():
        cls = getattr(og, name)
        for s in settings:
            assert callable(getattr(cls, s.setter, None)), f"{name}.{s.setter}"
            assert callable(getattr(cls, s.getter, None)), f"{name}.{s.getter}"
        assert "name" not in {s.param.name for s in settings}


# AORRTC is left out: the wheel's AORRTC crashes the process when it is destroyed before
# setup() (its destructor frees a member only setup() creates)
@pytest.mark.parametrize("name", [n for n in registry.BUILTIN_PLANNERS if n != "AORRTC"])
def test_declared_defaults_are_the_wheels(name, problem):
    planner = getattr(og, name)(problem.si)
    for s in BUILTIN_SETTINGS[name]:
        assert getattr(planner, s.getter)() == s.param.default, f"{name}.{s.param.name}"


@pytest.mark.parametrize(
    ("name", "key", "value", "allowed"),
    [
        ("RRTstar", "range", "-3", r"\(0.0, 10000.0\]"),
        ("RRTstar", "range", "0", r"\(0.0, 10000.0\]"),
        ("RRTConnect", "range", "inf", r"\(0.0, 10000.0\]"),
        ("AORRTC", "range", "nan", r"\(0.0, 10000.0\]"),
        ("InformedRRTstar", "goal_bias", "1.5", r"\[0.0, 1.0\]"),
        ("RRTstar", "rewire_factor", "0.5", r"\[1.0, 2.0\]"),
        ("BITstar", "samples_per_batch", "0", r"\[1, 1000000\]"),
        ("SORRTstar", "ordering_batch_size", "2.5", r"\[1, 1000000\]"),
        ("RRTConnect", "intermediate_states", "maybe", "true or false"),
    ],
)
def test_builtin_values_outside_the_declared_range_are_refused(name, key, value, allowed):
    with pytest.raises(ValueError, match=rf"planner {name}: param '{key}': must be .*{allowed}"):
        registry.check_params(name, {key: value})


def test_builtin_parameters_are_set_and_read_back(problem):
    planner = registry.allocate("RRTstar", problem.si)
    applied = registry.apply_params(
        planner,
        {"range": "5", "goal_bias": "0", "use_k_nearest": "false", "ordering_batch_size": 7},
    )
    assert applied == {
        "range": 5.0,
        "goal_bias": 0.0,
        "use_k_nearest": False,
        "ordering_batch_size": 7,
    }
    assert (planner.getRange(), planner.getGoalBias(), planner.getKNearest()) == (5.0, 0.0, False)
    assert planner.getBatchSize() == 7
    with pytest.raises(ValueError, match="range"):
        registry.apply_params(planner, {"range": -3})
    assert planner.getRange() == 5.0  # refused before OMPL saw it
    with pytest.raises(ValueError, match="no such parameter .*known: range"):
        registry.apply_params(registry.allocate("RRTConnect", problem.si), {"goal_bias": 0.1})


def test_a_value_the_planner_changes_is_refused(problem):
    class Clamping(og.RRTConnect):  # stands for a setter that stores something else
        def setRange(self, distance):
            super().setRange(min(distance, 1.0))

    planner = Clamping(problem.si)
    registry.apply_params(planner, {"range": 0.5})
    with pytest.raises(ValueError, match=r"param 'range': OMPL stored 1.0 instead of 4.0"):
        registry.apply_params(planner, {"range": 4})


@pytest.mark.parametrize(
    "name",
    ["RRTstar", "AORRTC", "BDIPRRTstar", "RRTConnect+greedy", "examples.simple_rrt:SimpleRRT"],
)
def test_name_is_not_a_parameter(name, problem):
    with pytest.raises(ValueError, match="'name' is not a parameter"):
        registry.check_params(name, {"name": "RRTConnect"})
    if name != "AORRTC":  # allocating AORRTC without setup would crash on destruction
        planner = registry.allocate(name, problem.si)
        with pytest.raises(ValueError, match="'name' is not a parameter"):
            registry.apply_params(planner, {"name": "RRTConnect"})
        assert planner.getName() == name


def test_our_planners_errors_name_the_planner(problem):
    planner = registry.allocate("BDIPRRTstar", problem.si)
    with pytest.raises(ValueError, match=r"planner BDIPRRTstar: param 'k_e': must be \(1.0, inf\)"):
        registry.apply_params(planner, {"k_e": "0.5"})
    assert registry.check_params(
        "BDIPRRTstar+greedy", {"k_e": "1.5", "greedy_probe_spacing": 0}
    ) == {
        "k_e": 1.5,
        "greedy_probe_spacing": 0.0,
    }
    assert registry.check_params("examples.simple_rrt:SimpleRRT", {"step": 2}) is None


class _SubclassKeepingSolve(og.RRTConnect):
    """A Python subclass of a C++ planner that keeps its C++ solve."""


def test_every_route_knows_its_language():
    cases = {
        "RRTstar": ("C++", None, "C++", "ompl"),
        "BDIPRRTstar": ("Python", None, "Python", "uavbench"),
        "RRTConnect+greedy": ("Python", "C++", "Python around C++", "uavbench"),
        "BDIPRRTstar+greedy": ("Python", "Python", "Python", "uavbench"),
        "examples.simple_rrt:SimpleRRT": ("Python", None, "Python", "import-path"),
        "ompl.geometric:PRM": ("C++", None, "C++", "import-path"),
        "RRTConnect+greedy+greedy": ("Python", "Python", "Python around C++", "uavbench"),
    }
    for name, (lang, inner, text, source) in cases.items():
        e = registry.resolve(name)
        assert (e.language, e.inner_language, e.language_text, e.source) == (
            lang,
            inner,
            text,
            source,
        )
        assert e.is_python == (lang == "Python")
    assert registry.language_of(_SubclassKeepingSolve) == "C++"
    assert registry.language_of(og.RRTstar) == "C++"


def test_loader_errors_are_one_line(tmp_path, monkeypatch):
    (tmp_path / "raises_on_import.py").write_text("raise RuntimeError('boom\\nsecond line')\n")
    (tmp_path / "fine.py").write_text("class Thing:\n    pass\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    cases = {
        "no_colon": "expected module.path:Name",
        "not_a_module_xyz:Thing": "cannot import 'not_a_module_xyz' (ModuleNotFoundError",
        "raises_on_import:Thing": "cannot import 'raises_on_import' (RuntimeError: boom)",
        "fine:Missing": "module 'fine' has no attribute 'Missing'",
    }
    for spec, text in cases.items():
        with pytest.raises(LoadError) as info:
            load_object(spec, what="planner")
        assert text in str(info.value) and "\n" not in str(info.value)
    assert load_object("fine:Thing").__name__ == "Thing"
    assert (
        load_object("qp_backends:KKTBackend", package="uavbench.trajectory").__name__
        == "KKTBackend"
    )
    with pytest.raises(registry.UnknownPlannerError, match="fine:Thing is type, not an ompl"):
        registry.resolve("fine:Thing")
    from uavbench.control.registry import UnknownControllerError, make_controller

    with pytest.raises(UnknownControllerError, match="cannot import 'raises_on_import'"):
        make_controller("raises_on_import:Thing")


def test_uavbench_planners_lists_every_builtin_with_its_parameters(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "uavbench", "planners", "--json"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    rows = {d["name"]: d for d in json.loads(proc.stdout)}
    for name in registry.BUILTIN_PLANNERS:
        d = rows[name]
        assert (d["language"], d["source"], d["distribution"]) == ("C++", "ompl", "ompl")
        assert [p["name"] for p in d["params"]] == [p.name for p in registry.BUILTIN_PARAMS[name]]
    rng = rows["RRTstar"]["params"][0]
    assert rng == {
        "name": "range",
        "type": "float",
        "default": 0.0,
        "range": "(0.0, 10000.0]",
        "low": 0.0,
        "high": 10000.0,
        "choices": None,
        "unit": "m",
        "description": rng["description"],
    }
    assert (
        rows["BDIPRRTstar"]["language"] == "Python" and rows["BDIPRRTstar"]["source"] == "uavbench"
    )
    clearance = {p["name"]: p for p in rows["BiTRRTclearance"]["params"]}
    assert clearance["cost"]["default"] == "clearance"  # read from the registered instance
    assert clearance["cost_threshold"]["default"] == "inf"
    assert rows["X+greedy"]["kind"] == "modifier"
    assert [p["name"] for p in rows["X+greedy"]["params"]] == ["greedy_probe_spacing", "seed"]
    one = subprocess.run(
        [sys.executable, "-m", "uavbench", "planners", "Nope"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert one.returncode == 2 and len(one.stderr.strip().splitlines()) == 1
    assert "planner 'Nope': unknown" in one.stderr


def test_plan_refuses_a_builtin_parameter_out_of_range(tmp_path):
    out = tmp_path / "p.json"
    proc = subprocess.run(
        [sys.executable, "-m", "uavbench", "plan", "--planner", "RRTstar", "--time", "0.1"]
        + ["--param", "range=-5", "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "uavbench plan: error: planner RRTstar: param 'range': must be (0.0, 10000.0], got -5.0"
    ]
    assert list(tmp_path.iterdir()) == []


def test_instances_are_never_needed_for_cpp_listing():
    # describe() must not allocate C++ planners (AORRTC would crash on destruction)
    d = registry.describe(registry.resolve("AORRTC"))
    assert [p["name"] for p in d["params"]] == ["range"]
