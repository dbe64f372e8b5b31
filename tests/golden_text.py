"""Exact-text goldens that hold on any machine.

A golden file is split, line by line, into numbers and the text between them (the way
capytaine's ``compare_wamit_files`` compares WAMIT files): the text must match exactly, the
numbers within a stated tolerance.  The last digits of least-squares and matrix-inverse
results differ between BLAS builds and CPUs (seen: 0.45117763975154646 against
0.45117763975154407, a relative 5e-15), so 17-digit float text that matches on one machine
fails on the next; ``RTOL`` leaves five orders of magnitude for that and still catches any
change a reader of the output could see (a change in the 4th significant figure is 1e-4).

In YAML an integer and a float are different types, so there a number must also keep its
kind (``5`` is not ``5.0``).  A YAML emitter folds a long flow collection (``[...]``,
``{...}``) onto the next line where it reaches the line width; a number one digit longer
moves the fold, so folded lines are joined before the comparison (the fold is layout, not
content) and the line numbers reported are those of the first physical line.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

RTOL = 1e-9          # relative tolerance on every number
ATOL = 1e-12         # absolute tolerance, for results that are zero up to rounding

# A number token: not part of a word, a version string or a hash (``table7``, ``0.1.0``,
# ``4f1a66bf``), optionally signed, with an optional exponent.
NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w.])")

HINT = "if the change is intended, run `make goldens` and review the diff"


def _is_float(token: str) -> bool:
    return any(c in token for c in ".eE")


def _flow_depth(line: str, depth: int, quote: str | None) -> tuple[int, str | None]:
    """The YAML flow-bracket depth and open quote after ``line``, given those before it.
    Quotes open only where a scalar starts; a comment ends the line."""
    i, prev = 0, " "
    while i < len(line):
        c = line[i]
        if quote == "'":
            if c == "'":
                if line[i + 1:i + 2] == "'":      # '' is an escaped quote
                    i += 1
                else:
                    quote = None
        elif quote == '"':
            if c == "\\":
                i += 1
            elif c == '"':
                quote = None
        elif c in "'\"" and prev in " [{,:":
            quote = c
        elif c == "#" and prev == " ":
            break
        elif c in "[{":
            depth += 1
        elif c in "]}":
            depth = max(depth - 1, 0)
        prev = c
        i += 1
    return depth, quote


def _logical_lines(text: str, yaml: bool) -> list[tuple[int, str]]:
    """(first physical line number, line) for each line; YAML folds joined."""
    physical = text.split("\n")
    if physical[-1] == "":                # the final newline (compared on its own)
        physical.pop()
    if not yaml:
        return list(enumerate(physical, start=1))
    out: list[tuple[int, str]] = []
    depth, quote = 0, None
    for number, line in enumerate(physical, start=1):
        if out and (depth > 0 or quote):
            first, joined = out[-1]
            piece = line.lstrip(" ")
            sep = "" if joined.endswith(("[", "{")) else " "    # the fold replaced a space
            out[-1] = (first, joined + sep + piece if piece else joined)
            scan = piece
        else:
            out.append((number, line))
            scan = line
        depth, quote = _flow_depth(scan, depth, quote)
    return out


def _line_difference(got: str, expected: str, rtol: float, atol: float,
                     yaml: bool) -> str | None:
    """What differs between two lines, or None when they match."""
    g, e = NUMBER.split(got), NUMBER.split(expected)
    gn, en = NUMBER.findall(got), NUMBER.findall(expected)
    if len(gn) != len(en):
        return f"{len(en)} numbers expected, {len(gn)} found"
    for k, (gt, et) in enumerate(zip(g, e)):
        if gt != et:
            return f"text {et!r} expected, {gt!r} found"
        if k < len(en):
            a, b = float(gn[k]), float(en[k])
            if not math.isclose(a, b, rel_tol=rtol, abs_tol=atol):
                return (f"number {en[k]} expected, {gn[k]} found (relative difference "
                        f"{abs(a - b) / max(abs(b), 1e-300):.3g}; rtol={rtol:g}, atol={atol:g})")
            if yaml and _is_float(gn[k]) != _is_float(en[k]):
                return f"number {en[k]} expected, {gn[k]} found (integer and float differ)"
    return None


def text_difference(got: str, expected: str, *, rtol: float = RTOL, atol: float = ATOL,
                    yaml: bool = False, name: str = "golden") -> str | None:
    """A message naming the first line where ``got`` differs from ``expected`` (the text
    between numbers exactly, the numbers within rtol/atol), or None when they match."""
    gl, el = _logical_lines(got, yaml), _logical_lines(expected, yaml)
    for (gno, gline), (eno, eline) in zip(gl, el):
        why = _line_difference(gline, eline, rtol, atol, yaml)
        if why:
            where = f"{name} line {eno}" + (f" (generated line {gno})" if gno != eno else "")
            return (f"{where}: {why}\n  expected: {eline}\n  got:      {gline}\n{HINT}")
    if len(gl) != len(el):
        longer, which = (el, "expected") if len(el) > len(gl) else (gl, "got")
        eno, extra = longer[min(len(gl), len(el))]
        return (f"{name}: {len(el)} lines expected, {len(gl)} generated; first extra line "
                f"({which}, line {eno}): {extra!r}\n{HINT}")
    if got.endswith("\n") != expected.endswith("\n"):
        return f"{name}: the final newline " + ("is missing" if expected.endswith("\n")
                                                 else "was not expected") + f"\n{HINT}"
    return None


def assert_matches_golden(got: str, golden: Path, *, rtol: float = RTOL,
                          atol: float = ATOL) -> None:
    """Compare generated text with a file under tests/goldens (YAML rules for .yaml)."""
    expected = Path(golden).read_text(encoding="utf-8")
    why = text_difference(got, expected, rtol=rtol, atol=atol,
                          yaml=Path(golden).suffix in (".yaml", ".yml"), name=Path(golden).name)
    assert why is None, why
