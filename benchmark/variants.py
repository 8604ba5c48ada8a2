"""Planner variants and parameter sweeps.

A *variant* is a planner name with parameters in brackets, ``BDIPRRTstar[k_e=1.5,shell_p=0.9]``.
Its label is its name in the logs and the database, so one experiment holds several
configurations of one planner (ablations, sensitivity sweeps). Three ways to write many:

- a list, split only on top-level commas (:func:`split_planner_list`):
  ``BDIPRRTstar[k_e=1.5,shell_p=0.9],RRTConnect`` is two planners;
- a range ``k=a:b:step`` inside the brackets: the values ``a + i*step`` for ``i = 0, 1, ...``
  up to ``b`` inclusive, computed in decimal arithmetic from the text as written, so
  ``k_e=1.1:1.5:0.2`` gives ``1.1, 1.3, 1.5`` (never ``1.2999999999999998``); integers
  when ``a``, ``b`` and ``step`` are all integers. Several ranges in one label give their
  cartesian product;
- a grid table in a TOML config (``[sweep.NAME]``, each key a list of values, a range
  string ``"a:b:step"`` or one fixed value), expanded by :func:`expand_variants` into the
  cartesian product, appended to ``planners``::

      [sweep.BDIPRRTstar]
      k_e = [1.1, 1.3, 1.5]
      shell_p = "0.5:0.9:0.2"
      anytime = true          # fixed: in every label

  gives 9 variants, ``BDIPRRTstar[k_e=1.1,shell_p=0.5,anytime=true]``, ...

Labels are stable and readable: keys in the order written, the last key varying fastest,
numbers printed minimally (``1.3``, ``10``, ``0.001``). One sweep expands to at most
:data:`MAX_VARIANTS` planner configurations (more is almost always a mistyped step; split
such a study into several sweeps).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping
from decimal import Decimal, InvalidOperation
from typing import Any

__all__ = [
    "MAX_VARIANTS",
    "VariantError",
    "expand_range",
    "expand_variants",
    "format_value",
    "split_planner_list",
    "split_variant",
    "variant_label",
]

#: Most planner configurations one sweep may expand to (listed planners included).
MAX_VARIANTS = 256
#: Characters a parameter value may not contain (they delimit variants and lists).
_VALUE_FORBIDDEN = ",[]="


class VariantError(ValueError):
    """A malformed planner list, variant, range or sweep grid (names the offending text)."""


def split_planner_list(text: str) -> list[str]:
    """Split ``"A[k=1,j=2],B"`` on top-level commas only → ``["A[k=1,j=2]", "B"]``.

    Empty items (a trailing comma) are dropped.

    Raises
    ------
    VariantError
        Unbalanced brackets.
    """
    items: list[str] = []
    depth = 0
    start = 0
    for i, ch in enumerate(text):
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
            if depth < 0:
                raise VariantError(f"planners: unbalanced ']' in {text!r}")
        elif ch == "," and depth == 0:
            items.append(text[start:i])
            start = i + 1
    if depth != 0:
        raise VariantError(f"planners: unbalanced '[' in {text!r}")
    items.append(text[start:])
    return [item.strip() for item in items if item.strip()]


def split_variant(label: str) -> tuple[str, dict[str, str]]:
    """``"BDIPRRTstar[k_e=1.1,shell_p=0.9]"`` → ``("BDIPRRTstar", {"k_e": "1.1", ...})``.

    A label without brackets is a plain name with no parameters.

    Raises
    ------
    VariantError
        Malformed brackets, an item without ``=``, an empty key or a key given twice.
    """
    label = label.strip()
    if not label.endswith("]") or "[" not in label:
        if "[" in label or "]" in label:
            raise VariantError(f"planners: malformed variant {label!r} (expected Name[k=v,...])")
        return label, {}
    base, _, inner = label[:-1].partition("[")
    if not base.strip() or "[" in inner or "]" in inner:
        raise VariantError(f"planners: malformed variant {label!r} (expected Name[k=v,...])")
    params: dict[str, str] = {}
    for item in inner.split(","):
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise VariantError(f"planners: malformed variant {label!r} (expected Name[k=v,...])")
        if key in params:
            raise VariantError(f"planners: variant {label!r} sets {key!r} twice")
        params[key] = value.strip()
    return base.strip(), params


def format_value(value: Any) -> str:
    """A parameter value as it appears in a label: numbers minimal, booleans lower-case."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # the shortest text that reads back as the same float
    return str(value)


def variant_label(base: str, params: Mapping[str, Any]) -> str:
    """``base[k=v,...]`` with values through :func:`format_value` (``base`` if no params)."""
    if not params:
        return base
    return f"{base}[{','.join(f'{k}={format_value(v)}' for k, v in params.items())}]"


def _decimal(text: str, where: str) -> Decimal:
    try:
        d = Decimal(text.strip())
    except InvalidOperation:
        raise VariantError(f"{where}: {text.strip()!r} is not a number") from None
    if not d.is_finite():
        raise VariantError(f"{where}: {text!r} must be finite")
    return d


