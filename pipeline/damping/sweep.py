"""Drag sweeps: points of body speed against resisting force for one DOF, in Fossen axes.

A sweep comes from a sweep table (one row per run) or from a sweep file listing one monitor
history per run.  This is where the CFD run's conventions are undone: inflow velocity →
body velocity, force on the body → force resisting the motion, CFD axes → Fossen body axes
(x forward, y starboard, z down).  The result R(v) satisfies τ_damp = −R(v), so a
dissipative sweep has R·v > 0 at every point.
"""
from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import (ConvergenceError, ConventionError, FitError, FitWarning,
                                     ParseError, UnitError)
from auvmodel.parsers.records import (DOFS, ROTATIONAL, CfdConventions, ReportTable, SweepFile,
                                      Table, frozen_array)
from auvmodel.parsers.sweepfile import axes_matrix

from auvmodel.pipeline.core.provenance import InputFile
from auvmodel.pipeline.damping.convergence import (Criteria, ConvergedValue, periodic_value, residuals_status,
                          steady_value, window_value)

MAX_POINT_WARNINGS = 10     # per-point warnings before they are counted instead
_ALIASES = {"surge": ("surge", "fx", "drag", "x"), "sway": ("sway", "fy", "y"),
            "heave": ("heave", "fz", "z"), "roll": ("roll", "mx", "k"),
            "pitch": ("pitch", "my", "m"), "yaw": ("yaw", "mz", "n")}


@dataclass(frozen=True)
class RunRecord:
    """What happened to one run of a sweep file."""
    file: str
    speed: float
    value: float | None
    uncertainty: float | None
    status: str
    used: bool
    note: str = ""


class RowLocations:
    """``path:line`` of each row of one table, without a string per row.

    A sweep table may hold millions of rows; the text of a location is made only when it
    is asked for (an error, a warning, one of the points the spec keeps).  Indexing with an
    int gives the text; with an index array or a slice, the locations of those rows."""
    __slots__ = ("path", "lines")

    def __init__(self, path: str, lines):
        self.path = str(path)
        self.lines = np.asarray(lines, dtype=np.int64)

    def __len__(self) -> int:
        return len(self.lines)

    def __bool__(self) -> bool:
        return len(self.lines) > 0

    def __getitem__(self, index):
        if isinstance(index, (int, np.integer)):
            return f"{self.path}:{int(self.lines[index])}"
        return RowLocations(self.path, self.lines[index])

    def __iter__(self):
        return (f"{self.path}:{int(n)}" for n in self.lines)


def take_locations(where, index: np.ndarray):
    """The locations of the rows ``index`` of ``where`` (a RowLocations or a tuple)."""
    if isinstance(where, RowLocations):
        return where[np.asarray(index, dtype=np.int64)]
    return tuple(where[i] for i in index) if where else ()


@dataclass(frozen=True, eq=False)
class DragSweep:
    """Body speed [m/s | rad/s] against resisting force [N | N·m] for one DOF."""
    dof: str
    source: str
    kind: str
    speeds: np.ndarray
    forces: np.ndarray
    uncertainties: np.ndarray
    where: tuple[str, ...] | RowLocations  # path:line of each point
    code: str | None = None
    rho: float | None = None
    conventions: CfdConventions = CfdConventions()
    inputs: tuple[InputFile, ...] = ()
    assumptions: tuple[str, ...] = ()
    runs: tuple[RunRecord, ...] = ()
    options: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in ("speeds", "forces", "uncertainties"):    # read-only; copied if not
            object.__setattr__(self, name, frozen_array(getattr(self, name)))


def convention_assumptions(conv: CfdConventions, dof: str) -> list[str]:
    out = []
    if "velocity" not in conv.stated:
        out.append("speed taken as the body's velocity (not stated)")
    if "force" not in conv.stated:
        out.append("force taken as resisting the motion, positive for positive speed "
                   "(not stated)")
    if "axes" not in conv.stated:
        out.append("CFD axes taken as Fossen body axes FRD (not stated)")
    if dof in ROTATIONAL and conv.moment_point is None:
        out.append("moments taken about the spec's reference point (not stated)")
    return out


