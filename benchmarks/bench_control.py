"""Tracking figures of the control room: both controllers under the paper's disturbance.

    python benchmarks/bench_control.py                      # the default world's trajectory
    python benchmarks/bench_control.py --trajectory traj.json
    python benchmarks/bench_control.py --sections table     # only the main table

Prints, on the trajectory (default: the committed example's, the default world's):

1. **table**: the prescribed controller (the paper's model-only feed-forward and ours with
   the measured specific force) and the baseline, each without disturbance, under the pulse
   (the default reading of the paper's "instantaneous" disturbance) and under the persistent
   stress case, with limits ``none`` (the paper's) and ``realistic``; status with its reason
   and the errors over the stated windows (``uavbench.control.simulate``'s module docstring).
2. **feedforward**: which law is the default and why, from the table's numbers.
3. **durations**: the prescribed law's peak error and recovery against the pulse length
   (why the pulse lasts 1 s, and where the model-only law stops coping).
4. **thrust**: the prescribed law under the pulse against the thrust-to-weight limit.
5. **timing**: wall time of a 60 s flight at the rate.

Wall times are single-thread CPython; on a shared machine they vary with its load, printed
alongside.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from uavbench.control import (
    LissajousReference,
    PaperDisturbance,
    PrescribedTimeController,
    load_reference,
    make_controller,
    simulate,
)
from uavbench.control.disturbance import DEFAULT_PULSE_S, DEFAULT_START_S
from uavbench.control.params import with_limits

EXAMPLE_TRAJECTORY = Path(__file__).parents[1] / "reports/example/trajectory/traj.json"
SECTIONS = ("table", "feedforward", "durations", "thrust", "timing")
#: (label, controller name, options)
CONTROLLERS = (
    ("prescribed/model", "prescribed", {"feedforward": "model"}),
    ("prescribed/measured", "prescribed", {"feedforward": "measured"}),
    ("baseline", "baseline", {}),
)
DISTURBANCES = ("off", "pulse", "persistent")
LIMITS = ("none", "realistic")
COLUMNS = (
    ("status", "status", "{}"),
    ("rmse_position_m", "RMSE pos m", "{:.3g}"),
    ("max_position_error_after_T_m", "after T m", "{:.3g}"),
    ("max_position_error_during_disturbance_m", "during m", "{:.3g}"),
    ("max_position_error_after_recovery_m", "end+T.. m", "{:.3g}"),
    ("max_attitude_error_during_disturbance", "att during rad", "{:.3g}"),
    ("max_tilt_deg", "max tilt deg", "{:.3g}"),
    ("max_thrust_to_weight", "max F/W", "{:.3g}"),
    ("wall_time_s", "wall s", "{:.1f}"),
)
PULSE_DURATIONS_S = (0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 5.0)
THRUST_TO_WEIGHT = (2.0, 2.25, 2.5, 3.0)


def _fmt(fmt: str, v) -> str:
    return "-" if v is None else fmt.format(v)


def _disturbance(kind: str):
    if kind == "off":
        return None
    if kind == "pulse":
        return PaperDisturbance()
    return PaperDisturbance.persistent()


def _fly(ref, name, options, limits, dist, duration, rate, window=None):
    """One flight; an undisturbed one is measured over the default pulse's windows."""
    params = limits if not isinstance(limits, str) else with_limits(limits)
    if window is None and dist is None:
        window = (DEFAULT_START_S, DEFAULT_START_S + DEFAULT_PULSE_S)
    res = simulate(
        make_controller(name, params=params, **options),
        ref,
        params,
        duration_s=duration,
        rate_hz=rate,
        disturbance=dist,
        disturbance_window_s=window,
    )
    m = res.metrics()
    d0, d1 = res.windows_s()["during_disturbance"] or (0.0, 0.0)
    ea = np.linalg.norm(res.attitude_error, axis=1)
    sel = ea[(res.t >= d0) & (res.t < d1)]
    m["max_attitude_error_during_disturbance"] = float(sel.max()) if sel.size else None
    return res, m


