"""Bollard thrust of one propeller: command → thrust along its axis, forward and reverse.

CSV (``,``, ``;`` or tab), one row per command, the unit in the header; the command's own
unit, when written, is kept as text (it is the thruster's input, never converted)::

    # propeller: CISCREA horizontal thruster (synthetic)
    # dead_band: 25
    command (signal),forward (N),reverse (N)
    30,0.028,0.020
    40,0.249,0.176

``forward`` is the thrust magnitude at a positive command (along the thruster's direction),
``reverse`` the magnitude at the same command reversed (against it); also ``+`` / ``-``
(``thrust+ (N)``).  Commands are magnitudes ≥ 0 and increase down the file; an empty cell is
"not measured at this command"; a table may have one of the two columns only (a thruster
that does not reverse).  ``# dead_band: D`` (command units) says that below |command| = D
the propeller gives no thrust; the curve then runs from (D, 0) to the first measured point.

The reader only records the points: the monotone interpolation (PCHIP, never extrapolated)
is the thrust curve of :mod:`auvmodel.pipeline.vehicle.thrusters`.  This is the per-
propeller companion of the vehicle-level bollard table of :mod:`auvmodel.parsers.thrust`
(seed 000 Fig. 11 measures groups of propellers per DOF).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np

from . import experiments as ex
from .errors import ParseError
from .thrust import MeasuredCurve, thrust_rows
from .registry import register_format

_COLUMN = re.compile(r"(?i)^(?:thrust[\s_]*)?(forward|fwd|\+|reverse|rev|-|\u2212)$")
_FORWARD = {"forward", "fwd", "+"}


# one propeller's curve per direction: the bollard table's record, without a DOF
PropellerCurve = MeasuredCurve


@dataclass(frozen=True, eq=False)
class PropellerThrust:
    """A propeller's bollard table (see the module docstring); SI thrust, commands as
    written."""
    path: str
    format: str
    command_header: str
    command_unit: str | None
    forward: PropellerCurve | None
    reverse: PropellerCurve | None
    header_line: int
    dead_band: float | None = None             # [command units]
    dead_band_line: int | None = None
    meta: Mapping[str, str] = field(default_factory=dict)

    def isclose(self, other: "PropellerThrust", rtol: float = 1e-12) -> bool:
        def same(a, b):
            if a is None or b is None:
                return a is b
            return (np.array_equal(a.commands, b.commands)
                    and np.allclose(a.thrust, b.thrust, rtol=rtol, atol=0.0))
        return (self.dead_band == other.dead_band and same(self.forward, other.forward)
                and same(self.reverse, other.reverse))


def read_propeller_thrust(path: str | Path) -> PropellerThrust:
    """Read a propeller bollard table (module docstring); thrust in N."""
    path = str(path)
    lines = ex.file_lines(path)
    h = ex.first_content(lines)
    if h < 0:
        raise ParseError("the file is empty", path, 1, hint="write the header "
                         "'command,forward (N),reverse (N)' and one row per command")
    meta, band_line = {}, None
    for i in range(h):
        found = ex.metadata(lines[i]) if lines[i].lstrip().startswith("#") else {}
        meta.update(found)
        if "dead_band" in found:
            band_line = i + 1
    sep = ex.sniff_sep(lines[h])
    headers = [f.strip().strip('"') for f in ex.split_fields(lines[h], sep)]
    hl = h + 1
    name0, unit0 = ex.header_unit(headers[0])
    if name0.strip().lower() != "command":
        raise ParseError(f"the first column must be 'command', not '{headers[0]}'", path, hl,
                         text=lines[h], hint="name it 'command' or 'command (UNIT)'")
    columns = []                                  # (index, direction, factor)
    for j, head in enumerate(headers[1:], start=1):
        name, unit_text = ex.header_unit(head)
        m = _COLUMN.match(name.strip())
        if not m:
            raise ParseError(f"column '{head}' is not 'forward' or 'reverse'", path, hl,
                             text=lines[h], hint="name the columns 'forward (N)' and "
                                                 "'reverse (N)'")
        sign = 1 if m.group(1).lower() in _FORWARD else -1
        if any(c[1] == sign for c in columns):
            raise ParseError(f"column '{head}' is given twice", path, hl, text=lines[h])
        if unit_text is None:
            raise ParseError(f"column '{head}' has no unit", path, hl, text=lines[h],
                             hint=f"write it as '{name} (N)'")
        factor, _ = ex.unit_factor(unit_text, ("force",), path, hl, head)
        columns.append((j, sign, factor))
    if not columns:
        raise ParseError("no thrust column beside 'command'", path, hl, text=lines[h],
                         hint="add 'forward (N)' and/or 'reverse (N)'")
    cmd, val, ln = thrust_rows(lines, h, sep, headers,
                               [(j, factor) for j, _, factor in columns], path,
                               magnitudes=True)
    curves = {}
    for k, (j, sign, _) in enumerate(columns):
        ok = np.isfinite(val[:, k])
        if ok.sum() < 2:
            raise ParseError(f"column '{headers[j]}' has {int(ok.sum())} measured point(s); "
                             "at least 2 are needed", path, hl, text=lines[h],
                             hint="measure more commands or delete the column")
        thrust = val[ok, k]
        bad = np.flatnonzero(np.diff(thrust) < 0)
        if bad.size:
            at = int(ln[ok][bad[0] + 1])
            raise ParseError(f"column '{headers[j]}': the thrust falls from "
                             f"{thrust[bad[0]]:g} to {thrust[bad[0] + 1]:g} N as the command "
                             "rises", path, at, text=lines[at - 1],
                             hint="a thrust curve must not decrease (the allocation inverts "
                                  "it); check the row")
        curves[sign] = PropellerCurve(sign, headers[j], cmd[ok], thrust, ln[ok])
    band = None
    if "dead_band" in meta:
        band = ex.number(meta["dead_band"], path, band_line, "dead_band")
        if not (math.isfinite(band) and band >= 0):
            raise ParseError(f"dead_band {meta['dead_band']} is not a command ≥ 0", path,
                             band_line, hint="the command magnitude below which the "
                                             "propeller gives no thrust")
    return PropellerThrust(path, "propeller-thrust", headers[0],
                           unit0.strip() if unit0 else None, curves.get(1), curves.get(-1), hl,
                           band, band_line if band is not None else None, meta)


def _sniff(lines: list[str]) -> float:
    h = ex.first_content(lines)
    if h < 0:
        return 0.0
    fields = [f.strip().strip('"') for f in ex.split_fields(lines[h], ex.sniff_sep(lines[h]))]
    if len(fields) < 2 or ex.header_unit(fields[0])[0].strip().lower() != "command":
        return 0.0
    return 0.9 if all(_COLUMN.match(ex.header_unit(f)[0].strip()) for f in fields[1:]) else 0.0


register_format("propeller-thrust", (".csv", ".tsv"), read_propeller_thrust, _sniff,
                description="bollard thrust of one propeller: command → forward and reverse "
                            "thrust along its axis (CSV)", family="propeller-thrust")
