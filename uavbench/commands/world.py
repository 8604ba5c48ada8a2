"""``uavbench world``: write a generated world to JSON."""

from __future__ import annotations

import argparse

from ..errors import InputError, input_phase
from ._common import check_writable, nonneg_int, seed_int

HELP = "generate a dense-cylinder world (seeded) and write it as JSON"


def _size(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y[,Z] in metres, got {text!r}") from None


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=seed_int, default=None, help="world seed (default: dense250's)")
    p.add_argument(
        "--cylinders",
        type=nonneg_int,
        help="number of cylinders (3-D 250, 2-D 60; at most 100000)",
    )
    p.add_argument("--dim", type=int, choices=(2, 3), default=3)
    p.add_argument(
        "--size",
        type=_size,
        metavar="X,Y[,Z]",
        help="extent of the box, m (default 100,100,30 in 3-D, 30,30 in 2-D); start and "
        "goal keep their place relative to it",
    )
    p.add_argument("--out", required=True, help="output JSON file")


def run(args: argparse.Namespace) -> int:
    from ..benchmark.world import (
        DEFAULT_2D_SEED,
        DEFAULT_3D_SEED,
        default_world,
        generate_world,
        save_world,
    )

    with input_phase():
        out = check_writable(args.out)
        if args.size is not None and len(args.size) != args.dim:
            raise InputError(f"--size: needs {args.dim} extents for --dim {args.dim}")
        if args.seed is None and args.cylinders is None and args.size is None:
            world = default_world("dense2d" if args.dim == 2 else "dense250")
        else:
            seed = args.seed
            if seed is None:
                seed = DEFAULT_2D_SEED if args.dim == 2 else DEFAULT_3D_SEED
            world = generate_world(seed, args.cylinders, args.dim, size=args.size)
    out.parent.mkdir(parents=True, exist_ok=True)
    save_world(world, out)
    print(f"wrote {out} ({world.name}: {len(world.cylinders)} cylinders, {world.dim}-D)")
    return 0
