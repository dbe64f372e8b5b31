"""Typed records the parsers hand to the pipeline.

Values are kept as the file wrote them together with their resolved unit; ``Column.si()`` is
the one way to get SI numbers out, and it refuses a column whose unit is unknown or absent,
naming the column and the fix.  Records are frozen; their arrays are read-only copies.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Mapping

import numpy as np

from .errors import ParseError, UnitError
from .units import Dimension, Unit

XKind = Literal["iteration", "time_step", "time", "speed", "angular_rate", "position"]
HISTORY_KINDS: tuple[XKind, ...] = ("iteration", "time_step", "time")
SWEEP_KINDS: tuple[XKind, ...] = ("speed", "angular_rate")
UnitSource = Literal["file", "file-dimensionless", "user", "si-assumed", "none"]


def frozen_array(a, dtype=float) -> np.ndarray:
    """A read-only array; copied unless it already is a read-only array (a parser's view,
    which nobody can write through: copying a million-row column again would be waste)."""
    arr = np.asarray(a, dtype=dtype)
    if arr.flags.writeable:
        arr = arr.copy()
        arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Column:
    """One column of a table: its header as written, its unit and its values as written."""
    index: int
    header: str
    name: str
    unit_text: str | None
    unit: Unit | None
    unit_source: UnitSource
    values: np.ndarray
    line: int | None = None       # file line of the header that names this column

    def __post_init__(self):
        object.__setattr__(self, "values", frozen_array(self.values))

    def si(self, path: str, dimension: Dimension | tuple[Dimension, ...] | None = None
           ) -> np.ndarray:
        """Values in SI; refuses an unknown or absent unit, or one of the wrong dimension."""
        wanted = (dimension,) if isinstance(dimension, str) else dimension
        if self.unit is None:
            if self.unit_text is None:
                raise UnitError(f"column '{self.name}' has no unit", path, self.line,
                                hint=f"give it with --units '{self.name}=UNIT' (or --units si "
                                     "when every value is already SI)")
            raise UnitError(f"column '{self.name}': unknown unit '{self.unit_text}'", path,
                            self.line, hint="use one of m/s, knot, km/h, cm/s, ft/s, rad/s, deg/s, rpm, "
                                 "N, kN, lbf, kgf, N.m, lbf.ft, or override it with "
                                 f"--units '{self.name}=UNIT'")
        if wanted and self.unit.dimension is not None and self.unit.dimension not in wanted:
            extra = ""
            if self.unit.dimension == "dimensionless":
                extra = (f"; if it is a {' or '.join(wanted)} in SI, say so with "
                         f"--units '{self.name}=UNIT'")
            raise UnitError(f"column '{self.name}' is a {self.unit.dimension} "
                            f"({self.unit_text or 'no unit'}), expected a {' or '.join(wanted)}"
                            + extra, path, self.line)
        return self.values * self.unit.factor

    @property
    def dimension(self) -> Dimension | None:
        return None if self.unit is None else self.unit.dimension


@dataclass(frozen=True, eq=False)
class Table:
    """A numeric table read from a CFD export: a monitor history or a sweep.

    ``x_kind`` is the quantity of the first column; it decides what the file is: an
    iteration, time step or time means one run's monitor history, a speed or angular rate
    means a sweep with one row per run.
    """
    path: str
    format: str
    columns: tuple[Column, ...]
    row_lines: np.ndarray
    header_line: int
    x_kind: XKind
    meta: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "row_lines", frozen_array(self.row_lines, np.int64))

    @property
    def is_history(self) -> bool:
        return self.x_kind in HISTORY_KINDS

    @property
    def x(self) -> Column:
        return self.columns[0]

    @property
    def n_rows(self) -> int:
        return len(self.row_lines)

    def column(self, selector: str) -> Column:
        """The column whose name (or header) is ``selector``, or uniquely contains it."""
        exact = [c for c in self.columns if selector in (c.name, c.header)]
        if len(exact) == 1:
            return exact[0]
        low = selector.lower()
        found = [c for c in self.columns if low in c.header.lower()]
        if len(found) == 1:
            return found[0]
        names = ", ".join(f"'{c.name}'" for c in self.columns)
        what = "matches no column" if not found else "matches several columns"
        raise ParseError(f"'{selector}' {what}", self.path, self.header_line,
                        hint=f"the columns are {names}")

    def line_of_row(self, row: int) -> int:
        return int(self.row_lines[row])


@dataclass(frozen=True)
class ReportEntry:
    """One row of a report table: a named value with its unit."""
    name: str
    value: float
    unit_text: str | None
    unit: Unit | None
    line: int


@dataclass(frozen=True)
class ReportTable:
    """A table of named scalar results (STAR-CCM+ ``Report Name, Value, Unit`` macro output)."""
    path: str
    format: str
    entries: tuple[ReportEntry, ...]

    def entry(self, selector: str) -> ReportEntry:
        exact = [e for e in self.entries if e.name == selector]
        found = exact or [e for e in self.entries if selector.lower() in e.name.lower()]
        if len(found) != 1:
            names = ", ".join(e.name for e in self.entries)
            raise UnitError(f"'{selector}' matches {len(found)} reports", self.path,
                            hint=f"the reports are {names}")
        return found[0]


@dataclass(frozen=True, eq=False)
class ResidualHistory:
    """Solver residuals per iteration (e.g. from a Fluent transcript)."""
    path: str
    format: str
    names: tuple[str, ...]
    iterations: np.ndarray
    values: np.ndarray          # shape (n_iterations, n_names)
    lines: np.ndarray
    converged_line: int | None = None   # where the solver said "solution is converged"

    def __post_init__(self):
        for name in ("iterations", "values", "lines"):
            arr = np.array(getattr(self, name), copy=True)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


DOFS: tuple[str, ...] = ("surge", "sway", "heave", "roll", "pitch", "yaw")
ROTATIONAL: frozenset[str] = frozenset({"roll", "pitch", "yaw"})


@dataclass(frozen=True)
class CfdConventions:
    """How a CFD sweep was set up, as the user stated it (``stated`` lists what was given).

    velocity: ``body`` — the speed is the body's velocity; ``inflow`` — the fluid moves past
    a fixed body at that speed (the body's velocity is its negative).
    force: ``resisting`` — positive when it opposes the body's motion (drag as usually
    tabulated); ``on-body`` — the hydrodynamic force on the body along the CFD axis.
    axes: the directions of the CFD x, y, z axes in body terms, one letter each from F/B
    (forward/aft), R/L (starboard/port), D/U (down/up): ``FRD`` is Fossen's body frame,
    ``FLU`` the common z-up frame.
    moment_point: the point moments are taken about [m, CFD axes], ``None`` = unstated.
    """
    velocity: Literal["body", "inflow"] = "body"
    force: Literal["resisting", "on-body"] = "resisting"
    axes: str = "FRD"
    moment_point: tuple[float, float, float] | None = None
    stated: frozenset[str] = frozenset()


@dataclass(frozen=True)
class SweepRun:
    speed: float              # SI (m/s or rad/s) as written in the sweep file's convention
    file: str                 # absolute path
    line: int                 # line of the run entry in the sweep file
    column: str | None = None
    residuals: str | None = None
    force: bool = False       # use the run even if its history has not converged
    time_window: tuple[float, float] | None = None   # [s] mean over it (transient runs)


@dataclass(frozen=True)
class SweepFile:
    """A sweep described by a small YAML file: run files with their speeds."""
    path: str
    source: str
    dof: str
    code: str | None
    rho: float | None
    conventions: CfdConventions
    speed_unit: str
    column: str | None
    units: Mapping[str, str]
    runs: tuple[SweepRun, ...]
    convergence: Mapping[str, float]
    kind: str = "cfd"
    table: str | None = None      # a sweep table instead of runs
    time_window: tuple[float, float] | None = None   # [s] for every transient run


@dataclass(frozen=True)
class PublishedFit:
    """A damping fit taken from the literature: F = linear·v + quadratic·v|v|."""
    dof: str
    linear: float
    quadratic: float
    direction: int | None = None         # +1 / -1 for a one-direction fit, None = symmetric
    rmse: float | None = None
    speed_range: tuple[float, float] | None = None
    line: int = 0


@dataclass(frozen=True)
class PublishedFits:
    path: str
    format: str
    source: str
    kind: str                             # cfd, experiment, literature
    reference: str | None
    rho: float | None
    fits: tuple[PublishedFit, ...]
