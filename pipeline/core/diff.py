"""Compare two vehicle specs number by number, ignoring where and when they were made.

Two specs built from the same inputs by different runs (another machine, another day,
another checkout) should agree in every coefficient; they will differ in their provenance.
:func:`diff_specs` walks both mapping trees together and reports every leaf that differs:

* numbers (int or float, not bool) are compared with a tolerance,
  ``|a - b| <= atol + rtol * max(|a|, |b|)``; NaN equals NaN, an infinity equals only the
  same infinity; a difference within the tolerance is reported but is not drift;
* lists are compared elementwise (a different length is a structural difference);
* any other value (text, null, bool) must be equal;
* a key present in one spec only, or a value of another kind (a number against a text or a
  mapping), is a structural difference and always counts as drift.

Keys named in :data:`IGNORED_KEYS` are skipped wherever they occur in the tree.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

#: Keys skipped at every depth of the tree: they record how, where and when a spec was made,
#: not what it says about the vehicle.
#:
#: * ``provenance`` -- the commands run and the assumptions made;
#: * ``tool`` -- the name and version of the tool that wrote the spec;
#: * ``inputs`` -- the lists of input files (paths and sha256 hashes) of every source;
#: * ``at`` -- time stamps;
#: * ``path``, ``file`` -- file names, which differ between machines and checkouts;
#: * ``sha256`` -- content hashes of input files;
#: * ``command`` -- the command line that wrote a block.
IGNORED_KEYS: frozenset[str] = frozenset(
    {"provenance", "tool", "inputs", "at", "path", "file", "sha256", "command"})

#: Kinds of :class:`Difference`.
NUMBER, VALUE, TYPE, LENGTH, ONLY_A, ONLY_B = (
    "number", "value", "type", "length", "only-in-a", "only-in-b")
STRUCTURAL = frozenset({TYPE, LENGTH, ONLY_A, ONLY_B})

_MISSING = object()


@dataclass(frozen=True)
class Difference:
    """One differing leaf: its key path, the two values, and whether it is drift.

    ``a`` or ``b`` is ``None`` for a key missing on that side (``kind`` says which).
    """
    path: str
    a: Any
    b: Any
    kind: str
    beyond_tolerance: bool

    def as_dict(self) -> dict:
        return {"path": self.path, "a": self.a, "b": self.b, "kind": self.kind,
                "beyond_tolerance": self.beyond_tolerance}

    def line(self) -> str:
        mark = "DRIFT" if self.beyond_tolerance else "ok   "
        if self.kind == ONLY_A:
            return f"{mark} {self.path}: only in a ({_short(self.a)})"
        if self.kind == ONLY_B:
            return f"{mark} {self.path}: only in b ({_short(self.b)})"
        text = f"{mark} {self.path}: {_short(self.a)} -> {_short(self.b)}"
        if self.kind == NUMBER:
            rel = _relative(self.a, self.b)
            if rel is not None:
                text += f" (relative {rel:.3g})"
        elif self.kind != VALUE:
            text += f" ({self.kind})"
        return text


@dataclass(frozen=True)
class SpecDiff:
    """The result of :func:`diff_specs`."""
    differences: tuple[Difference, ...]
    rtol: float
    atol: float
    ignored: frozenset[str] = field(default=IGNORED_KEYS)

    @property
    def drift(self) -> bool:
        """True when any difference is beyond the tolerance or structural."""
        return any(d.beyond_tolerance for d in self.differences)

    @property
    def beyond(self) -> tuple[Difference, ...]:
        return tuple(d for d in self.differences if d.beyond_tolerance)

    def as_dict(self) -> dict:
        return {"drift": self.drift, "rtol": self.rtol, "atol": self.atol,
                "ignored": sorted(self.ignored),
                "differences": [d.as_dict() for d in self.differences]}

    def as_text(self) -> str:
        """Plain text for a terminal or a CI log: a summary line, then one line per
        difference (``DRIFT`` beyond the tolerance, ``ok`` within)."""
        n_beyond = len(self.beyond)
        n_within = len(self.differences) - n_beyond
        tol = f"rtol {self.rtol:g}, atol {self.atol:g}"
        if not self.differences:
            head = f"specs agree ({tol}; ignoring {', '.join(sorted(self.ignored))})"
            return head + "\n"
        if n_beyond:
            head = (f"specs drift: {n_beyond} difference{'s' * (n_beyond != 1)} beyond "
                    f"tolerance, {n_within} within ({tol})")
        else:
            head = f"specs agree within tolerance: {n_within} small differences ({tol})"
        lines = [head] + ["  " + d.line() for d in self.differences]
        return "\n".join(lines) + "\n"

    as_block = as_text          # the earlier name


def diff_specs(a: dict, b: dict, rtol: float = 1e-9, atol: float = 0.0) -> SpecDiff:
    """Compare spec ``a`` with spec ``b`` (see the module docstring for the rules)."""
    if rtol < 0 or atol < 0:
        raise ValueError("rtol and atol must be non-negative")
    out: list[Difference] = []
    _walk(a, b, "", out, rtol, atol)
    return SpecDiff(tuple(out), rtol, atol)


# --- the walk --------------------------------------------------------------------------

def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _kind_of(v) -> str:
    if isinstance(v, dict):
        return "mapping"
    if isinstance(v, (list, tuple)):
        return "list"
    if _is_number(v):
        return "number"
    return "value"


def _join(prefix: str, key) -> str:
    return f"{prefix}.{key}" if prefix else str(key)


def _walk(a, b, path: str, out: list, rtol: float, atol: float) -> None:
    ka, kb = _kind_of(a), _kind_of(b)
    if ka != kb:
        out.append(Difference(path, a, b, TYPE, True))
    elif ka == "mapping":
        for key in list(a) + [k for k in b if k not in a]:
            if str(key) in IGNORED_KEYS:
                continue
            va, vb = a.get(key, _MISSING), b.get(key, _MISSING)
            sub = _join(path, key)
            if va is _MISSING:
                out.append(Difference(sub, None, vb, ONLY_B, True))
            elif vb is _MISSING:
                out.append(Difference(sub, va, None, ONLY_A, True))
            else:
                _walk(va, vb, sub, out, rtol, atol)
    elif ka == "list":
        if len(a) != len(b):
            out.append(Difference(path, list(a), list(b), LENGTH, True))
            return
        for i, (va, vb) in enumerate(zip(a, b)):
            _walk(va, vb, f"{path}[{i}]", out, rtol, atol)
    elif ka == "number":
        if _same_number(a, b):
            return
        out.append(Difference(path, a, b, NUMBER, not _close(a, b, rtol, atol)))
    elif a != b or type(a) is not type(b):
        out.append(Difference(path, a, b, VALUE, True))


def _same_number(a, b) -> bool:
    fa, fb = float(a), float(b)
    if math.isnan(fa) or math.isnan(fb):
        return math.isnan(fa) and math.isnan(fb)
    return a == b


def _close(a, b, rtol: float, atol: float) -> bool:
    fa, fb = float(a), float(b)
    if math.isnan(fa) or math.isnan(fb) or math.isinf(fa) or math.isinf(fb):
        return _same_number(fa, fb)
    return abs(fa - fb) <= atol + rtol * max(abs(fa), abs(fb))


def _relative(a, b) -> float | None:
    try:
        fa, fb = float(a), float(b)
    except (TypeError, ValueError):
        return None
    scale = max(abs(fa), abs(fb))
    if not math.isfinite(fa - fb) or scale == 0:
        return None
    return abs(fa - fb) / scale


def _short(v, limit: int = 60) -> str:
    text = repr(v)
    return text if len(text) <= limit else text[:limit - 3] + "..."
