"""Tracking figures for the control room (issue 6 "Measured"): both controllers, with and
without the paper's disturbance, and the simulation wall time.

    python benchmarks/bench_control.py                      # smooth 60 s Lissajous reference
    python benchmarks/bench_control.py --trajectory traj.json

"max pos after T" covers [t0 + T, disturbance start), to the end without disturbance.
Wall times are CPU-bound single-thread Python; on a shared machine they vary with its load,
printed alongside.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

from uavbench.control import (
    LissajousReference,
    PaperDisturbance,
    load_reference,
    make_controller,
    simulate,
)

COLUMNS = (
    ("status", "status", "{}"),
    ("rmse_position_m", "RMSE pos m", "{:.3g}"),
    ("max_position_error_m", "max pos m", "{:.3g}"),
    ("max_position_error_after_T_m", "max pos after T m", "{:.3g}"),
    ("max_position_error_during_disturbance_m", "max pos dist m", "{:.3g}"),
    ("rmse_attitude_rad", "RMSE att rad", "{:.3g}"),
    ("max_attitude_error_rad", "max att rad", "{:.3g}"),
    ("max_thrust_n", "max F N", "{:.3g}"),
    ("max_torque_nm", "max tau N·m", "{:.3g}"),
    ("wall_time_s", "wall s", "{:.2f}"),
)


def _fmt(fmt: str, v) -> str:
    return "-" if v is None else fmt.format(v)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trajectory", help="traj.json (default: a smooth 60 s Lissajous)")
    p.add_argument("--duration", type=float, help="simulated s (default: the trajectory's)")
    p.add_argument("--rate", type=float, default=1000.0, help="Hz (1000)")
    p.add_argument("--repeat", type=int, default=3, help="timing runs of 60 s (3; best kept)")
    p.add_argument("--json", help="also write the figures here")
    args = p.parse_args()

    if args.trajectory:
        ref, label = load_reference(args.trajectory), args.trajectory
    else:
        ref, label = LissajousReference(duration=60.0), "Lissajous 60 s (control/reference.py)"
    duration = args.duration or ref.duration
    print(
        f"reference: {label}, duration {ref.duration:.1f} s, simulated {duration:.1f} s "
        f"at {args.rate:g} Hz"
    )
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.2f} at start"
    )

    rows = []
    for name in ("prescribed", "baseline"):
        for dist in (False, True):
            res = simulate(
                make_controller(name),
                ref,
                duration_s=duration,
                rate_hz=args.rate,
                disturbance=PaperDisturbance() if dist else None,
            )
            m = res.metrics()
            m["message"] = res.message
            rows.append((name, dist, m))
    head = f"{'controller':<11}{'dist':<6}" + "".join(f"{h:>19}" for _, h, _ in COLUMNS)
    print(head)
    for name, dist, m in rows:
        cells = "".join(f"{_fmt(f, m[k]):>19}" for k, _, f in COLUMNS)
        print(f"{name:<11}{'on' if dist else 'off':<6}{cells}")
        if m["message"]:
            print(f"{'':<17}({m['message']})")

    # wall time of the simulation loop for 60 s at the rate, best of --repeat
    timing = {}
    smooth = LissajousReference(duration=60.0)
    for name in ("prescribed", "baseline"):
        walls = []
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            res = simulate(make_controller(name), smooth, duration_s=60.0, rate_hz=args.rate)
            walls.append((res.wall_time_s, time.perf_counter() - t0, time.process_time() - c0))
        loop, total, cpu = min(walls)
        timing[name] = {"loop_s": loop, "total_s": total, "cpu_s": cpu}
        print(
            f"wall time, 60 s at {args.rate:g} Hz, {name}: {loop:.2f} s loop, {total:.2f} s "
            f"with reference sampling and result arrays, {cpu:.2f} s CPU (best of "
            f"{args.repeat}; {1e6 * loop / (60.0 * args.rate):.1f} us/step)"
        )
    print(f"load average at end {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            out = {
                "reference": label,
                "runs": [{"controller": n, "disturbance": d, **m} for n, d, m in rows],
                "timing": timing,
            }
            json.dump(out, fh, indent=1, default=str)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
