"""Error and warning types shared by every layer.

Every bad-input error derives from :class:`AuvModelError`; the CLI catches that one class
and exits 1, so a new error type can never leak as a traceback.  Each subclass also derives
from the builtin it resembles (``ParseError`` is a ``ValueError``) so that library users can
catch what they already know.  All fields go to ``super().__init__`` so that errors pickle
across process boundaries (batch runs use process pools).
"""
from __future__ import annotations

import os
from pathlib import Path

#: The most of a file's line a message quotes: a short, printable excerpt, never a whole
#: line of an arbitrary file (which may be binary, huge, or hold secrets).
EXCERPT_CHARS = 80
_SYSTEM_ROOTS = ("/proc", "/sys")


def is_system_path(path: str | Path) -> bool:
    """Whether a path is (or resolves to) a kernel pseudo-file under /proc or /sys."""
    try:
        real = os.path.realpath(path)
    except (OSError, ValueError):
        real = str(path)
    return any(p == root or p.startswith(root + "/")
               for p in (os.path.abspath(str(path)), real) for root in _SYSTEM_ROOTS)


def excerpt(text: str, limit: int = EXCERPT_CHARS) -> str:
    """At most ``limit`` printable characters of ``text``: control characters (terminal
    escapes, NULs) shown as ``\\xNN``, the rest cut with an ellipsis."""
    text = text.rstrip("\r\n")
    out, used = [], 0
    for k, ch in enumerate(text):
        piece = ch if ch.isprintable() or ch == "\t" else f"\\x{ord(ch) & 0xff:02x}"
        if used + len(piece) > limit:
            return "".join(out) + " ..."
        out.append(piece)
        used += len(piece)
    return "".join(out)


def _printable(text: str) -> str:
    """``text`` with control characters (a NUL or a terminal escape quoted from a file)
    shown as ``\\xNN``; newlines and tabs kept."""
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() or ch in "\n\t" else f"\\x{ord(ch) & 0xff:02x}"
                   for ch in text)


class AuvModelError(Exception):
    """Base of every bad-input error: ``path:line: what is wrong; what to do``.

    ``text`` (the offending line) is kept as a short printable excerpt, and dropped for a
    file under /proc or /sys.
    """

    def __init__(self, message: str, path: str | Path | None = None, line: int | None = None,
                 text: str | None = None, hint: str | None = None):
        if text is not None:
            text = None if path is not None and is_system_path(path) else excerpt(str(text))
        message = _printable(str(message))
        super().__init__(message, path, line, text, hint)
        self.message = message
        self.path = None if path is None else str(path)
        self.line = line
        self.text = text
        self.hint = hint

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = f"{self.path}:{self.line}: " if self.line is not None else f"{self.path}: "
        msg = f"{where}{self.message}"
        if self.hint:
            msg += f"; {self.hint}"
        if self.text is not None:
            msg += f"\n    {self.text.rstrip()}"
        return msg


class ParseError(AuvModelError, ValueError):
    """A file could not be read as the format it claims to be."""


class FormatDetectionError(AuvModelError, ValueError):
    """No registered format (or more than one) matches a file."""


class UnitError(AuvModelError, ValueError):
    """A unit is unknown, missing, or of the wrong dimension."""


class ConventionError(AuvModelError, ValueError):
    """Signs, axes, reference points or densities disagree and cannot be converted."""


class FitError(AuvModelError, ValueError):
    """The data cannot support the requested fit (too few points, wrong signs, ...)."""


class ConvergenceError(AuvModelError, ValueError):
    """A CFD run has not converged and was not forced."""


class SpecError(AuvModelError, ValueError):
    """A vehicle spec is malformed or inconsistent."""


class AuvModelWarning(UserWarning):
    """Base of the numerical doubts the tool reports without stopping."""


class FitWarning(AuvModelWarning):
    """A fit is questionable: a dropped term, directions that disagree, few points."""


class ConvergenceWarning(AuvModelWarning):
    """A run was used although a convergence check did not pass (forced or flagged)."""


class AssumptionWarning(AuvModelWarning):
    """A value was assumed because the input did not state it; it is recorded in provenance."""


class MatrixWarning(AuvModelWarning):
    """A mass-like matrix is asymmetric beyond the threshold or not positive definite."""


class DisagreementWarning(AuvModelWarning):
    """The sources of one quantity disagree beyond their own uncertainty (a heterogeneity
    test flagged them); the merged nominal matches none of them well."""
