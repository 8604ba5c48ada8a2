"""Strict JSON text: what every JSON file the project writes goes through.

Python's ``json`` writes ``NaN`` and ``Infinity``, which are not JSON, and cannot write
numpy scalars. :func:`json_safe` turns non-finite floats into ``null`` and numpy scalars
into Python numbers; :func:`strict_json` is the text (indent 1, a final newline).
"""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ["json_safe", "strict_json"]


def json_safe(obj: Any) -> Any:
    """Replace non-finite floats by None and numpy scalars by Python ones (strict JSON)."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item) and not isinstance(obj, str | bytes):
        try:
            obj = obj.item()
        except (TypeError, ValueError):
            pass
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def strict_json(data: Any) -> str:
    """``data`` as strict JSON text: :func:`json_safe`, indent 1, a final newline."""
    return json.dumps(json_safe(data), indent=1, allow_nan=False) + "\n"
