"""Pool camera-timing logs, one steady-speed run per row, and the :class:`TimingLog` record.

Run per row (CSV with a header, columns in any order)::

    run,dof,direction,command,thrust,fps,fps_true,frame_start,frame_end,distance,laps,notes
    s1,surge,+1,80,,25,24.98,112,643,2.50,,"calm, cable slack"
    y1,yaw,-1,,0.8,25,,00:00:04:12,00:00:21:03,,2,

``run``, ``dof`` (surge … yaw), ``direction`` (+1/-1), ``command`` (looked up in a
bollard-thrust table) or ``thrust`` [N or N·m], ``fps`` [1/s, nominal], ``frame_start``,
``frame_end`` (frames at the start and end marks: integers or timecodes ``HH:MM:SS:FF`` with
FF < fps) — or ``t_start``, ``t_end`` [s] —, ``distance`` [m between the marks; rad for
roll/pitch/yaw] or ``laps`` (rotational DOFs: distance = 2π·laps); optional ``fps_true``
(the camera's measured rate), ``frame_thrust_on`` (or ``t_thrust_on`` [s]), ``runup`` [m,
rad] and ``notes``.  A header unit (``distance (cm)``, ``thrust (lbf)``, ``t_start (ms)``)
is converted to SI; without one the SI unit above applies.

The other layout, one event per row, is :mod:`.timing_events`; both give a
:class:`TimingLog`.  ``# key=value`` comment lines give what the rows do not: for every run,
or for one run with ``run=<id>``; in the run-per-row layout they fill absent columns.

The record carries everything the pipeline needs for U = distance / ((frame_end −
frame_start) / fps) and its frame-quantisation uncertainty, in SI, with the file line of
each run and of each value; the speed itself is computed by the pipeline.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal, Mapping

from . import experiments as ex
from .errors import ParseError, UnitError
from .records import ROTATIONAL
from .registry import register_format

if TYPE_CHECKING:
    from .thrust import ThrustTable

COLUMNS = ("run", "dof", "direction", "command", "thrust", "fps", "fps_true", "frame_start",
           "frame_end", "t_start", "t_end", "distance", "laps", "frame_thrust_on",
           "t_thrust_on", "runup", "notes")
ALIASES = {"run_id": "run", "note": "notes", "fps_nominal": "fps", "pool_length_m": "distance",
           "distance_m": "distance", "distance_rad": "distance", "runup_m": "runup",
           "thrust_n": "thrust", "thrust_nm": "thrust"}
_QUANTITY = {"thrust": ("force", "moment"), "distance": ("length", "angle"),
             "runup": ("length", "angle"), "t_start": ("time",), "t_end": ("time",),
             "t_thrust_on": ("time",)}
_RATE_UNITS = {"hz", "1/s", "s^-1", "frames/s", "frame/s"}
_FREE_UNITS = {"command"}                     # kept as written (the thruster's own units)
VERSION_LINE = re.compile(r"(?i)^#\s*auvmodel\s+timing\s+log\s+v(\d+)\s*$")

Layout = Literal["run-per-row", "event-per-row"]


@dataclass(frozen=True)
class TimingRun:
    """One steady-speed (or steady-rate) pool run, SI inside.

    Times are frames (``frame_*``, at the nominal ``fps``) or seconds (``t_*``), never
    both.  ``distance`` is [m] between the marks, or [rad] for roll/pitch/yaw (2π·laps when
    ``laps`` is given).  ``thrust`` [N or N·m] (a magnitude ≥ 0 along ``direction``, as the
    bollard-thrust table) is set when the log gives it; otherwise
    ``command`` is looked up with :meth:`thrust_value`.  ``lines`` maps each field to the
    file line it was read from (a row, an event or a ``#`` metadata line).
    """
    run: str
    dof: str
    direction: int
    path: str
    line: int
    distance: float
    command: float | None = None
    thrust: float | None = None
    fps: float | None = None                  # nominal camera rate [1/s]
    fps_true: float | None = None             # measured camera rate [1/s]
    frame_start: int | None = None
    frame_end: int | None = None
    t_start: float | None = None              # [s]
    t_end: float | None = None                # [s]
    laps: float | None = None
    frame_thrust_on: int | None = None
    t_thrust_on: float | None = None          # [s]
    runup: float | None = None                # [m] or [rad] before the first mark
    notes: str = ""
    lines: Mapping[str, int] = field(default_factory=dict)

    @property
    def rate(self) -> float | None:
        """The frame rate frames are converted with [1/s]: ``fps_true`` if given, else ``fps``."""
        return self.fps_true if self.fps_true is not None else self.fps

    @property
    def elapsed(self) -> float:
        """Time between the marks [s]: (frame_end − frame_start) / rate, or t_end − t_start."""
        if self.frame_start is not None:
            return (self.frame_end - self.frame_start) / self.rate
        return self.t_end - self.t_start

    def thrust_value(self, table: "ThrustTable | None" = None) -> float:
        """The run's thrust [N or N·m]: as logged, or the table's value at ``command``.

        Errors (no table, command outside the table) name this run's line.
        """
        if self.thrust is not None:
            return self.thrust
        if table is None:
            raise ParseError(f"run '{self.run}' gives a command ({self.command:g}), not a "
                             "thrust", self.path, self.line,
                             hint="give the bollard-thrust table (thrust-table format)")
        return table.thrust(self.dof, self.direction, self.command,
                            where=(self.path, self.lines.get("command", self.line)))


@dataclass(frozen=True)
class TimingLog:
    path: str
    format: str
    layout: Layout
    runs: tuple[TimingRun, ...]
    header_line: int
    meta: Mapping[str, str] = field(default_factory=dict)

    def run(self, name: str) -> TimingRun:
        for r in self.runs:
            if r.run == name:
                return r
        raise ParseError(f"no run '{name}' in the log", self.path, self.header_line,
                         hint=f"the runs are {', '.join(r.run for r in self.runs)}")


def column_key(name: str) -> str:
    """The column (or ``# key=value``) name as a key of :data:`COLUMNS`, aliases resolved."""
    k = name.strip().strip('"').lower().replace(" ", "_")
    return ALIASES.get(k, k)


def comment_metadata(lines, path):
    """Global and per-run metadata cells of the ``#`` lines; the version line is checked."""
    for i, text in enumerate(lines):
        m = VERSION_LINE.match(text.strip())
        if m and m.group(1) != "1":
            raise ParseError(f"timing log version {m.group(1)} is not supported (only 1)",
                             path, i + 1, text=text, hint="write '# auvmodel timing log v1'")
    return ex.comment_cells(lines, column_key, COLUMNS, ("run", "run_id"))


def column_units(heads, allowed, path, hl, row):
    """The keys of the header cells and the SI factor of each header unit, by column index."""
    keys, units = [], {}
    for j, head in enumerate(heads):
        name, unit_text = ex.header_unit(head)
        key = column_key(name)
        if key not in allowed:
            raise ParseError(f"unknown column '{head}'", path, hl, text=row,
                             hint=f"the columns are {', '.join(allowed)}")
        if key in keys:
            raise ParseError(f"column '{key}' is given twice", path, hl, text=row)
        keys.append(key)
        if unit_text is None or key in _FREE_UNITS:
            continue
        if key in _QUANTITY:
            units[j] = ex.unit_factor(unit_text, _QUANTITY[key], path, hl, head)
        elif key in ("fps", "fps_true") and unit_text.lower() in _RATE_UNITS:
            continue
        elif key.startswith("frame") and unit_text.lower() in ("frame", "frames"):
            continue
        else:
            raise UnitError(f"column '{head}' takes no unit here", path, hl, text=row,
                            hint="frames, laps, fps [1/s] and direction are written without "
                                 "a unit")
    return keys, units


def require(have: set, path: str, line: int, row: str, run: str | None = None) -> None:
    """Refuse a log (or, with ``run``, one run) that lacks a value every run needs."""
    groups = [("run",), ("dof",), ("direction",), ("command", "thrust"), ("distance", "laps")]
    if run is None:
        groups += [("frame_start", "t_start"), ("frame_end", "t_end")]
    for group in groups:
        if not have.intersection(group):
            what = " or ".join(group)
            if run is None:
                raise ParseError(f"no '{what}' column", path, line, text=row,
                                 hint=f"add the column, or a '# {group[0]}=...' comment line "
                                      "when every run shares the value")
            raise ParseError(f"run '{run}' has no {what}", path, line, text=row,
                             hint=f"add '# run={run} {group[0]}=...' (or '# {group[0]}=...' "
                                  "for every run) above the header")


def read_timing_log(path: str | Path) -> TimingLog:
    """Read a run-per-row camera-timing log (see the module docstring)."""
    path = str(path)
    lines = ex.file_lines(path)
    h, sep, heads = ex.header(lines, path, "run,dof,direction,command,fps,frame_start,...")
    glob, per_run, meta = comment_metadata(lines, path)
    keys, units = column_units(heads, COLUMNS, path, h + 1, lines[h])
    require(set(keys) | set(glob), path, h + 1, lines[h])
    runs = []
    for lineno, text, fields in ex.data_rows(lines, h + 1, sep, len(keys), path):
        cells = dict(glob)
        cells.update(per_run.get(fields[keys.index("run")].strip(), {}) if "run" in keys
                     else {})
        for j, (key, value) in enumerate(zip(keys, fields)):
            cells[key] = ex.Cell(value, lineno, text, heads[j], units.get(j))
        runs.append(build_run(cells, path, lineno, text))
    return log_of_runs(path, "timing-log", "run-per-row", runs, h + 1, meta)


def log_of_runs(path, fmt, layout, runs, header_line, meta) -> TimingLog:
    """The log of ``runs``: at least one, each name once."""
    if not runs:
        raise ParseError("the header has no runs below it", path, header_line + 1,
                         hint="add one row per run")
    seen: dict[str, int] = {}
    for r in runs:
        if r.run in seen:
            raise ParseError(f"run '{r.run}' is given twice", path, r.line,
                             hint=f"the first is on line {seen[r.run]}; rename one")
        seen[r.run] = r.line
    return TimingLog(path, fmt, layout, tuple(runs), header_line, meta)


def build_run(cells: dict[str, ex.Cell], path: str, line: int, row: str) -> TimingRun:
    """One run from its cells (row, events, ``#`` lines), checked and converted to SI."""
    def has(key):
        return key in cells and cells[key].text.strip() != ""

    def fail(msg, key=None, hint=None):
        c = cells.get(key)
        return ParseError(msg, path, c.line if c else line, text=c.row if c else row,
                          hint=hint)

    def num(key, positive=False, nonneg=False):
        c = cells[key]
        v = ex.number(c.text, path, c.line, f"'{c.column}'", c.row)
        if not math.isfinite(v):
            raise fail(f"'{c.column}' must be a finite number, not '{c.text.strip()}'", key)
        if positive and v <= 0:
            raise fail(f"'{c.column}' must be positive, not {c.text.strip()}", key,
                       hint="check the value" + (" (the camera's frame rate [1/s])"
                                                 if key.startswith("fps") else ""))
        if nonneg and v < 0:
            raise fail(f"'{c.column}' must not be negative, not {c.text.strip()}", key)
        return v

    def quantity(key, linear, angular, **kw):
        v = num(key, **kw)
        unit = cells[key].unit
        want = ex.dimension_of(d, linear, angular)
        if unit is None:
            return v
        if unit[1] != want:
            raise fail(f"'{cells[key].column}' is a {unit[1]}, but run '{name}' is a {d} run "
                       f"(needs a {want})", key, hint="write the header without a unit: the "
                       "value is then m (N) for surge/sway/heave and rad (N.m) for "
                       "roll/pitch/yaw")
        return v * unit[0]

    name = cells["run"].text.strip()
    if not name:
        raise fail("the run has no name", "run", hint="give every run an id")
    for key in ("dof", "direction"):
        if not has(key):
            raise fail(f"run '{name}' has no {key}", key, hint="give surge … yaw and +1 or -1")
    d, sign = (fn(cells[k].text, path, cells[k].line, cells[k].row)
               for fn, k in ((ex.dof, "dof"), (ex.direction, "direction")))
    if has("command") == has("thrust"):
        raise fail(f"run '{name}' needs either a command or a thrust"
                   + (", not both" if has("command") else ""), "command",
                   hint="a command is looked up in the bollard-thrust table; a thrust "
                        "[N or N.m] is used as given")
    command = num("command") if has("command") else None
    thrust = quantity("thrust", "force", "moment", nonneg=True) if has("thrust") else None
    fps = num("fps", positive=True) if has("fps") else None
    fps_true = num("fps_true", positive=True) if has("fps_true") else None
    out = dict(run=name, dof=d, direction=sign, path=path, line=line, command=command,
               thrust=thrust, fps=fps, fps_true=fps_true)
    if has("frame_start") or has("frame_end"):
        if has("t_start") or has("t_end"):
            raise fail(f"run '{name}' gives both frames and times", "t_start",
                       hint="give frame_start/frame_end or t_start/t_end [s]")
        if fps is None:
            raise fail(f"run '{name}' gives frames but no fps", "fps",
                       hint="add the camera's nominal frame rate [1/s]")
        for k in ("frame_start", "frame_end"):
            if not has(k):
                raise fail(f"run '{name}' has no {k}", k)
        def frame(k):
            return ex.frame_number(cells[k].text, fps, path, cells[k].line, cells[k].row, k)
        start, end = frame("frame_start"), frame("frame_end")
        if end <= start:
            raise fail(f"end frame {end} is not after start frame {start}", "frame_end",
                       hint="swap them or fix the frame numbers")
        out.update(frame_start=start, frame_end=end)
        if has("frame_thrust_on"):
            out["frame_thrust_on"] = frame("frame_thrust_on")
            if out["frame_thrust_on"] > start:
                raise fail("thrust went on after the start mark", "frame_thrust_on")
    else:
        for k in ("t_start", "t_end"):
            if not has(k):
                raise fail(f"run '{name}' has no {k} (nor frame_start/frame_end)", k,
                           hint="give the frames or times of both mark crossings")
        t0, t1 = quantity("t_start", "time", "time"), quantity("t_end", "time", "time")
        if t1 <= t0:
            raise fail(f"end time {t1:g} s is not after start time {t0:g} s", "t_end")
        out.update(t_start=t0, t_end=t1)
        if has("t_thrust_on"):
            out["t_thrust_on"] = quantity("t_thrust_on", "time", "time")
            if out["t_thrust_on"] > t0:
                raise fail("thrust went on after the start mark", "t_thrust_on")
    if has("laps"):
        if d not in ROTATIONAL:
            raise fail(f"laps are for roll, pitch or yaw runs, not {d}", "laps",
                       hint="give the distance between the marks [m]")
        if has("distance"):
            raise fail(f"run '{name}' gives both distance and laps", "laps")
        out["laps"] = num("laps", positive=True)
        out["distance"] = 2.0 * math.pi * out["laps"]
    elif has("distance"):
        out["distance"] = quantity("distance", "length", "angle", positive=True)
    else:
        raise fail(f"run '{name}' has no distance", "distance", hint="give the distance "
                   "between the marks [m] (rad or laps for yaw)")
    if has("runup"):
        out["runup"] = quantity("runup", "length", "angle", nonneg=True)
    out["notes"] = cells["notes"].text.strip() if has("notes") else ""
    out["lines"] = {k: c.line for k, c in cells.items() if has(k)}
    return TimingRun(**out)


def head_keys(lines: list[str]) -> set[str]:
    """The column keys of the first content line, for the sniffers."""
    h = ex.first_content(lines)
    if h < 0:
        return set()
    return {column_key(ex.header_unit(f)[0]) for f in
            ex.split_fields(lines[h], ex.sniff_sep(lines[h]))}


def _sniff_runs(lines: list[str]) -> float:
    keys = head_keys(lines)
    return 0.9 if {"run", "dof"} <= keys and keys & {"frame_start", "t_start"} else 0.0


register_format("timing-log", (".csv",), read_timing_log, _sniff_runs,
                description="pool camera-timing log, one run per row (frames or seconds)",
                family="timing-log")
