"""Validation of CFD against experiment: the error in percent per speed, its mean and maximum.

error_i = |f_num,i − f_exp,i| / |f_exp,i| × 100 (the convention of seed 001 Tables 5 and 6,
whose rows 1–5 of Table 5 it reproduces).  The case passes when the maximum error is within
a tolerance.

When the table also prints an error column, each printed value is checked against the one
its own drags give.  The allowed difference is, by default, what rounding can explain: the
spread of the error over the inputs rounded to their printed digits (each value ± half a
unit of its last decimal, the four corners evaluated) plus half a unit of the printed
error's last decimal.  A fixed allowance in percentage points can be given instead.  The
decimals are those of the shortest representation of each value, so a value written with
trailing zeros ("10.00", "700") counts one decimal, which only tightens the check.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitError, FitWarning, ParseError
from auvmodel.parsers.records import Column, Table


@dataclass(frozen=True)
class ValidationRow:
    line: int
    x: float                      # first column as written (speed)
    x_si: float | None            # in SI, when its unit is known
    experiment: float             # SI
    numerical: float              # SI
    error_percent: float
    signed_error_percent: float   # (num − exp)/|exp| × 100
    printed_percent: float | None
    allowed_pp: float | None      # allowed |computed − printed| [percentage points]

    @property
    def printed_mismatch(self) -> bool:
        return (self.printed_percent is not None
                and abs(self.error_percent - self.printed_percent) > self.allowed_pp + 1e-12)

    def as_block(self) -> dict[str, Any]:
        return {"line": self.line, "x": self.x, "x_si": self.x_si,
                "experiment": self.experiment, "numerical": self.numerical,
                "error_percent": self.error_percent,
                "signed_error_percent": self.signed_error_percent,
                "printed_error_percent": self.printed_percent,
                "difference_pp": None if self.printed_percent is None
                else self.error_percent - self.printed_percent,
                "allowed_pp": self.allowed_pp, "printed_mismatch": self.printed_mismatch}


@dataclass(frozen=True)
class Validation:
    """Result of :func:`validate`."""
    path: str
    x_name: str
    x_unit: str | None
    experiment_column: str
    numerical_column: str
    unit: str | None
    rows: tuple[ValidationRow, ...]
    tolerance_percent: float
    warnings: tuple[str, ...]

    @property
    def mean_percent(self) -> float:
        return sum(r.error_percent for r in self.rows) / len(self.rows)

    @property
    def max_percent(self) -> float:
        return max(r.error_percent for r in self.rows)

    @property
    def passed(self) -> bool:
        return self.max_percent <= self.tolerance_percent

    @property
    def mismatches(self) -> tuple[int, ...]:
        return tuple(r.line for r in self.rows if r.printed_mismatch)

    def as_block(self) -> dict[str, Any]:
        worst = max(self.rows, key=lambda r: r.error_percent)
        return {"file": self.path, "x": {"column": self.x_name, "unit": self.x_unit},
                "experiment_column": self.experiment_column,
                "numerical_column": self.numerical_column, "unit": self.unit,
                "error_definition": "|numerical - experiment| / |experiment| x 100",
                "rows": [r.as_block() for r in self.rows],
                "mean_error_percent": self.mean_percent,
                "max_error_percent": self.max_percent, "max_error_line": worst.line,
                "tolerance_percent": self.tolerance_percent,
                "result": "pass" if self.passed else "fail",
                "printed_mismatch_lines": list(self.mismatches),
                "warnings": list(self.warnings)}


_EXP_WORDS = ("exp", "test", "tow", "measured")
_NUM_WORDS = ("num", "cfd", "sim", "comput", "calc")
_ERR_WORDS = ("error", "err", "deviation", "diff")


def _decimals(v: float) -> int:
    text = repr(float(v))
    if "e" in text or "E" in text:
        mant, exp = text.lower().split("e")
        d = len(mant.split(".")[1]) if "." in mant else 0
        return max(0, d - int(exp))
    return len(text.split(".")[1]) if "." in text else 0


def _rel(num: float, exp: float) -> float:
    return abs(num - exp) / abs(exp) * 100.0


def rounding_allowance(experiment: float, numerical: float, printed: float) -> float:
    """Largest change of the error [pp] that rounding of the three printed values explains."""
    de, dn = 0.5 * 10.0 ** -_decimals(experiment), 0.5 * 10.0 ** -_decimals(numerical)
    centre = _rel(numerical, experiment)
    spread = max(abs(_rel(numerical + sn * dn, experiment + se * de) - centre)
                 for se in (-1, 1) for sn in (-1, 1))
    return spread + 0.5 * 10.0 ** -_decimals(printed)


def validate(path: str, *, experiment: str | None = None, numerical: str | None = None,
             printed: str | None = None, tolerance_percent: float = 5.0,
             printed_tolerance_pp: float | None = None, format: str | None = None) -> Validation:
    """Compare numerical with experimental values per speed.

    Parameters
    ----------
    path : table (the drag-sweep CSV dialects), first column the speed, then the
        experimental and numerical values with units, optionally a printed error [%].
    experiment, numerical, printed : column selectors; by default the headers naming
        "experiment"/"numerical" (or test/CFD/simulation) and "error".
    tolerance_percent : pass when the largest error is within this [%].
    printed_tolerance_pp : allowed |computed − printed| [percentage points]; by default the
        rounding allowance of :func:`rounding_allowance`.
    """
    options = {} if format is None else {"format": format}
    table: Table = registry.read(path, **options)
    c_exp = _choose(table, experiment, _EXP_WORDS, "experimental")
    c_num = _choose(table, numerical, _NUM_WORDS, "numerical")
    c_err = _choose(table, printed, _ERR_WORDS, "printed error", required=False)
    if c_exp.unit is not None and c_num.unit is not None and \
            c_exp.unit.dimension != c_num.unit.dimension:
        raise ParseError(f"'{c_exp.name}' is a {c_exp.unit.dimension}, '{c_num.name}' a "
                         f"{c_num.unit.dimension}", path, c_num.line,
                         hint="compare like with like")
    f_exp = c_exp.values * (1.0 if c_exp.unit is None else c_exp.unit.factor)
    f_num = c_num.values * (1.0 if c_num.unit is None else c_num.unit.factor)
    xs = table.x.values
    x_si = None if table.x.unit is None else xs * table.x.unit.factor
    notes: list[str] = []
    rows = []
    for i in range(table.n_rows):
        line = table.line_of_row(i)
        e, n = float(f_exp[i]), float(f_num[i])
        if not (math.isfinite(e) and math.isfinite(n)):
            raise ParseError("a missing experimental or numerical value", path, line,
                             hint="give both values for every speed, or drop the row")
        if e == 0:
            raise FitError("experimental value 0: the relative error is undefined", path, line,
                           hint="drop the zero-speed row")
        err = _rel(n, e)
        pr = allowed = None
        if c_err is not None:
            pr = float(c_err.values[i])
            allowed = (printed_tolerance_pp if printed_tolerance_pp is not None
                       else rounding_allowance(float(c_exp.values[i]), float(c_num.values[i]),
                                               pr))
        row = ValidationRow(line, float(xs[i]), None if x_si is None else float(x_si[i]), e, n,
                            err, (n - e) / abs(e) * 100.0, pr, allowed)
        if row.printed_mismatch:
            msg = (f"{path}:{line}: printed error {pr:g} % but the values give {err:.2f} % "
                   f"(difference {err - pr:+.2f} pp, allowed {allowed:.3f} pp)")
            notes.append(msg)
            warnings.warn(msg, FitWarning, stacklevel=2)
        rows.append(row)
    if not rows:
        raise FitError("no rows to validate", path, table.header_line)
    return Validation(str(path), table.x.name, table.x.unit_text, c_exp.name, c_num.name,
                      c_num.unit_text, tuple(rows), float(tolerance_percent), tuple(notes))


def _choose(table: Table, selector: str | None, words: tuple[str, ...], what: str,
            required: bool = True) -> Column | None:
    if selector:
        return table.column(selector)
    hits = [c for c in table.columns[1:] if any(w in c.header.lower() for w in words)]
    if len(hits) == 1:
        return hits[0]
    if not hits and not required:
        return None
    names = ", ".join(f"'{c.name}'" for c in table.columns)
    found = "no column" if not hits else f"{len(hits)} columns"
    raise ParseError(f"{found} looks like the {what} values", table.path, table.header_line,
                     hint=f"name it explicitly; the columns are {names}")