def _table(ref, duration, rate) -> list[dict]:
    print(
        "\n== 1. tracking errors: windows after_T = [T, end], during = the pulse [10, 11) s "
        "(persistent: [10 s, end]), end+T.. = [pulse end + T, end] = [16 s, end]; the same "
        "windows for every row, flown with or without the disturbance"
    )
    head = f"{'controller':<21}{'dist':<11}{'limits':<10}" + "".join(
        f"{h:>15}" for _, h, _ in COLUMNS
    )
    print(head)
    rows = []
    for label, name, options in CONTROLLERS:
        for kind in DISTURBANCES:
            for limits in LIMITS:
                _, m = _fly(ref, name, options, limits, _disturbance(kind), duration, rate)
                rows.append({**m, "label": label, "kind": kind, "limits_name": limits})
                cells = "".join(f"{_fmt(f, m[k]):>15}" for k, _, f in COLUMNS)
                print(f"{label:<21}{kind:<11}{limits:<10}{cells}", flush=True)
                if m["reason"]:
                    print(f"{'':<21}  reason: {m['reason']}")
    return rows


def _row(rows, controller, disturbance, limits):
    for r in rows:
        if (r["label"], r["kind"], r["limits_name"]) == (controller, disturbance, limits):
            return r
    return None


def _feedforward(rows) -> dict:
    print("\n== 2. feed-forward law of the prescribed controller")
    default = PrescribedTimeController().feedforward
    model = _row(rows, "prescribed/model", "pulse", "none")
    measured = _row(rows, "prescribed/measured", "pulse", "none")
    if model is None or measured is None:
        print("(needs the table section)")
        return {}
    ok = model["status"] == "completed"
    for label, r in (("model (paper's)", model), ("measured (ours)", measured)):
        print(
            f"  {label:<16} pulse, limits none: {r['status']}, peak error "
            f"{_fmt('{:.3g}', r['max_position_error_during_disturbance_m'])} m, "
            f"attitude {_fmt('{:.3g}', r['max_attitude_error_during_disturbance'])} rad, "
            f"after pulse end + T {_fmt('{:.3g}', r['max_position_error_after_recovery_m'])} m"
        )
    for kind in ("persistent",):
        for label in ("prescribed/model", "prescribed/measured"):
            r = _row(rows, label, kind, "none")
            print(f"  {label:<20} {kind}, limits none: {r['status']} {r['reason']}")
    verdict = f"default: {default}. " + (
        "The paper's model-only law completes the pulse, so it stays the default; "
        "the measured law is kept for comparison and for long or persistent disturbances."
        if ok
        else "The paper's model-only law FAILS under the pulse: the default must change."
    )
    print("  " + verdict)
    return {"default": default, "paper_law_completes_pulse": ok, "verdict": verdict}


def _durations(ref, rate) -> list[dict]:
    print(
        "\n== 3. pulse length (prescribed, limits none): peak error during the pulse, "
        "max from pulse end + T (flown to pulse end + T + 2 s)"
    )
    print(f"{'pulse s':>8}{'law':>10}{'status':>11}{'peak m':>11}{'end+T.. m':>11}  reason")
    out = []
    for dur in PULSE_DURATIONS_S:
        end = DEFAULT_START_S + dur
        for law in ("model", "measured"):
            dist = PaperDisturbance(duration_s=dur)
            flight = min(end + 7.0, float(ref.duration))
            _, m = _fly(ref, "prescribed", {"feedforward": law}, "none", dist, flight, rate)
            out.append({"pulse_s": dur, "law": law, **m})
            print(
                f"{dur:>8g}{law:>10}{m['status']:>11}"
                f"{_fmt('{:.3g}', m['max_position_error_during_disturbance_m']):>11}"
                f"{_fmt('{:.3g}', m['max_position_error_after_recovery_m']):>11}  "
                f"{m['reason'][:90]}",
                flush=True,
            )
    return out


