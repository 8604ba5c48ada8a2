"""The one error type the CLI turns into exit code 2."""

from __future__ import annotations

import json
import tomllib
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["InputError", "input_phase"]


class InputError(Exception):
    """Bad user input (world, config, planner name, times, paths): one line, exit 2."""


@contextmanager
def input_phase() -> Iterator[None]:
    """Turn validation errors raised while reading user input into :class:`InputError`.

    Rooms raise ``ValueError`` subclasses that name the field (``WorldError``,
    ``UnknownPlannerError``, ...); file problems raise ``OSError``.
    """
    try:
        yield
    except InputError:
        raise
    except (ValueError, OSError, KeyError, json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        msg = str(exc) if not isinstance(exc, KeyError) else f"missing key {exc}"
        raise InputError(msg.splitlines()[0] if msg else type(exc).__name__) from None
