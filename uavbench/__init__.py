"""uavbench: an OMPL benchmark suite for sampling-based UAV planners in dense cylinder fields."""

__version__ = "0.1.0"
