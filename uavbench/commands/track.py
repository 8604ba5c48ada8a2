"""``uavbench track``: fly a trajectory with a quadrotor controller and report the tracking."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

from ..errors import InputError, input_phase
from ._common import positive_float, write_json

HELP = "track a traj.json with the prescribed-time or baseline controller (paper §4, Fig. 13)"

#: accepted --rate range, Hz: below, RK4 and the 40 rad/s loops are not resolved; above, the
#: run is needlessly long
RATE_RANGE_HZ = (100.0, 100_000.0)
#: largest number of steps a run may take
MAX_STEPS = 20_000_000


def pulse_duration(text: str) -> float:
    """``--disturbance-duration``: a positive number of seconds, or ``inf``/``persistent``."""
    if text.strip().lower() in ("inf", "persistent"):
        return math.inf
    return positive_float(text)


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ..control.disturbance import DEFAULT_PULSE_S, DEFAULT_START_S
    from ..control.params import LIMITS
    from ..control.prescribed import PrescribedTimeController

    p.add_argument("--trajectory", required=True, metavar="FILE", help="traj.json to track")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--controller",
        default="prescribed",
        help="prescribed (default), baseline, an installed plug-in's name, or module:Class",
    )
    p.add_argument(
        "--disturbance",
        action=argparse.BooleanOptionalAction,
        default=True,
        help=f"paper §4 disturbances from t = {DEFAULT_START_S:g} s (default on)",
    )
    p.add_argument(
        "--disturbance-duration",
        type=pulse_duration,
        default=DEFAULT_PULSE_S,
        metavar="S",
        help=f"how long the disturbance acts, s (default {DEFAULT_PULSE_S:g}: the paper's "
        "'instantaneous' disturbance read as a pulse; 'persistent' or 'inf': on to the end, "
        "a stress test)",
    )
    p.add_argument(
        "--limits",
        choices=LIMITS,
        default="none",
        help="actuator limits: none (the paper's model, default) or realistic "
        "(thrust-to-weight 2, tilt 45 deg)",
    )
    p.add_argument(
        "--feedforward",
        choices=PrescribedTimeController.FEEDFORWARD,
        help="prescribed controller's attitude-reference derivatives: model (the paper's, "
        "default) or measured (adds the measured specific force)",
    )
    p.add_argument(
        "--duration",
        type=positive_float,
        metavar="S",
        help="simulated time, s (default: the trajectory's duration)",
    )
    p.add_argument(
        "--rate", type=positive_float, default=1000.0, metavar="HZ", help="control rate (1000)"
    )


def _check_out_dir(path: str) -> Path:
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a directory")
    probe = out
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK):
        raise InputError(f"--out {out}: {probe} is not a writable directory")
    return out


def run(args: argparse.Namespace) -> int:
    from ..control.disturbance import DEFAULT_START_S, PaperDisturbance
    from ..control.params import with_limits
    from ..control.plotting import plot_tracking
    from ..control.reference import load_reference
    from ..control.registry import make_controller
    from ..control.simulate import TrackingStatus, simulate

    with input_phase():
        reference = load_reference(args.trajectory)
        out = _check_out_dir(args.out)
        lo, hi = RATE_RANGE_HZ
        if not lo <= args.rate <= hi:
            raise InputError(f"--rate {args.rate:g}: must be in [{lo:g}, {hi:g}] Hz")
        duration = args.duration if args.duration is not None else reference.duration
        if not math.isfinite(duration) or duration <= 0:
            raise InputError(f"--duration {duration}: must be positive")
        if duration * args.rate > MAX_STEPS:
            raise InputError(
                f"--duration {duration:g} s at --rate {args.rate:g} Hz exceeds {MAX_STEPS} steps"
            )
        params = with_limits(args.limits)
        options = {}
        if args.feedforward is not None:
            if args.controller != "prescribed":
                raise InputError(
                    f"--feedforward: only the prescribed controller has one, not {args.controller}"
                )
            options["feedforward"] = args.feedforward
        controller = make_controller(args.controller, params=params, **options)
        # the windows of the metrics are those of the configured disturbance, flown or not
        schedule = PaperDisturbance(DEFAULT_START_S, args.disturbance_duration)
    disturbance = schedule if args.disturbance else None
    result = simulate(
        controller,
        reference,
        params,
        duration_s=duration,
        rate_hz=args.rate,
        disturbance=disturbance,
        disturbance_window_s=(schedule.start_s, schedule.end_s),
    )
    out.mkdir(parents=True, exist_ok=True)
    csv = out / "track.csv"
    tmp = out / ".track.csv.tmp"
    result.to_pandas().to_csv(tmp, index=False, float_format="%.9g")
    os.replace(tmp, csv)
    metrics = result.metrics()
    metrics["limits_name"] = args.limits
    metrics["disturbance_label"] = schedule.label if args.disturbance else "off"
    metrics["trajectory"] = os.path.abspath(args.trajectory)
    write_json(out / "metrics.json", metrics)
    import matplotlib.pyplot as plt

    fig = plot_tracking(result, out / "tracking.png")
    plt.close(fig)
    after = metrics["max_position_error_after_recovery_m"]
    after_txt = f", max {after:.3g} m from pulse end + T to the end" if after is not None else ""
    print(
        f"{result.controller} ({metrics['disturbance_label']}, limits {args.limits}): "
        f"{metrics['status']}"
        + (f" ({result.reason})" if result.reason else "")
        + f", RMSE {metrics['rmse_position_m']:.3g} m{after_txt}, "
        f"{metrics['steps']} steps in {metrics['wall_time_s']:.2f} s -> {out}"
    )
    return 0 if result.status is TrackingStatus.COMPLETED else 1
