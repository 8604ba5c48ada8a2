"""Worlds, collision checking, OMPL problem setup, benchmark running and reporting."""

from .collision import CollisionChecker, ExactChecker, FCLChecker, make_checker
from .world import (
    Cylinder,
    CylinderWorld,
    WorldError,
    default_world,
    generate_world,
    load_world,
    resolve_world,
    save_world,
)

__all__ = [
    "CollisionChecker",
    "Cylinder",
    "CylinderWorld",
    "ExactChecker",
    "FCLChecker",
    "WorldError",
    "default_world",
    "generate_world",
    "load_world",
    "make_checker",
    "resolve_world",
    "save_world",
]
