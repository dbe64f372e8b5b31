"""Converged values of one monitor-history file (``auvmodel history``)."""
from __future__ import annotations

from auvmodel.parsers import registry
from auvmodel.parsers.errors import ParseError

from auvmodel.pipeline.damping.convergence import Criteria
from auvmodel.pipeline.damping.sweep import run_value


def history_values(path: str, column: str | None, format: str | None, units,
                   criteria: Criteria, periods: int, force: bool,
                   time_window: tuple[float, float] | None = None) -> dict:
    """Value, uncertainty and status of each (or the named) monitor of a history."""
    table = registry.read(path, format, families=("table",), units=units)
    if not table.is_history:
        raise ParseError(f"the first column '{table.x.header}' is a {table.x_kind}: this is a "
                         "sweep, not a monitor history", path, table.header_line,
                         hint="fit it with `auvmodel fit-damping`")
    cols = [table.column(column)] if column else [
        c for c in table.columns[1:] if "flow-time" not in c.name.lower()]
    out = {"file": path, "format": table.format, "x": table.x.header, "samples": table.n_rows,
           "monitors": {}}
    for col in cols:
        r = run_value(table, col, criteria, force, periods, time_window=time_window)
        out["monitors"][col.name] = {
            "value": r.value, "uncertainty": r.uncertainty, "unit": col.unit_text,
            "status": r.status, "method": r.method,
            "window_lines": [table.line_of_row(r.first),
                             table.line_of_row(r.first + r.count - 1)],
            "range_percent": None if r.range_rel is None else 100 * r.range_rel,
            "drift_percent": None if r.drift_rel is None else 100 * r.drift_rel,
            **({"reason": r.reason} if r.reason else {})}
    return out
