"""Planner variants and sweeps: top-level comma split, ranges, TOML grids, config and CLI."""

from __future__ import annotations

import json
import math
import sqlite3
import subprocess
import sys
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavbench.benchmark.config import BenchConfig, ConfigError, load_config
from uavbench.benchmark.variants import (
    MAX_VARIANTS,
    VariantError,
    expand_range,
    expand_variants,
    split_planner_list,
    split_variant,
)


def test_lists_split_only_on_top_level_commas():
    assert split_planner_list("BDIPRRTstar[k_e=1.5,shell_p=0.9],RRTConnect") == [
        "BDIPRRTstar[k_e=1.5,shell_p=0.9]",
        "RRTConnect",
    ]
    assert split_planner_list(" A , B+greedy[k=1,j=2] ,, m.od:C,") == [
        "A",
        "B+greedy[k=1,j=2]",
        "m.od:C",
    ]
    for bad in ("A[k=1", "A]k=1[", "A[k=1]],B"):
        with pytest.raises(VariantError, match="unbalanced"):
            split_planner_list(bad)
    assert split_variant("BDIPRRTstar+greedy[k_e=1.5, shell_p=0.9]") == (
        "BDIPRRTstar+greedy",
        {"k_e": "1.5", "shell_p": "0.9"},
    )
    for bad in ("A[k]", "A[k=1,k=2]", "[k=1]", "A[k=[1]]"):
        with pytest.raises(VariantError):
            split_variant(bad)


def test_ranges_give_readable_labels():
    assert expand_variants(["BDIPRRTstar[k_e=1.1:1.5:0.2]"]) == (
        "BDIPRRTstar[k_e=1.1]",
        "BDIPRRTstar[k_e=1.3]",
        "BDIPRRTstar[k_e=1.5]",
    )
    assert expand_range("0.1:0.7:0.1") == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    assert expand_range("10:40:10") == [10, 20, 30, 40]
    assert all(isinstance(v, int) for v in expand_range("10:40:10"))
    assert expand_range("0:1:0.3") == [0.0, 0.3, 0.6, 0.9]  # b need not be on the grid
    assert expand_range("-1:1:1") == [-1, 0, 1]
    # several ranges: the cartesian product, last key fastest; fixed values kept as written
    assert expand_variants(["X+greedy[a=1:2:1,mode=goal,b=0.5:0.75:0.25]", "Y"]) == (
        "X+greedy[a=1,mode=goal,b=0.5]",
        "X+greedy[a=1,mode=goal,b=0.75]",
        "X+greedy[a=2,mode=goal,b=0.5]",
        "X+greedy[a=2,mode=goal,b=0.75]",
        "Y",
    )
    # a label without a range is kept exactly as written
    assert expand_variants(["A[k_e=1.50]"]) == ("A[k_e=1.50]",)


_DECIMAL = st.integers(min_value=-5000, max_value=5000).map(lambda n: Fraction(n, 1000))


@settings(max_examples=200, deadline=None)
@given(a=_DECIMAL, step=st.integers(1, 3000).map(lambda n: Fraction(n, 1000)), n=st.integers(0, 40))
def test_range_values_are_exact_decimals(a, step, n):
    """Cross-check against exact rational arithmetic: a + i*step, as the nearest float."""
    b = a + n * step + step / 3  # an end between grid points
    text = f"{float(a)!r}:{float(b)!r}:{float(step)!r}"
    fa, fb, fs = (Fraction(t) for t in text.split(":"))  # what the text says, exactly
    expected = [float(fa + i * fs) for i in range(math.floor((fb - fa) / fs) + 1)]
    got = expand_range(text)
    assert got == expected
    # labels print each value minimally: they read back as the same float
    labels = expand_variants([f"P[k={text}]"])
    assert [float(lbl[len("P[k=") : -1]) for lbl in labels] == expected


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0:1:0", "step must be > 0"),
        ("0:1:-0.5", "step must be > 0"),
        ("2:1:0.5", "the end must be >= the start"),
        ("0:1", "must be a:b:step"),
        ("a:1:1", "'a' is not a number"),
        ("0:inf:1", "must be finite"),
        ("0:1000:1", f"has 1001 values; at most {MAX_VARIANTS}"),
    ],
)
def test_malformed_ranges_are_refused(text, message):
    with pytest.raises(VariantError, match=message):
        expand_variants([f"RRTstar[range={text}]"])


