"""Bollard-thrust tables: thruster command → measured force or torque, per DOF and direction.

CSV (``,``, ``;`` or tab; seed 000 Fig. 11 as a table), one row per command, one column per
DOF and direction, the unit in the header::

    # thrust_deduction: 0.10
    command,surge+ (N),surge- (N),yaw+ (N.m),yaw- (N.m)
    30,0.42,0.30,0.11,0.08
    40,0.95,0.66,0.24,

Columns are named ``<dof>+`` / ``<dof>-`` (also ``<dof> +1``, ``<dof> fwd`` / ``rev``);
surge, sway and heave take a force unit, roll, pitch and yaw a moment unit.  Values are
magnitudes (≥ 0) of the thrust along the run's direction; an empty cell means "not measured
at this command" (a written ``NaN`` is refused at its line, never interpolated over).  Commands are numbers in the thruster's own units (kept as written, not
converted) and must increase down the file.

:meth:`ThrustTable.thrust` interpolates each curve with a monotone cubic (PCHIP, Fritsch &
Carlson 1980, :class:`scipy.interpolate.PchipInterpolator`): between two measured points
the value never leaves their range; a command outside the measured range is an error, never
an extrapolation.  The optional thrust-deduction fraction t (bollard thrust overstates the
thrust at speed: T_speed = (1 − t)·T_bollard) is recorded, not applied; the pipeline treats
it as a known bias.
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
from .plausibility import LARGEST
from .records import DOFS, frozen_array
from .registry import register_format

_COLUMN = re.compile(r"(?i)^(surge|sway|heave|roll|pitch|yaw)[\s_]*"
                     r"(\+1|-1|\u22121|\+|-|\u2212|fwd|forward|rev|reverse)$")
_SIGN = {"+1": 1, "+": 1, "fwd": 1, "forward": 1}
DEDUCTION_KEYS = ("thrust_deduction", "thrust_deduction_factor")


@dataclass(frozen=True, eq=False)
class MeasuredCurve:
    """Measured thrust of one direction (+1 forward, -1 reverse) from one table column.

    commands: increasing thruster commands [as written]; thrust: magnitudes [N] or [N·m];
    lines: the file line of each point.  One propeller's curve (``propeller-thrust``) is
    this record; a vehicle's per-DOF curve (``thrust-table``) adds its DOF.
    """
    direction: int
    column: str
    commands: np.ndarray
    thrust: np.ndarray
    lines: np.ndarray

    def __post_init__(self):
        for name, dtype in (("commands", float), ("thrust", float), ("lines", np.int64)):
            object.__setattr__(self, name, frozen_array(getattr(self, name), dtype))

    @property
    def command_range(self) -> tuple[float, float]:
        return float(self.commands[0]), float(self.commands[-1])


@dataclass(frozen=True, eq=False)
class ThrustCurve(MeasuredCurve):
    """The measured bollard thrust of one DOF and direction."""
    dof: str = field(kw_only=True)


@dataclass(frozen=True, eq=False)
class ThrustTable:
    """A bollard-thrust table; :meth:`thrust` is the one way to read a value off it."""
    path: str
    format: str
    command_header: str
    curves: tuple[ThrustCurve, ...]
    header_line: int
    thrust_deduction: float | None = None     # t, T_at_speed = (1 - t) T_bollard [-]
    deduction_line: int | None = None         # where t was given (None: reader option)
    meta: Mapping[str, str] = field(default_factory=dict)
    _interpolants: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def curve(self, dof: str, direction: int, where: tuple[str, int | None] | None = None,
              ) -> ThrustCurve:
        """The curve of one DOF and direction; an error (at ``where``) when it is absent."""
        for c in self.curves:
            if c.dof == dof and c.direction == direction:
                return c
        have = ", ".join(c.column for c in self.curves)
        path, line = where if where is not None else (self.path, self.header_line)
        raise ParseError(f"the bollard-thrust table {self.path} has no {dof} "
                         f"{'+' if direction > 0 else '-'} column", path, line,
                         hint=f"it has {have}; measure that direction or give the run's "
                              "thrust directly")

    def thrust(self, dof: str, direction: int, command: float,
               where: tuple[str, int | None] | None = None) -> float:
        """The bollard thrust [N] or [N·m] at ``command``, monotone (PCHIP) between points.

        Parameters
        ----------
        dof, direction : the curve (``"surge"`` … ``"yaw"``, +1 or -1).
        command : the thruster command, in the table's units.
        where : ``(path, line)`` of the input that asks (a timing-log row); errors name it.

        Raises
        ------
        ParseError
            The command lies outside the measured range (no extrapolation), is not finite,
            or the table has no such curve.
        """
        c = self.curve(dof, direction, where)
        path, line = where if where is not None else (self.path, None)
        lo, hi = c.command_range
        if not math.isfinite(command) or not (lo <= command <= hi):
            raise ParseError(
                f"command {command:g} is outside the {c.column} bollard-thrust table "
                f"({lo:g} to {hi:g}) of {self.path}", path, line,
                hint="measure the thrust at that command or give the run's thrust directly; "
                     "the table is never extrapolated")
        hit = np.flatnonzero(c.commands == command)
        if hit.size:                  # a measured point: its value, without round-off
            return float(c.thrust[hit[0]])
        key = (dof, direction)
        if key not in self._interpolants:
            from scipy.interpolate import PchipInterpolator
            self._interpolants[key] = PchipInterpolator(c.commands, c.thrust, extrapolate=False)
        return float(self._interpolants[key](float(command)))

    @property
    def deduction_factor(self) -> float:
        """1 − t [-]: the fraction of the bollard thrust available at speed (1.0 when unset)."""
        return 1.0 - (self.thrust_deduction or 0.0)

    def isclose(self, other: "ThrustTable", rtol: float = 1e-12) -> bool:
        if len(self.curves) != len(other.curves) or self.thrust_deduction != \
                other.thrust_deduction:
            return False
        return all(a.dof == b.dof and a.direction == b.direction
                   and np.array_equal(a.commands, b.commands)
                   and np.allclose(a.thrust, b.thrust, rtol=rtol, atol=0.0)
                   for a, b in zip(self.curves, other.curves))


def read_thrust_table(path: str | Path, thrust_deduction: float | None = None) -> ThrustTable:
    """Read a bollard-thrust CSV (see the module docstring); values in SI."""
    path = str(path)
    lines = ex.file_lines(path)
    meta, t_line = {}, None
    h = ex.first_content(lines)
    if h < 0:
        raise ParseError("the file is empty", path, 1, hint="write the header "
                         "'command,surge+ (N),surge- (N),...' and one row per command")
    for i in range(h):
        found = ex.metadata(lines[i]) if lines[i].lstrip().startswith("#") else {}
        meta.update(found)
        if any(k in found for k in DEDUCTION_KEYS):
            t_line = i + 1
    sep = ex.sniff_sep(lines[h])
    headers = [f.strip().strip('"') for f in ex.split_fields(lines[h], sep)]
    hl = h + 1
    if not headers or ex.header_unit(headers[0])[0].lower() != "command":
        raise ParseError(f"the first column must be 'command', not '{headers[0]}'", path, hl,
                         text=lines[h], hint="name it 'command' (the thruster input)")
    columns = []                          # (index, dof, direction, factor)
    for j, head in enumerate(headers[1:], start=1):
        name, unit_text = ex.header_unit(head)
        m = _COLUMN.match(name.strip())
        if not m:
            raise ParseError(f"column '{head}' is not '<dof>+' or '<dof>-'", path, hl,
                             text=lines[h], hint=f"name it e.g. 'surge+ (N)' or 'yaw- (N.m)' "
                                                 f"with a DOF from {', '.join(DOFS)}")
        d = m.group(1).lower()
        sign = _SIGN.get(m.group(2).lower(), -1)
        if any(c[1] == d and c[2] == sign for c in columns):
            raise ParseError(f"column '{head}' is given twice", path, hl, text=lines[h])
        dim = ex.dimension_of(d, "force", "moment")
        if unit_text is None:
            raise ParseError(f"column '{head}' has no unit", path, hl, text=lines[h],
                             hint=f"write it as '{name} ({'N' if dim == 'force' else 'N.m'})'")
        factor, _ = ex.unit_factor(unit_text, (dim,), path, hl, head)
        columns.append((j, d, sign, factor))
    if not columns:
        raise ParseError("no thrust column beside 'command'", path, hl, text=lines[h],
                         hint="add columns such as 'surge+ (N)' and 'surge- (N)'")
    cmd_arr, val_arr, line_arr = thrust_rows(lines, h, sep, headers,
                                             [(j, factor) for j, _, _, factor in columns],
                                             path)
    curves = []
    for k, (j, d, sign, _) in enumerate(columns):
        ok = np.isfinite(val_arr[:, k])
        if ok.sum() < 2:
            raise ParseError(f"column '{headers[j]}' has {int(ok.sum())} measured point(s); "
                             "at least 2 are needed", path, hl, text=lines[h],
                             hint="measure more commands or delete the column")
        curves.append(ThrustCurve(sign, headers[j], cmd_arr[ok], val_arr[ok, k],
                                  line_arr[ok], dof=d))
    t = _deduction(meta, t_line, thrust_deduction, path)
    return ThrustTable(path, "thrust-table", headers[0], tuple(curves), hl, t,
                       t_line if t is not None and thrust_deduction is None else None, meta)


def thrust_rows(lines: list[str], h: int, sep, headers: list[str],
                columns: list[tuple[int, float]], path: str, magnitudes: bool = False
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The data rows below the header line ``h`` of a bollard-thrust table.

    Returns (commands, thrusts, file lines): the commands strictly increasing (≥ 0 when
    ``magnitudes``), each thrust column in ``columns`` ((index, factor to N or N m)) a
    magnitude ≥ 0 in SI, NaN where a cell is empty; every refusal names ``path:line``."""
    commands, values, row_lines = [], [], []
    decimal = ex.decimal_of(lines, h + 1, sep)
    for lineno, text, fields in ex.data_rows(lines, h + 1, sep, len(headers), path):
        cmd = ex.number(fields[0], path, lineno, "command", text, decimal)
        if not abs(cmd) <= LARGEST:           # NaN, inf, or a damaged 1e308
            raise ParseError(f"command '{fields[0].strip()}' is not a finite number of a "
                             f"plausible size (at most {LARGEST:.0e})", path, lineno,
                             text=text, hint="repair the value: every row needs its command")
        if magnitudes and cmd < 0:
            raise ParseError(f"command '{fields[0].strip()}' is not a magnitude ≥ 0", path,
                             lineno, text=text,
                             hint="write command magnitudes; the direction is in the column "
                                  "name")
        if commands and cmd <= commands[-1]:
            raise ParseError(f"command {cmd:g} does not increase (previous {commands[-1]:g})",
                             path, lineno, text=text, hint="sort the rows by command and "
                                                           "merge repeated commands")
        row = []
        for j, factor in columns:
            v = ex.number(fields[j], path, lineno, f"column '{headers[j]}'", text, decimal)
            if math.isnan(v) and fields[j].strip():
                # an empty cell is "not measured here"; a written NaN is a failed reading
                # that interpolation would silently paper over
                raise ParseError(f"column '{headers[j]}': '{fields[j].strip()}' is not a "
                                 "measured thrust", path, lineno, text=text,
                                 hint="write the measured value, or leave the cell empty if "
                                      "this command was not measured")
            if v > LARGEST or v < 0:
                raise ParseError(f"column '{headers[j]}': {fields[j].strip()} is not a "
                                 "thrust magnitude ≥ 0", path, lineno, text=text,
                                 hint="write magnitudes; the direction is in the column name")
            row.append(v * factor)
        commands.append(cmd)
        values.append(row)
        row_lines.append(lineno)
    if not commands:
        raise ParseError("the header has no data rows below it", path, h + 2,
                         hint="add one row per measured command")
    return np.array(commands), np.array(values), np.array(row_lines)


