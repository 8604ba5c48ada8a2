"""CLI subcommands; see :mod:`uavbench.cli`."""