def test_products_beyond_the_maximum_are_refused():
    with pytest.raises(VariantError, match=f"expands to 400 variants; at most {MAX_VARIANTS}"):
        expand_variants(["A[a=1:20:1,b=1:20:1]"])
    with pytest.raises(VariantError, match="planner configurations"):
        expand_variants([f"A[a=1:{MAX_VARIANTS}:1]", "B"])


GRID_TOML = """
planners = ["RRTConnect"]
runs = 3

[sweep.BDIPRRTstar]
k_e = [1.1, 1.3, 1.5]
shell_p = "0.5:0.9:0.2"
anytime = true

[sweep."RRTConnect+greedy"]
range = [2, 4.5]
"""


def test_a_toml_grid_expands_into_its_cartesian_product(tmp_path):
    path = tmp_path / "bench.toml"
    path.write_text(GRID_TOML)
    cfg = load_config(path)
    grid = [
        f"BDIPRRTstar[k_e={k},shell_p={p},anytime=true]"
        for k in ("1.1", "1.3", "1.5")
        for p in ("0.5", "0.7", "0.9")
    ]
    assert cfg.planners == (
        "RRTConnect",
        *grid,
        "RRTConnect+greedy[range=2]",
        "RRTConnect+greedy[range=4.5]",
    )
    # the written config reruns the same sweep (no second expansion)
    again = tmp_path / "config.json"
    again.write_text(json.dumps({"bench": cfg.to_json()}))
    assert load_config(again).planners == cfg.planners
    # --planners replaces the file's planners and its sweep together
    assert load_config(path, planners=["AORRTC"]).planners == ("AORRTC",)


@pytest.mark.parametrize(
    ("toml", "message"),
    [
        ("sweep = 3", "sweep: must be a table of tables"),
        ("[sweep.A]\nk = []", "sweep.A.k: the list of values is empty"),
        ("[sweep.A]\nk = '1:0:1'", "sweep.A.k: range '1:0:1'"),
        ("[sweep.A]\nk = ['x,y']", "sweep.A.k: value 'x,y'"),
        ('[sweep."A[k=1]"]\nj = [1]', "keyed by a planner name"),
        (
            "[sweep.A]\nk = [1, 2]\n[sweep.B]\nj = [1]\n[sweep.C]\nj = [1]\n[sweep.D]\nj = [1, 1]",
            "listed twice",
        ),
    ],
)
def test_malformed_grids_are_refused_naming_the_key(tmp_path, toml, message):
    path = tmp_path / "bench.toml"
    path.write_text(toml)
    with pytest.raises(ConfigError, match=message):
        load_config(path)


def test_defaults_untouched_without_planners_or_sweep():
    assert load_config().planners == BenchConfig().planners


def test_bench_cli_takes_multi_parameter_variants_and_ranges(tmp_path):
    out = tmp_path / "b"
    proc = subprocess.run(
        [sys.executable, "-m", "uavbench", "bench", "--world", "dense2d", "--runs", "1"]
        + ["--time", "0.3", "--out", str(out), "--no-report", "--planners"]
        + ["BDIPRRTstar[k_e=1.5,shell_p=0.9],RRTConnect[range=2:4:2]"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    with sqlite3.connect(out / "benchmark.db") as db:
        names = sorted(n for (n,) in db.execute("SELECT name FROM plannerConfigs"))
        settings_ = dict(db.execute("SELECT name, settings FROM plannerConfigs").fetchall())
    assert names == [
        "geometric_BDIPRRTstar[k_e=1.5,shell_p=0.9]",
        "geometric_RRTConnect[range=2]",
        "geometric_RRTConnect[range=4]",
    ]
    bdip = settings_["geometric_BDIPRRTstar[k_e=1.5,shell_p=0.9]"]
    assert "k_e = 1.5" in bdip and "shell_p = 0.9" in bdip
    assert "range = 4" in settings_["geometric_RRTConnect[range=4]"]
    bad = subprocess.run(
        [sys.executable, "-m", "uavbench", "bench", "--out", str(tmp_path / "c")]
        + ["--planners", "RRTstar[range=3:1:1]"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [
        "uavbench bench: error: planners: 'RRTstar[range=3:1:1]' (range): range '3:1:1':"
        " the end must be >= the start"
    ]
    assert not (tmp_path / "c").exists()
