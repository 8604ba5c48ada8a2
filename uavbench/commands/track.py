"""``uavbench track``: fly a trajectory with a quadrotor controller and report the tracking."""

from __future__ import annotations

import argparse
import math

from ..errors import input_phase
from ._common import check_out_dir, positive_float

HELP = "track a traj.json with the prescribed-time or baseline controller (paper §4, Fig. 13)"


def pulse_duration(text: str) -> float:
    """``--disturbance-duration``: a positive number of seconds, or ``inf``/``persistent``."""
    if text.strip().lower() in ("inf", "persistent"):
        return math.inf
    return positive_float(text)


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ..control.disturbance import DEFAULT_PULSE_S, DEFAULT_START_S
    from ..flows import TrackParams

    d = TrackParams()  # every default is defined there, once
    from ..control.params import LIMITS
    from ..control.prescribed import PrescribedTimeController

    p.add_argument("--trajectory", required=True, metavar="FILE", help="traj.json to track")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--controller",
        default=d.controller,
        help="prescribed (default), baseline, an installed plug-in's name, or module:Class",
    )
    p.add_argument(
        "--disturbance",
        action=argparse.BooleanOptionalAction,
        default=d.disturbance,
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
        default=d.limits,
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
        "--rate",
        type=positive_float,
        default=d.rate_hz,
        metavar="HZ",
        help=f"control rate ({d.rate_hz:g})",
    )


def params_from_args(args: argparse.Namespace):
    """The flight of the command line (defaults: :class:`uavbench.flows.TrackParams`)."""
    from ..flows import TrackParams

    return TrackParams(
        controller=args.controller,
        disturbance=args.disturbance,
        disturbance_duration_s=args.disturbance_duration,
        limits=args.limits,
        feedforward=args.feedforward,
        duration_s=args.duration,
        rate_hz=args.rate,
    )


def run(args: argparse.Namespace) -> int:
    from .. import flows
    from ..control.reference import load_reference
    from ..control.simulate import TrackingStatus

    with input_phase():
        reference = load_reference(args.trajectory)
        out = check_out_dir(args.out)
        params = params_from_args(args)
        flows.check_flight(reference, params)
    result, metrics = flows.track(reference, params)
    flows.save_tracking(result, metrics, out, trajectory_file=args.trajectory)
    after = metrics["max_position_error_after_recovery_m"]
    after_txt = f", max {after:.3g} m from pulse end + T to the end" if after is not None else ""
    print(
        f"{result.controller} ({metrics['disturbance_label']}, limits {params.limits}): "
        f"{metrics['status']}"
        + (f" ({result.reason})" if result.reason else "")
        + f", RMSE {metrics['rmse_position_m']:.3g} m{after_txt}, "
        f"{metrics['steps']} steps in {metrics['wall_time_s']:.2f} s -> {out}"
    )
    return 0 if result.status is TrackingStatus.COMPLETED else 1
