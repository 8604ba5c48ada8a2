"""How the default world seed of ``dense250`` was chosen (docs/world.md).

For world seeds 0..N-1 of the 250-cylinder generator, this script reports whether the
straight start-goal segment is blocked and the best path length that OMPL's
InformedRRTstar finds in a long run (best of several planner runs), relative to the
straight line. The default seed is the smallest seed whose straight segment is blocked
and whose best path is at least ``--min-detour`` (default 3 %) longer than the straight
line: a world that needs a real detour. Result (5 s x 3 runs per seed, 30 seeds): every
seed blocks the straight line; best/straight ranged 1.010-1.067 (median about 1.03);
seed 6 (1.044) is the first at or above 1.03, so ``dense250`` is seed 6.

Usage: ``python benchmarks/choose_default_seed.py [--seeds 30] [--time 5] [--runs 3]``
Each (seed, run) is a separate process so OMPL's RNG can be seeded per run.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor


def _one(args: tuple[int, int, float, int, int]) -> tuple[int, int, float | None]:
    seed, run, time_s, n, dim = args
    code = f"""
import json
from uavbench.benchmark.world import generate_world
from uavbench.planning import plan_once
w = generate_world({seed}, {n}, {dim})
r = plan_once(w, "InformedRRTstar", {time_s}, planner_seed={run + 1})
print(json.dumps(r.length_m if r.solved else None))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return seed, run, json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--time", type=float, default=5.0)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--min-detour", type=float, default=0.03)
    ap.add_argument("--dim", type=int, choices=(2, 3), default=3)
    ap.add_argument("--cylinders", type=int, default=None, help="default: 250 (3-D), 60 (2-D)")
    a = ap.parse_args()

    from uavbench.benchmark.collision import ExactChecker
    from uavbench.benchmark.world import generate_world

    n = a.cylinders if a.cylinders is not None else (250 if a.dim == 3 else 60)
    blocked = {}
    for s in range(a.seeds):
        w = generate_world(s, n, a.dim)
        blocked[s] = not ExactChecker(w).segment_valid(w.start, w.goal)
    jobs = [(s, r, a.time, n, a.dim) for s in range(a.seeds) for r in range(a.runs)]
    best: dict[int, float] = {}
    with ProcessPoolExecutor(a.workers) as ex:
        for s, _r, length in ex.map(_one, jobs):
            if length is not None:
                best[s] = min(best.get(s, float("inf")), length)
    straight = generate_world(0, n, a.dim).straight_line_m
    chosen = None
    rows = []
    for s in range(a.seeds):
        ratio = best.get(s, float("nan")) / straight
        rows.append({"seed": s, "blocked": blocked[s], "best_m": best.get(s), "ratio": ratio})
        print(
            f"seed {s:3d}  blocked={blocked[s]!s:5}  best={best.get(s, float('nan')):8.3f} m"
            f"  ratio={ratio:.4f}"
        )
        if chosen is None and blocked[s] and ratio >= 1 + a.min_detour:
            chosen = s
    print(json.dumps({"chosen_seed": chosen, "rule": f"blocked and ratio >= {1 + a.min_detour}"}))


if __name__ == "__main__":
    main()
