"""Small checks for the hand-written YAML inputs (sweep files, published fits)."""
from __future__ import annotations

import math
from typing import Any

from .errors import ParseError
from .plausibility import LARGEST
from .records import DOFS
from .yamlfile import Located


def short(value: Any, limit: int = 40) -> str:
    """A value as a message quotes it: its repr, cut to ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 4] + " ..."


def number(doc: Located, value: Any, *keys, positive: bool = False, optional: bool = False):
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise doc.error(f"'{'.'.join(map(str, keys))}' must be a finite number, not "
                        f"{short(value)}", *keys)
    if abs(value) > LARGEST:         # a damaged value: its squares overflow to inf and nan
        raise doc.error(f"'{'.'.join(map(str, keys))}' = {short(value)} is beyond any "
                        f"physical value (at most {LARGEST:.0e})", *keys,
                        hint="repair the value")
    if positive and value <= 0:
        raise doc.error(f"'{'.'.join(map(str, keys))}' must be positive", *keys)
    return float(value)


def numbers(doc: Located, value: Any, *keys, length: int | None = None,
            optional: bool = False) -> tuple[float, ...] | None:
    """A list of finite numbers (of ``length`` when given)."""
    if value is None and optional:
        return None
    name = ".".join(map(str, keys))
    if not isinstance(value, list) or (length is not None and len(value) != length):
        size = f"{length} " if length is not None else ""
        raise doc.error(f"'{name}' must be a list of {size}numbers, not {short(value)}", *keys)
    return tuple(number(doc, v, *keys, i) for i, v in enumerate(value))


def dof(doc: Located, value: Any, *keys) -> str:
    if value not in DOFS:
        raise doc.error(f"unknown DOF {value!r}", *keys, hint=f"use one of {', '.join(DOFS)}")
    return value


def mapping(doc: Located, value: Any, *keys, allowed: set[str] | None = None) -> dict:
    if not isinstance(value, dict):
        raise doc.error(f"'{'.'.join(map(str, keys)) or 'the file'}' must be a mapping", *keys)
    if allowed is not None:
        for k in value:
            if k not in allowed:
                raise doc.error(f"unknown key '{k}'", *keys, k,
                                hint=f"allowed keys: {', '.join(sorted(allowed))}")
    return value


def version(doc: Located, key: str, supported: int = 1) -> None:
    data = doc.data
    if not isinstance(data, dict) or key not in data:
        raise ParseError(f"not an auvmodel file: the key '{key}' is missing", doc.path, 1,
                         hint=f"start the file with '{key}: {supported}'")
    if data[key] != supported:
        raise doc.error(f"{key} version {data[key]!r} is not supported (only {supported})", key)
