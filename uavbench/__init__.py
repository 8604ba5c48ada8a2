"""uavbench: an OMPL benchmark suite for sampling-based UAV planners in dense cylinder fields."""

from pathlib import Path as _Path

__version__ = "0.1.0"

# The rooms (planners/, benchmark/, trajectory/, control/, core/) sit beside this folder in a
# source checkout and are installed inside it. When a checkout is imported directly (its
# root on PYTHONPATH, no install mapping the rooms), look for them beside it as well.
_here = _Path(__file__).resolve().parent
_root = _here.parent
if not (_here / "planners").is_dir() and (_root / "planners" / "registry.py").is_file():
    __path__.append(str(_root))
