"""Hold an output folder's writer lock for a while (a second writer's view of it).

Usage: ``python tests/scripts/hold_lock.py FOLDER SECONDS``; prints ``held`` once locked.
"""

from __future__ import annotations

import sys
import time

from uavbench.benchmark.lock import output_lock

if __name__ == "__main__":
    with output_lock(sys.argv[1], command=["holder-of-the-folder"]):
        print("held", flush=True)
        time.sleep(float(sys.argv[2]))