def axis_sign(axes: str, dof: str) -> int:
    """Sign between the CFD axis along a DOF and the Fossen axis (±1)."""
    k = DOFS.index(dof) % 3
    for row in axes_matrix(axes):
        if row[k] != 0:
            return row[k]
    raise AssertionError("axes matrix is a signed permutation")


def to_body(speed: np.ndarray, force: np.ndarray, conv: CfdConventions, dof: str):
    """File speed and force → Fossen body velocity and resisting force R (τ = −R)."""
    a = axis_sign(conv.axes, dof)
    s_v = (-1.0 if conv.velocity == "inflow" else 1.0) * a
    s_r = s_v if conv.force == "resisting" else -a
    # one new array each (a long sweep is not copied for every sign)
    return np.multiply(speed, s_v, dtype=float), np.multiply(force, s_r, dtype=float)


def check_dissipative(dof: str, v: np.ndarray, r: np.ndarray, where, path: str) -> None:
    moving = v != 0
    wrong = moving & (r * v < 0)
    if moving.sum() and wrong.sum() * 2 > moving.sum():
        raise FitError(f"{dof}: the forces have the wrong sign for the speeds at "
                       f"{int(wrong.sum())} of {int(moving.sum())} points (they push the body "
                       "along its motion)", path,
                       hint="state the convention: --force on-body if the file holds the "
                            "force on the body, --velocity inflow if the speed is the "
                            "fluid's")
    bad = np.flatnonzero(wrong)
    for i in bad[:MAX_POINT_WARNINGS]:
        warnings.warn(f"{where[i]}: {dof} force {r[i]:.4g} has the wrong sign for speed "
                      f"{v[i]:.4g}", FitWarning, stacklevel=3)
    if len(bad) > MAX_POINT_WARNINGS:        # a huge table: one line, not one per row
        warnings.warn(f"{path}: {dof}: {len(bad) - MAX_POINT_WARNINGS} more points with the "
                      "wrong sign", FitWarning, stacklevel=3)


def pick_column(table: Table, dof: str, selector: str | None):
    if selector:
        return table.column(selector)
    ys = table.columns[1:]
    if len(ys) == 1:
        return ys[0]
    hits = [c for c in ys if _named_for(c, dof)]
    if len(hits) == 1:
        return hits[0]
    names = ", ".join(f"'{c.name}'" for c in ys)
    raise UnitError(f"cannot tell which column holds the {dof} force", table.path,
                    table.header_line, hint=f"name it with --column; the columns are {names}")


def _named_for(column, dof: str) -> bool:
    return bool(set(re.findall(r"[a-z]+", column.name.lower())) & set(_ALIASES[dof]))


def dofs_in_table(table: Table) -> list[str]:
    """The DOFs a sweep table has a column for by name, among those its x column fits."""
    rotational = table.x_kind == "angular_rate"
    return [dof for dof in DOFS if (dof in ROTATIONAL) == rotational
            and sum(_named_for(c, dof) for c in table.columns[1:]) == 1]


def _speed_dimension(dof: str) -> str:
    return "angular_velocity" if dof in ROTATIONAL else "velocity"


def _force_dimension(dof: str) -> str:
    return "moment" if dof in ROTATIONAL else "force"


def _finite(values, table: Table, column) -> None:
    bad = np.flatnonzero(~np.isfinite(values))
    if len(bad):
        i = int(bad[0])
        raise ParseError(f"column '{column.name}' holds a non-finite value "
                         f"({column.values[i]})", table.path, table.line_of_row(i),
                         hint="the run diverged or the export is damaged; re-run it or cut "
                              "the history")