def _deduction(meta, line, option, path) -> float | None:
    raw = next((meta[k] for k in DEDUCTION_KEYS if k in meta), None)
    in_file = None
    if raw is not None:
        in_file = ex.number(raw, path, line, "thrust_deduction")
    if option is not None and in_file is not None and not math.isclose(option, in_file):
        raise ParseError(f"the thrust deduction {option:g} given disagrees with the file's "
                         f"{in_file:g}", path, line, hint="give it in one place")
    t = option if option is not None else in_file
    if t is not None and not (0.0 <= t < 1.0):
        raise ParseError(f"thrust deduction {t:g} is not a fraction in [0, 1)", path, line,
                         hint="t = 1 − T_at_speed / T_bollard, typically 0.05–0.2")
    return None if t is None else float(t)


def _sniff(lines: list[str]) -> float:
    h = ex.first_content(lines)
    if h < 0:
        return 0.0
    fields = [f.strip().strip('"') for f in ex.split_fields(lines[h], ex.sniff_sep(lines[h]))]
    if len(fields) < 2 or ex.header_unit(fields[0])[0].lower() != "command":
        return 0.0
    return 0.9 if any(_COLUMN.match(ex.header_unit(f)[0]) for f in fields[1:]) else 0.0


register_format("thrust-table", (".csv", ".tsv"), read_thrust_table, _sniff,
                description="bollard-thrust table: command → force/torque per DOF and "
                            "direction (CSV)", family="thrust-table")
