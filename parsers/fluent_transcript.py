"""ANSYS Fluent transcript (``.trn``): the scaled-residual table, for convergence status.

The residual header (``iter continuity x-velocity ... time/iter``) repeats every few
iterations; GUI journal lines, initialisation tables and flux reports are interleaved; each
row ends with the wall time per iteration (``h:mm:ss``) and the iterations left.  Format
facts: shared reference ``cfd_exports.md`` §2.3, checked against the corpus transcript.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .errors import ParseError
from .records import ResidualHistory
from .registry import register_format
from .table import parse_number
from .textfile import numbered_lines, read_text

_HEADER = re.compile(r"^\s*iter\s+\S")
_CONVERGED = re.compile(r"solution is converged", re.I)


def read_fluent_transcript(path: str | Path) -> ResidualHistory:
    """The residual table of a transcript (the one with ``continuity``, else the longest)."""
    text = read_text(path)
    tables: dict[tuple[str, ...], list[tuple[int, list[float]]]] = {}
    names: tuple[str, ...] | None = None
    converged_line = None
    for lineno, line in numbered_lines(text):
        if _HEADER.match(line):
            tokens = line.split()[1:]
            names = tuple(t for t in tokens if t != "time/iter")
            tables.setdefault(names, [])
            continue
        if _CONVERGED.search(line):
            converged_line = lineno
        if names is None:
            continue
        tokens = line.split()
        if not tokens or not tokens[0].isdigit() or len(tokens) < len(names) + 1:
            continue
        try:
            values = [parse_number(t) for t in tokens[1:len(names) + 1]]
        except ValueError:
            continue                  # a journal or report line that starts with a number
        tables[names].append((lineno, [float(tokens[0])] + values))
    if not any(tables.values()):
        raise ParseError("no residual table ('iter continuity ...') in the transcript", path,
                         1, hint="write the transcript with residual printing on")
    key = next((k for k in tables if "continuity" in k and tables[k]), None)
    if key is None:
        key = max(tables, key=lambda k: len(tables[k]))
    rows = tables[key]
    data = np.array([r[1] for r in rows], dtype=float)
    # restarts repeat iteration numbers: keep the last occurrence of each
    iters = data[:, 0]
    _, last = np.unique(iters[::-1], return_index=True)
    keep = np.sort(len(iters) - 1 - last)
    return ResidualHistory(str(path), "fluent-transcript", key, iters[keep], data[keep, 1:],
                           np.array([r[0] for r in rows])[keep], converged_line)


def _sniff(lines: list[str]) -> float:
    return 0.9 if any(_HEADER.match(line) and "continuity" in line for line in lines) else 0.0


register_format("fluent-transcript", (".trn",), read_fluent_transcript, _sniff,
                description="ANSYS Fluent transcript with the scaled-residual table",
                family="residuals")