def sweep_from_table(table: Table, dof: str, source: str, conventions: CfdConventions,
                     column: str | None = None, kind: str = "cfd", rho: float | None = None,
                     code: str | None = None, min_points: int = 2) -> DragSweep:
    """A sweep table (first column a speed) → the DOF's sweep."""
    if table.is_history:
        raise ParseError(f"this is a monitor history of one run (first column "
                         f"'{table.x.header}'), not a sweep", table.path, table.header_line,
                         hint="list the run files with their speeds in a sweep file")
    if table.x_kind not in ("speed", "angular_rate"):
        raise ParseError(f"the first column '{table.x.header}' is a {table.x_kind}, not a speed",
                         table.path, table.header_line)
    col = pick_column(table, dof, column)
    speed = table.x.si(table.path, _speed_dimension(dof))
    force = col.si(table.path, _force_dimension(dof))
    _finite(speed, table, table.x)
    _finite(force, table, col)
    where = RowLocations(table.path, table.row_lines)
    distinct = distinct_at_most(speed[speed != 0], min_points)
    if distinct < min_points:
        raise FitError(f"{dof}: {distinct} distinct non-zero "
                       f"speed(s); a damping fit needs at least {min_points}", table.path,
                       hint="add runs at more speeds")
    v, r = to_body(speed, force, conventions, dof)
    del speed, force
    check_dissipative(dof, v, r, where, table.path)
    assumptions = convention_assumptions(conventions, dof) + _unit_assumptions(table, col)
    v.setflags(write=False)                  # handed over without a copy
    r.setflags(write=False)
    no_uncertainty = np.broadcast_to(0.0, v.shape)       # read-only, no memory per row
    return DragSweep(dof, source, kind, v, r, no_uncertainty, where, code, rho, conventions,
                     (InputFile.of(table.path, table.format),), tuple(assumptions),
                     options={"column": col.header})


def distinct_at_most(values: np.ndarray, limit: int) -> int:
    """The number of distinct values, counted only up to ``limit`` (no sort of a huge
    column when its first values already differ)."""
    head = len(np.unique(values[:10_000]))
    if head >= limit or len(values) <= 10_000:
        return min(head, limit)
    return min(len(np.unique(values)), limit)


def _unit_assumptions(table: Table, *cols) -> list[str]:
    out = []
    for c in (table.x,) + cols:
        if c.unit_source == "si-assumed":
            out.append(f"{table.path}: column '{c.name}' taken as SI (--units si)")
        elif c.unit_source == "user":
            out.append(f"{table.path}: column '{c.name}' in {c.unit_text} (given by the user)")
    return out


def _time_axis(table: Table, required: bool) -> np.ndarray | None:
    """The time of each sample [s]: the x column, or Fluent's trailing flow-time column."""
    candidates = [table.x] if table.x_kind == "time" else []
    candidates += [c for c in table.columns if "flow-time" in c.name.lower()]
    for col in candidates:
        if col.unit is not None or required:
            return col.si(table.path, "time")
    if required:
        raise ParseError("a time window needs a time column, and this history has none",
                         table.path, table.header_line)
    return None


def run_value(table: Table, column, criteria: Criteria, force: bool = False,
              periods: int = 3, values: np.ndarray | None = None,
              time_window: tuple[float, float] | None = None) -> ConvergedValue:
    """The converged value of one run's monitor history; refuses an unconverged run.

    Steady histories (x = iteration): the flat last window.  Transient ones (x = time or
    time step): the mean over ``time_window`` [s] when given, else over the last whole
    periods.  ``values`` are the column in SI when the caller has converted them.  A
    non-finite value anywhere in the column means the run diverged: refused at its line.
    """
    y = column.values if values is None else values
    _finite(y, table, column)
    if time_window is not None:
        result = window_value(_time_axis(table, True), y, *time_window)
    elif table.x_kind in ("time", "time_step"):
        result = periodic_value(y, _time_axis(table, False), periods, criteria)
    else:
        result = steady_value(y, criteria)
    if not result.converged and not force:
        raise ConvergenceError(f"column '{column.name}' has not converged: {result.reason}",
                               table.path, table.line_of_row(min(result.first,
                                                                 table.n_rows - 1)),
                               hint="run more iterations, widen the criteria, or force it "
                                    "(--force-unconverged)")
    return result