def _thrust(ref, duration, rate) -> list[dict]:
    print("\n== 4. thrust-to-weight limit (prescribed, model law, pulse, tilt limit 45 deg)")
    base = with_limits("realistic")
    out = []
    for tw in THRUST_TO_WEIGHT:
        params = dataclasses.replace(base, max_thrust_n=tw * base.hover_thrust_n)
        _, m = _fly(ref, "prescribed", {}, params, PaperDisturbance(), duration, rate)
        out.append({"thrust_to_weight": tw, **m})
        print(
            f"  T/W {tw:<5g} {m['status']:<10} peak "
            f"{_fmt('{:.3g}', m['max_position_error_during_disturbance_m'])} m, after pulse "
            f"end + T {_fmt('{:.3g}', m['max_position_error_after_recovery_m'])} m"
            + (f"; {m['reason']}" if m["reason"] else ""),
            flush=True,
        )
    return out


def _timing(rate, repeat) -> dict:
    print("\n== 5. wall time")
    timing = {}
    smooth = LissajousReference(duration=60.0)
    for name in ("prescribed", "baseline"):
        walls = []
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            res = simulate(make_controller(name), smooth, duration_s=60.0, rate_hz=rate)
            walls.append((res.wall_time_s, time.perf_counter() - t0, time.process_time() - c0))
        loop, total, cpu = min(walls)
        timing[name] = {"loop_s": loop, "total_s": total, "cpu_s": cpu}
        print(
            f"  60 s at {rate:g} Hz, {name}: {loop:.2f} s loop, {total:.2f} s with reference "
            f"sampling and result arrays, {cpu:.2f} s CPU (best of {repeat}; "
            f"{1e6 * loop / (60.0 * rate):.1f} us/step)"
        )
    return timing


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--trajectory",
        default=str(EXAMPLE_TRAJECTORY) if EXAMPLE_TRAJECTORY.exists() else None,
        help="traj.json (default: the committed example's; a 60 s Lissajous if absent)",
    )
    p.add_argument("--duration", type=float, help="simulated s (default: the trajectory's)")
    p.add_argument("--rate", type=float, default=1000.0, help="Hz (1000)")
    p.add_argument("--repeat", type=int, default=3, help="timing runs of 60 s (3; best kept)")
    p.add_argument(
        "--sections", default=",".join(SECTIONS), help=f"comma list of {', '.join(SECTIONS)}"
    )
    p.add_argument("--json", help="also write the figures here")
    args = p.parse_args()
    sections = [s for s in args.sections.split(",") if s]
    unknown = set(sections) - set(SECTIONS)
    if unknown:
        p.error(f"--sections: unknown {', '.join(sorted(unknown))}")

    if args.trajectory:
        ref, label = load_reference(args.trajectory), args.trajectory
    else:
        ref, label = LissajousReference(duration=60.0), "Lissajous 60 s"
    duration = args.duration or ref.duration
    print(
        f"reference: {label}, duration {ref.duration:.1f} s, simulated {duration:.1f} s "
        f"at {args.rate:g} Hz"
    )
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.2f} at start"
    )
    realistic = with_limits("realistic").limits_dict()
    print(
        f"limits realistic: thrust-to-weight {realistic['thrust_to_weight']:g} "
        f"({realistic['max_thrust_n']:.4g} N), tilt {realistic['max_tilt_deg']:g} deg; "
        f"pulse {DEFAULT_START_S:g}-{DEFAULT_START_S + DEFAULT_PULSE_S:g} s"
    )
    out: dict = {"reference": label}
    rows: list[dict] = []
    if "table" in sections:
        rows = out["runs"] = _table(ref, duration, args.rate)
    if "feedforward" in sections:
        out["feedforward"] = _feedforward(rows)
    if "durations" in sections:
        out["durations"] = _durations(ref, args.rate)
    if "thrust" in sections:
        out["thrust"] = _thrust(ref, duration, args.rate)
    if "timing" in sections:
        out["timing"] = _timing(args.rate, args.repeat)
    print(f"\nload average at end {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=1, default=str)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
