"""An example uavbench plug-in: :class:`ExampleRRT` (a planner) and :func:`stiff_geometric`
(a controller), declared as entry points in ``pyproject.toml``.

Importing this package imports nothing heavy: uavbench imports the modules the entry points
name only when a command asks for one of their names.
"""

__version__ = "0.1.0"
