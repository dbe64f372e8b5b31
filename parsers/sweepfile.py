"""Sweep files: a small YAML listing the run files of one CFD sweep with their speeds.

::

    auvmodel_sweep: 1
    source: starccm            # the source's name in the spec
    code: STAR-CCM+
    dof: surge
    rho: 1023.0                # kg/m^3 used in the CFD
    conventions: {velocity: inflow, force: on-body, axes: FRD, moment_point: [0, 0, 0]}
    speed_unit: m/s
    column: Drag Monitor       # the force column of each run file
    units: {fz: N}             # units of columns that carry none (Fluent)
    convergence: {window: 100, rel_range: 0.005, rel_drift: 0.001}
    runs:
      - {speed: 0.1, file: surge/run_0.1ms.csv}
      - {speed: 0.2, file: surge/run_0.2ms.csv, force: true, residuals: run.trn}
      - {speed: 0.3, file: surge/run_0.3ms.csv, time_window: [2.0, 3.0]}   # transient [s]

Instead of ``runs``, ``table: FILE`` names a sweep table (one row per run) that the file's
source name, density, units and conventions apply to.  Paths are relative to the sweep file.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

from . import schema
from .errors import UnitError
from .plausibility import check_density
from .records import CfdConventions, SweepFile, SweepRun
from .registry import register_format
from .units import lookup
from .yamlfile import load

TOP_KEYS = {"auvmodel_sweep", "source", "code", "dof", "rho", "conventions", "speed_unit",
            "column", "units", "runs", "table", "convergence", "kind", "time_window"}
RUN_KEYS = {"speed", "file", "column", "residuals", "force", "time_window"}
CONVENTION_KEYS = {"velocity", "force", "axes", "moment_point"}
CONVERGENCE_KEYS = {"window", "rel_range", "rel_drift", "abs_tol", "scale"}


def parse_conventions(raw: dict, where=None) -> CfdConventions:
    """Conventions from a mapping (sweep file or CLI); ``where(msg, key)`` builds errors."""
    def fail(msg, key, hint=None):
        if where is None:
            return UnitError(msg, hint=hint)
        return where(msg, key, hint)
    velocity = raw.get("velocity", "body")
    if velocity not in ("body", "inflow"):
        raise fail(f"velocity must be 'body' or 'inflow', not {velocity!r}", "velocity")
    force = raw.get("force", "resisting")
    if force not in ("resisting", "on-body"):
        raise fail(f"force must be 'resisting' or 'on-body', not {force!r}", "force")
    axes = str(raw.get("axes", "FRD")).upper()
    if not valid_axes(axes):
        raise fail(f"axes {axes!r} is not a right-handed set of body directions", "axes",
                   "give the directions of CFD x, y, z as three letters from F/B, R/L, D/U, "
                   "e.g. FRD (Fossen) or FLU (z up)")
    point = raw.get("moment_point")
    if point is not None:
        if (not isinstance(point, (list, tuple)) or len(point) != 3
                or not all(isinstance(v, (int, float)) for v in point)):
            raise fail("moment_point must be three numbers [m]", "moment_point")
        point = tuple(float(v) for v in point)
    stated = frozenset(k for k in CONVENTION_KEYS if raw.get(k) is not None)
    return CfdConventions(velocity, force, axes, point, stated)


_AXIS_VECTORS = {"F": (1, 0, 0), "B": (-1, 0, 0), "R": (0, 1, 0), "L": (0, -1, 0),
                 "D": (0, 0, 1), "U": (0, 0, -1)}


def axes_matrix(axes: str) -> list[list[int]]:
    """Rows: the Fossen (FRD) components of the CFD x, y, z unit vectors."""
    return [list(_AXIS_VECTORS[c]) for c in axes]


def valid_axes(axes: str) -> bool:
    if len(axes) != 3 or any(c not in _AXIS_VECTORS for c in axes):
        return False
    a = axes_matrix(axes)
    det = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
           - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
           + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    return det == 1


def read_sweep_file(path: str | Path, *, units: Mapping[str, str] | str | None = None
                    ) -> SweepFile:
    """Read a sweep file (see the module docstring).

    ``units`` are column units for the run files given by the caller (``--units``): they
    override the file's ``units:``, and a single unit (``si``) stands for every column.
    """
    doc = load(path)
    schema.version(doc, "auvmodel_sweep")
    data = schema.mapping(doc, doc.data, allowed=TOP_KEYS)
    base = Path(path).resolve().parent
    if ("runs" in data) == ("table" in data):
        raise doc.error("a sweep file needs either 'runs' or 'table'",
                        hint="list the run files under 'runs', or name a sweep table")
    for key in ("source", "dof"):
        if key not in data:
            raise doc.error(f"the key '{key}' is missing", hint="see the sweep-file format "
                            "in the README")
    dof = schema.dof(doc, data["dof"], "dof")
    rho = schema.number(doc, data.get("rho"), "rho", positive=True, optional=True)
    check_density(rho, "rho", doc.path, doc.line("rho"))
    conv_raw = schema.mapping(doc, data.get("conventions") or {}, "conventions",
                              allowed=CONVENTION_KEYS)
    conventions = parse_conventions(
        conv_raw, lambda msg, key, hint: doc.error(msg, "conventions", key, hint=hint))
    speed_unit = str(data.get("speed_unit", "rad/s" if dof in ("roll", "pitch", "yaw")
                              else "m/s"))
    unit = lookup(speed_unit)
    if unit is None or unit.dimension not in ("velocity", "angular_velocity"):
        raise doc.error(f"speed_unit {speed_unit!r} is not a speed or angular rate",
                        "speed_unit")
    column_units = {str(k): str(v) for k, v in
                    schema.mapping(doc, data.get("units") or {}, "units").items()}
    if units is not None:
        column_units.update({"*": units} if isinstance(units, str) else
                            {str(k): str(v) for k, v in units.items()})
    convergence = schema.mapping(doc, data.get("convergence") or {}, "convergence",
                                 allowed=CONVERGENCE_KEYS)
    convergence = {k: schema.number(doc, v, "convergence", k, positive=True)
                   for k, v in convergence.items()}
    table = None
    if "table" in data:
        table = (base / str(data["table"])).resolve()
        if not table.is_file():
            raise doc.error(f"sweep table '{data['table']}' does not exist", "table",
                            hint="paths are relative to the sweep file")
        table = str(table)
    elif not isinstance(data["runs"], list) or not data["runs"]:
        raise doc.error("'runs' must be a non-empty list", "runs")
    runs = []
    for i, run in enumerate(data.get("runs") or []):
        schema.mapping(doc, run, "runs", i, allowed=RUN_KEYS)
        if "speed" not in run or "file" not in run:
            raise doc.error("a run needs 'speed' and 'file'", "runs", i)
        speed = schema.number(doc, run["speed"], "runs", i, "speed") * unit.factor
        file = (base / str(run["file"])).resolve()
        if not file.is_file():
            raise doc.error(f"run file '{run['file']}' does not exist", "runs", i,
                            hint="paths are relative to the sweep file")
        residuals = run.get("residuals")
        if residuals is not None:
            residuals = str((base / str(residuals)).resolve())
        runs.append(SweepRun(speed, str(file), doc.line("runs", i), run.get("column"),
                             residuals, bool(run.get("force", False)),
                             _time_window(doc, run.get("time_window"), "runs", i)))
    return SweepFile(str(path), str(data["source"]), dof, data.get("code"), rho, conventions,
                     unit.symbol, data.get("column"), column_units,
                     tuple(runs), convergence, str(data.get("kind", "cfd")), table,
                     _time_window(doc, data.get("time_window")))


def _time_window(doc, value, *keys):
    """``[t_start, t_end]`` in seconds, or None."""
    if value is None:
        return None
    keys = keys + ("time_window",)
    if not isinstance(value, list) or len(value) != 2:
        raise doc.error("time_window must be [start, end] in seconds", *keys)
    lo, hi = (schema.number(doc, v, *keys) for v in value)
    if hi <= lo:
        raise doc.error("time_window must end after it starts", *keys)
    return (lo, hi)


def _sniff(lines: list[str]) -> float:
    return 1.0 if any(line.startswith("auvmodel_sweep:") for line in lines[:40]) else 0.0


register_format("sweep-file", (".yaml", ".yml"), read_sweep_file, _sniff,
                description="auvmodel sweep file (YAML list of run files and speeds)",
                family="sweep-file")

__all__ = ["read_sweep_file", "parse_conventions", "axes_matrix"]