def sweep_from_file(sweep: SweepFile, criteria: Criteria | None = None, units=None,
                    force: bool = False, min_points: int = 2) -> DragSweep:
    """A sweep file: one monitor history (or report table) per run → the DOF's sweep."""
    if sweep.table is not None:
        unit_opt = units if units is not None else (dict(sweep.units) or None)
        table = registry.read(sweep.table, families=("table",), units=unit_opt)
        result = sweep_from_table(table, sweep.dof, sweep.source, sweep.conventions,
                                  sweep.column, sweep.kind, sweep.rho, sweep.code, min_points)
        return replace(result, inputs=(InputFile.of(sweep.path, "sweep-file"),) + result.inputs)
    crit = criteria or Criteria(**{k: (int(v) if k == "window" else v)
                                   for k, v in sweep.convergence.items()})
    merged_units = dict(sweep.units)
    if isinstance(units, dict):
        merged_units.update(units)
    unit_opt = units if isinstance(units, str) else merged_units
    speeds, forces, errs, where, records, inputs = [], [], [], [], [], [InputFile.of(
        sweep.path, "sweep-file")]
    assumptions = convention_assumptions(sweep.conventions, sweep.dof)
    for run in sweep.runs:
        data = registry.read(run.file, families=("table", "report"), units=unit_opt)
        inputs.append(InputFile.of(run.file, data.format))
        selector = run.column or sweep.column
        if isinstance(data, ReportTable):
            entry = data.entry(selector or sweep.dof)
            if entry.unit is None or entry.unit.dimension != _force_dimension(sweep.dof):
                raise UnitError(f"report '{entry.name}' is in {entry.unit_text or 'no unit'}, "
                                f"not a {_force_dimension(sweep.dof)}", data.path, entry.line)
            value = entry.value * entry.unit.factor
            records.append(RunRecord(run.file, run.speed, value, None, "report", True))
            speeds.append(run.speed), forces.append(value), errs.append(0.0)
            where.append(f"{data.path}:{entry.line}")
            continue
        if not data.is_history:
            raise ParseError("a run file of a sweep file must be one run's monitor history, "
                             f"but its first column '{data.x.header}' is a {data.x_kind}",
                             sweep.path, run.line)
        col = pick_column(data, sweep.dof, selector)
        y = col.si(data.path, _force_dimension(sweep.dof))
        assumptions += _unit_assumptions(data, col)
        try:
            result = run_value(data, col, crit, force or run.force, values=y,
                               time_window=run.time_window or sweep.time_window)
        except ConvergenceError as exc:
            records.append(RunRecord(run.file, run.speed, None, None, "not-converged", False,
                                     str(exc)))
            warnings.warn(f"{sweep.path}:{run.line}: run excluded: {exc}", FitWarning,
                          stacklevel=2)
            continue
        note = "" if result.converged else f"forced: {result.reason}"
        if run.residuals:
            hist = registry.read(run.residuals, families=("residuals",))
            inputs.append(InputFile.of(run.residuals, hist.format))
            ok, why = residuals_status(hist.values, target=1e-3)
            if not ok:
                note = (note + "; " if note else "") + f"monitor flat but residuals high: {why}"
        status = result.status if not note.startswith("monitor") else "flat-residuals-high"
        records.append(RunRecord(run.file, run.speed, result.value, result.uncertainty,
                                 status, True, note))
        speeds.append(run.speed)
        forces.append(result.value)
        errs.append(result.uncertainty)
        where.append(f"{data.path}:{data.line_of_row(result.first)}")
    used = len(speeds)
    if len({s for s in speeds if s != 0}) < min_points:
        excluded = [r.file for r in records if not r.used]
        raise FitError(f"{sweep.dof}: {used} usable run(s); a damping fit needs at least "
                       f"{min_points} distinct non-zero speeds", sweep.path,
                       hint=("excluded as not converged: " + ", ".join(excluded)) if excluded
                       else "add runs at more speeds")
    v, r = to_body(np.array(speeds), np.array(forces), sweep.conventions, sweep.dof)
    check_dissipative(sweep.dof, v, r, where, sweep.path)
    return DragSweep(sweep.dof, sweep.source, sweep.kind, v, r, np.array(errs), tuple(where),
                     sweep.code, sweep.rho, sweep.conventions, tuple(inputs),
                     tuple(dict.fromkeys(assumptions)), tuple(records),
                     options={"column": sweep.column, "window": crit.window,
                              "rel_range": crit.rel_range, "rel_drift": crit.rel_drift})


def require_moment_point(dof: str, moment_point, reference_point, path: str | None) -> None:
    """Rotational sweeps must have their moments about the spec's reference point."""
    if dof in ROTATIONAL and moment_point is not None and reference_point is not None:
        if not np.allclose(moment_point, reference_point, atol=1e-9):
            raise ConventionError(
                f"{dof} moments are about {list(moment_point)} but the spec's reference point "
                f"is {list(reference_point)}", path,
                hint="moving a rotation's moment needs the whole motion; re-run the CFD "
                     "about the reference point or give the spec that reference point")