def _is_int_text(text: str) -> bool:
    try:
        int(text.strip())
    except ValueError:
        return False
    return True


def _range_count(text: str, where: str) -> tuple[Decimal, Decimal, int, bool]:
    parts = text.split(":")
    if len(parts) != 3:
        raise VariantError(f"{where}: range {text!r} must be a:b:step")
    a, b, step = (_decimal(p, where) for p in parts)
    if step <= 0:
        raise VariantError(f"{where}: range {text!r}: step must be > 0")
    if b < a:
        raise VariantError(f"{where}: range {text!r}: the end must be >= the start")
    count = int((b - a) // step) + 1
    return a, step, count, all(_is_int_text(p) for p in parts)


def expand_range(text: str, where: str = "range") -> list[int | float]:
    """The values of ``"a:b:step"``: ``a + i*step`` up to ``b`` inclusive.

    Computed in decimal arithmetic from the text, so every value is the decimal number a
    person would write (``"1.1:1.5:0.2"`` → ``[1.1, 1.3, 1.5]``); ``int`` when ``a``, ``b``
    and ``step`` are integers.

    Raises
    ------
    VariantError
        Not three finite numbers, ``step <= 0``, ``b < a``, or more than
        :data:`MAX_VARIANTS` values.
    """
    a, step, count, ints = _range_count(text, where)
    if count > MAX_VARIANTS:
        raise VariantError(
            f"{where}: range {text!r} has {count} values; at most {MAX_VARIANTS} in one sweep"
        )
    values = [a + i * step for i in range(count)]
    return [int(v) for v in values] if ints else [float(v) for v in values]


def _axis(key: str, value: Any, where: str) -> list[Any]:
    """The values of one grid key: a list, a range string, or one fixed value."""
    if isinstance(value, list):
        if not value:
            raise VariantError(f"{where}.{key}: the list of values is empty")
        vals = value
    elif isinstance(value, str) and ":" in value:
        vals = expand_range(value, f"{where}.{key}")
    else:
        vals = [value]
    for v in vals:
        if isinstance(v, dict | list):
            raise VariantError(f"{where}.{key}: values must be numbers, booleans or strings")
        if isinstance(v, float) and not math.isfinite(v):
            raise VariantError(f"{where}.{key}: {v!r} must be finite")
        text = format_value(v)
        if not text or any(c in text for c in _VALUE_FORBIDDEN):
            raise VariantError(f"{where}.{key}: value {text!r} may not be empty or hold , [ ] =")
    return vals


def _expand_label(label: str) -> list[str]:
    base, params = split_variant(label)
    if not any(":" in v for v in params.values()):
        return [label.strip()]
    axes: list[list[Any]] = []
    for key, value in params.items():
        if ":" in value:
            axes.append(expand_range(value, f"planners: {label!r} ({key})"))
        else:
            axes.append([value])
    return [
        variant_label(base, dict(zip(params, combo, strict=True)))
        for combo in _product(axes, label)
    ]


def _product(axes: list[list[Any]], what: str) -> Iterable[tuple[Any, ...]]:
    count = math.prod(len(a) for a in axes)
    if count > MAX_VARIANTS:
        raise VariantError(
            f"planners: {what} expands to {count} variants; at most {MAX_VARIANTS} in one sweep"
        )
    return itertools.product(*axes)


def expand_variants(
    labels: Iterable[str], grids: Mapping[str, Mapping[str, Any]] | None = None
) -> tuple[str, ...]:
    """Expand ranges in ``labels`` and append the variants of each grid.

    Parameters
    ----------
    labels : iterable of str
        Planner names or variants; a ``k=a:b:step`` value is a range (see the module
        docstring). Labels without a range are kept exactly as written.
    grids : mapping, optional
        ``{planner name: {key: list | "a:b:step" | value}}`` (the ``[sweep.NAME]`` tables),
        each expanded into the cartesian product of its keys' values.

    Returns
    -------
    tuple of str
        The labels in order: the expanded ``labels``, then each grid's variants.

    Raises
    ------
    VariantError
        A malformed label, range or grid, or more than :data:`MAX_VARIANTS` in all.
    """
    out: list[str] = []
    for label in labels:
        out.extend(_expand_label(label))
    for name, grid in (grids or {}).items():
        where = f"sweep.{name}"
        if not name or any(c in name for c in "[],= "):
            raise VariantError(f"{where}: a grid is keyed by a planner name (no brackets)")
        if not isinstance(grid, Mapping) or not grid:
            raise VariantError(f"{where}: must be a table of parameter values")
        keys = list(grid)
        axes = [_axis(k, grid[k], where) for k in keys]
        for combo in _product(axes, where):
            out.append(variant_label(name, dict(zip(keys, combo, strict=True))))
    if len(out) > MAX_VARIANTS:
        raise VariantError(
            f"planners: {len(out)} planner configurations; at most {MAX_VARIANTS} in one sweep"
        )
    return tuple(out)
