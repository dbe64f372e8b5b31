"""Free-running logs as plain CSV/TSV time series: time, body velocities, τ and attitude.

::

    t (s),u (m/s),v (m/s),w (m/s),p (rad/s),q (rad/s),r (rad/s),X (N),Y (N),Z (N),K (N m),M (N m),N (N m)
    1000.00,,,,0.001,-0.002,0.000,5.0,0,0,0,0,0.4
    1000.02,0.101,0.003,-0.001,0.002,-0.001,0.001,,,,,,

One header line names every column with its unit in parentheses or brackets (``u (m/s)``,
``r [deg/s]``); the delimiter is a comma, tab or semicolon (sniffed from the header).  The
columns, all optional but ``t``:

* ``t`` — time [s], non-decreasing; any origin (it is kept; the pipeline subtracts it);
* ``u v w p q r`` — body velocities (DVL, IMU, motion capture);
* ``X Y Z K M N`` — the applied generalised force τ (thrust after allocation);
* ``phi theta psi`` — attitude (only restoring forces need it);
* ``cmd:KEY`` — a thruster command (KEY a thruster's name, ``servo1``, ``rc1``...), kept as
  logged with its unit ``us`` (PWM), ``N``, ``rad/s``, ``1`` (normalised) or ``%``; the
  spec's thruster block turns commands into τ when the log has no τ.

Sensors sample at their own rates: an empty field means "not sampled in this row", so a
DVL at 10 Hz and an IMU at 50 Hz share one file.  Each channel keeps its own sample times
and the 1-based file line of each sample; units are converted to SI here.  Blank lines and
``#`` comments are skipped.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .errors import ParseError, UnitError
from .records import frozen_array
from .registry import register_format
from .textfile import first_content, numbered_lines, read_text, sniff_sep
from .units import known_units, lookup

VELOCITIES = ("u", "v", "w", "p", "q", "r")
FORCES = ("X", "Y", "Z", "K", "M", "N")
ATTITUDE = ("phi", "theta", "psi")
# thruster commands ``cmd:KEY`` keep their logged values; the unit as TrajectoryLog.units has it
COMMAND = "cmd:"
COMMAND_UNITS = {"us": "us", "µs": "us", "N": "N", "rad/s": "rad/s", "1": "1", "%": "%"}
# the dimension each column's unit must have (linear channels first, then angular ones)
DIMENSION = {**dict.fromkeys(("u", "v", "w"), "velocity"),
             **dict.fromkeys(("p", "q", "r"), "angular_velocity"),
             **dict.fromkeys(("X", "Y", "Z"), "force"),
             **dict.fromkeys(("K", "M", "N"), "moment"),
             **dict.fromkeys(ATTITUDE, "angle"), "t": "time"}


@dataclass(frozen=True, eq=False)
class Channel:
    """One logged quantity: sample times [s], SI values and the file line of each sample."""
    name: str
    times: np.ndarray
    values: np.ndarray
    lines: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "times", frozen_array(self.times))
        object.__setattr__(self, "values", frozen_array(self.values))
        object.__setattr__(self, "lines", frozen_array(self.lines, np.int64))


@dataclass(frozen=True, eq=False)
class TrajectoryLog:
    """A free-running log: its channels by name (see the module docstring), SI units."""
    path: str
    channels: Mapping[str, Channel] = field(default_factory=dict)
    units: Mapping[str, str] = field(default_factory=dict)     # column → unit as written
    header_line: int = 1
    format: str = "trajectory-log"

    def __post_init__(self):
        object.__setattr__(self, "channels", MappingProxyType(dict(self.channels)))
        object.__setattr__(self, "units", MappingProxyType(dict(self.units)))

    def isclose(self, other: "TrajectoryLog", rtol: float = 1e-9, atol: float = 0.0) -> bool:
        if set(self.channels) != set(other.channels):
            return False
        return all(np.allclose(a.times, b.times, rtol=rtol, atol=atol)
                   and np.allclose(a.values, b.values, rtol=rtol, atol=atol)
                   for a, b in ((self.channels[k], other.channels[k]) for k in self.channels))


def _split_header(field_text: str) -> tuple[str, str | None]:
    s = field_text.strip().strip('"')
    for open_, close in (("(", ")"), ("[", "]")):
        if open_ in s and s.endswith(close):
            name, _, unit = s[:-1].partition(open_)
            return name.strip(), unit.strip()
    return s, None


def read_trajectory_log(path: str | Path) -> TrajectoryLog:
    """Read a CSV/TSV trajectory log (module docstring).

    Raises
    ------
    ParseError : no header, an unknown or repeated column, a row with the wrong number of
        fields, a value that is not a number, time that goes backwards; ``path:line``.
    UnitError : a column without a unit or with a unit of the wrong dimension.
    """
    path = str(path)
    lines = list(numbered_lines(read_text(path)))
    head = first_content([t for _, t in lines])
    if head < 0:
        raise ParseError("the log is empty", path, 1, hint="export the log with a header line")
    hline, htext = lines[head]
    sep = sniff_sep(htext, "\t")
    names, factors, units = [], [], {}
    for raw in htext.split(sep):
        name, unit = _split_header(raw)
        if name.startswith(COMMAND) and len(name) > len(COMMAND):
            # a thruster command, kept as logged: its unit says what it is (PWM, thrust...)
            if name in names:
                raise ParseError(f"column {name!r} appears twice", path, hline, text=htext)
            if unit not in COMMAND_UNITS:
                raise UnitError(f"column {name!r}: " + ("no unit" if not unit else
                                f"{unit!r} is not a command unit"), path, hline, text=htext,
                                hint=f"write it as '{name} (UNIT)', UNIT one of "
                                     f"{', '.join(sorted(set(COMMAND_UNITS.values())))}")
            names.append(name)
            factors.append(1.0)
            units[name] = COMMAND_UNITS[unit]
            continue
        if name not in DIMENSION:
            raise ParseError(f"unknown column {name!r}", path, hline, text=htext,
                             hint="columns are t, u v w p q r, X Y Z K M N, phi theta psi, "
                                  "cmd:KEY")
        if name in names:
            raise ParseError(f"column {name!r} appears twice", path, hline, text=htext)
        u = lookup(unit) if unit else None
        if u is None or u.dimension != DIMENSION[name]:
            raise UnitError(f"column {name!r}: " + ("no unit" if not unit else
                            f"{unit!r} is not a unit of {DIMENSION[name]}"), path, hline,
                            text=htext, hint=f"write it as '{name} (UNIT)', UNIT one of "
                                             f"{', '.join(known_units(DIMENSION[name])[:6])}")
        names.append(name)
        factors.append(u.factor)
        units[name] = unit
    if "t" not in names:
        raise ParseError("the log has no time column 't (s)'", path, hline, text=htext)
    rows, rowlines = [], []
    last_t, last_line = -np.inf, hline
    for lineno, text in lines[head + 1:]:
        s = text.strip()
        if not s or s.startswith("#"):
            continue
        fields = text.split(sep)
        if len(fields) != len(names):
            raise ParseError(f"{len(fields)} fields, the header has {len(names)}", path,
                             lineno, text=text)
        try:
            row = [float(f) if f.strip() else np.nan for f in fields]
        except ValueError:
            raise ParseError("not a number", path, lineno, text=text) from None
        t = row[names.index("t")]
        if not np.isfinite(t):
            raise ParseError("a row without a time", path, lineno, text=text)
        if t < last_t:
            raise ParseError("time goes backwards", path, lineno, text=text,
                             hint=f"line {last_line} is at t = {last_t:g} s; sort the log "
                                  "or split it into one file per run")
        last_t, last_line = t, lineno
        rows.append(row)
        rowlines.append(lineno)
    if not rows:
        raise ParseError("the log has no data rows", path, hline)
    a = np.array(rows, float) * np.array(factors)
    lno = np.array(rowlines)
    t = a[:, names.index("t")]
    channels = {}
    for k, name in enumerate(names):
        if name == "t":
            continue
        ok = np.isfinite(a[:, k])
        channels[name] = Channel(name, t[ok], a[ok, k], lno[ok])
    return TrajectoryLog(path, channels, units, hline)


def _sniff(lines: list[str]) -> float:
    i = first_content(lines)
    if i < 0:
        return 0.0
    names = {_split_header(f)[0] for f in lines[i].split(sniff_sep(lines[i], "\t"))}
    commands = {n for n in names if n.startswith(COMMAND)}
    names -= commands
    # time plus at least one velocity and one force (or command) column, nothing foreign
    if "t" in names and names & set(VELOCITIES) and (names & set(FORCES) or commands) \
            and names <= set(DIMENSION):
        return 0.95
    return 0.0


register_format("trajectory-log", (".csv", ".tsv"), read_trajectory_log, _sniff,
                description="free-running log: t, body velocities u..r, tau X..N, attitude "
                            "(units in the header; empty field = not sampled)",
                family="trajectory-log")
