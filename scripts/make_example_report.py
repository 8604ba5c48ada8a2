"""Regenerate the committed example report: ``uavbench run`` (quick preset) into
``reports/example``, then drop what is large and reproducible (per-step CSVs, OMPL
logs) and write its HTML pages with linked instead of inline figures, so the folder
stays small. Usage: ``python scripts/make_example_report.py``.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "example"
#: large and reproducible, or the (empty) lock files of the writer that made the folder
DROP = ("**/track.csv", "trajectory/traj.csv", "**/.lock")


def main() -> int:
    if OUT.exists():
        shutil.rmtree(OUT)
    # a relative --out: the recorded command line holds no path of this machine
    out = str(OUT.relative_to(ROOT))
    code = subprocess.call([sys.executable, "-m", "uavbench", "run", "--out", out], cwd=ROOT)
    for pattern in DROP:
        for p in OUT.glob(pattern):
            p.unlink()
    # the OMPL logs (benchmark.db holds the same runs; `uavbench bench` writes them anew)
    shutil.rmtree(OUT / "bench" / "logs", ignore_errors=True)
    from uavbench.benchmark.report import write_report
    from uavbench.index import write_index

    bench = OUT / "bench"
    write_report(
        bench / "benchmark.db", bench / "report", config=bench / "config.json", embed_images=False
    )
    write_index(OUT, embed_images=False)
    total = sum(p.stat().st_size for p in OUT.rglob("*") if p.is_file())
    print(f"example report: {OUT} ({total / 1e6:.1f} MB)")
    return code


if __name__ == "__main__":
    sys.exit(main())
