"""Malformed inputs are refused with the right error type and the right 1-based file line.

The expected lines are those of fixtures/bad/README.md.  Some defects only show when the
data is used (NaN, Infinity, unknown or missing unit) or belong to the fit (one speed,
wrong sign, unconverged history): for those the parser must deliver the values and the
file lines the pipeline's error will name.
"""
from __future__ import annotations

import numpy as np
import pytest

from auvmodel.parsers import registry
from auvmodel.parsers.errors import (AuvModelError, FormatDetectionError, ParseError,
                                     UnitError)
from auvmodel.parsers.records import Table

from conftest import BAD

# file, error type, line (fixtures/bad/README.md), offending text or None
REFUSED_ON_READ = [
    ("starccm-empty.csv", FormatDetectionError, 1, None),
    ("starccm-header-only.csv", ParseError, 2, None),
    ("starccm-non-numeric.csv", ParseError, 57, "56,0.27x3"),
    ("starccm-truncated.csv", ParseError, 152, "151,0.27"),
    ("sweep-missing-run.yaml", ParseError, 15, None),
]


@pytest.mark.parametrize("name, error, line, text", REFUSED_ON_READ,
                         ids=[r[0] for r in REFUSED_ON_READ])
def test_bad_fixture_refused_with_type_and_line(name, error, line, text):
    path = BAD / name
    with pytest.raises(error) as err:
        registry.read(path)
    assert isinstance(err.value, AuvModelError) and isinstance(err.value, ValueError)
    assert (err.value.path, err.value.line) == (str(path), line)
    assert str(err.value).startswith(f"{path}:{line}: ")
    assert err.value.text == text
    assert err.value.hint, "every bad-input error says what to do"


def test_messages_say_what_is_wrong():
    cases = {"starccm-empty.csv": "the file is empty",
             "starccm-header-only.csv": "no data rows",
             "starccm-non-numeric.csv": "'0.27x3' is not a number",
             "starccm-truncated.csv": "truncated (2 of 3 fields, no final newline)",
             "sweep-missing-run.yaml": "'does-not-exist.csv' does not exist"}
    for name, words in cases.items():
        with pytest.raises(AuvModelError, match=words.replace("(", r"\(").replace(")", r"\)")):
            registry.read(BAD / name)


def test_empty_file_with_explicit_format_is_a_parse_error():
    with pytest.raises(ParseError, match="the file is empty") as err:
        registry.read(BAD / "starccm-empty.csv", format="starccm-csv")
    assert err.value.line == 1


@pytest.mark.parametrize("name, row, line, check", [
    ("starccm-nan.csv", 38, 40, np.isnan), ("starccm-infinity.csv", 39, 41, np.isinf)])
def test_non_finite_value_is_kept_with_its_file_line(name, row, line, check):
    t = registry.read(BAD / name)
    drag = t.column("Drag Monitor").si(t.path, "force")
    bad = np.nonzero(~np.isfinite(drag))[0]
    assert bad.tolist() == [row]                       # exactly one, not skipped or zeroed
    assert check(drag[row]) and t.line_of_row(row) == line
    assert t.n_rows == 150 and np.isfinite(np.delete(drag, row)).all()


def test_unknown_unit_refused_when_used():
    path = BAD / "plain-unknown-unit.csv"
    t = registry.read(path)
    assert (t.x.unit_text, t.x.unit, t.x_kind, t.header_line) == ("furlong/fortnight", None,
                                                                   "speed", 1)
    with pytest.raises(UnitError, match="unknown unit 'furlong/fortnight'") as err:
        t.x.si(t.path, "velocity")
    assert str(err.value).startswith(f"{path}")
    assert "--units 'speed=UNIT'" in err.value.hint


def test_missing_unit_refused_when_used_and_accepted_when_given():
    path = BAD / "fluent-no-units.out"
    t = registry.read(path)
    assert t.header_line == 3 and t.column("drag").unit_source == "none"
    with pytest.raises(UnitError, match="column 'drag' has no unit") as err:
        t.column("drag").si(t.path, "force")
    assert str(err.value).startswith(f"{path}")
    t = registry.read(path, units={"drag": "N"})
    assert t.column("drag").si(t.path, "force")[-100:].mean() == pytest.approx(1.06, rel=1e-9)


@pytest.mark.parametrize("name, column, dimension, line", [
    ("plain-unknown-unit.csv", "speed", "velocity", 1),
    ("fluent-no-units.out", "drag", "force", 3)])
def test_unit_errors_name_the_header_line(name, column, dimension, line):
    t = registry.read(BAD / name)
    with pytest.raises(UnitError) as err:
        t.column(column).si(t.path, dimension)
    assert err.value.line == line


def test_one_speed_table_reads_its_single_row_at_line_2():
    t = registry.read(BAD / "plain-one-speed.csv")    # the fit refuses it, not the parser
    assert (t.x_kind, t.n_rows, t.line_of_row(0)) == ("speed", 1, 2)
    assert (t.x.values.tolist(), t.column("surge").values.tolist()) == ([0.3], [2.39])


def test_wrong_sign_table_keeps_every_sign_and_line():
    t = registry.read(BAD / "plain-wrong-sign.csv")
    force = t.column("surge").si(t.path, "force")
    assert (force < 0).all() and (t.x.si(t.path, "velocity") > 0).all()
    assert [t.line_of_row(i) for i in range(t.n_rows)] == [2, 3, 4, 5, 6]
    np.testing.assert_allclose(-force, [0.273, 1.06, 2.39, 4.253, 6.539], rtol=1e-15)


def test_unconverged_history_window_lines_and_drift():
    t = registry.read(BAD / "starccm-unconverged.csv")
    assert t.n_rows == 400 and (t.line_of_row(300), t.line_of_row(399)) == (302, 401)
    y = t.column("Drag").values[-100:]
    mean = y.mean()
    slope = np.polyfit(np.arange(100), y, 1)[0]
    assert (y.max() - y.min()) / mean * 100 == pytest.approx(3.00, abs=0.005)
    assert abs(slope) * 100 / mean * 100 == pytest.approx(3.02, abs=0.005)
    assert (y[0] - y[-1]) / y[0] * 100 == pytest.approx(2.96, abs=0.005)


def test_sweep_with_missing_run_names_the_run_entry():
    with pytest.raises(ParseError) as err:
        registry.read(BAD / "sweep-missing-run.yaml")
    lines = (BAD / "sweep-missing-run.yaml").read_text().splitlines()
    assert "does-not-exist.csv" in lines[err.value.line - 1]
    assert err.value.hint == "paths are relative to the sweep file"


# --- inline: the slow path keeps the file line ---------------------------------------------

@pytest.mark.parametrize("newline, bom", [("\n", False), ("\r\n", False), ("\n", True)])
def test_slow_path_error_line_counts_blank_lines(tmp_path, newline, bom):
    text = ('"Iteration","Drag Monitor: Drag Monitor (N)"\n1,0.5\n\n2,0.4\n\n\n'
            "3,0.3\n4,0.3O\n5,0.3\n")
    path = tmp_path / "gaps.csv"
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.replace("\n", newline).encode())
    with pytest.raises(ParseError, match="'0.3O' is not a number") as err:
        registry.read(path)
    assert err.value.line == 8 and err.value.text == "4,0.3O"


def test_slow_path_row_lines_skip_blank_lines(tmp_path):
    path = tmp_path / "gaps.csv"
    path.write_text("speed (m/s),drag (N)\n\n0.1,NaN\n\n0.2,2\n0.3,3\n\n\n")
    t = registry.read(path)
    assert t.row_lines.tolist() == [3, 5, 6]
    assert np.isnan(t.column("drag").values[0]) and t.column("drag").values[1:].tolist() == [2, 3]


@pytest.mark.parametrize("name, text, line, words", [
    ("ws.out", '"r"\n"Iteration" "drag"\n("Iteration" "drag")\n1 0.5\n\n2 0.4 9\n', 6,
     "3 fields where the header has 2"),
    ("comma.csv", "speed [m/s];drag [N]\n0,1;0,5\n\n0,2;x\n", 4, "'x' is not a number"),
    ("post.csv", "[Name]\nn\n\n[Data]\nVelocity [ m s^-1 ], Drag [ N ]\n1.0, 2.0\n1.5, 2,5\n",
     7, "3 fields where the header has 2"),
    ("mon.csv", '"ACCUMULATED TIMESTEP","USER POINT,Drag X [N]"\n1,2.0\n2,2.1.1\n', 3,
     "'2.1.1' is not a number"),
])
def test_parse_errors_of_each_dialect_name_the_line(tmp_path, name, text, line, words):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ParseError, match=words) as err:
        registry.read(path)
    assert err.value.line == line and str(err.value).startswith(f"{path}:{line}: ")


@pytest.mark.parametrize("rows, line", [
    ("0.1,1,3\n0.2,2,4\n", 2),              # every row: the first one is named
    ("0.1,1\n0.2,2,4\n0.3,3\n", 3),          # one row in the middle
], ids=["every-row", "one-row"])
def test_a_row_with_an_extra_field_is_refused(tmp_path, rows, line):
    path = tmp_path / "extra.csv"
    path.write_text("speed (m/s),drag (N)\n" + rows)
    with pytest.raises(ParseError, match="3 fields where the header has 2") as err:
        registry.read(path)
    assert err.value.line == line


def test_last_line_cut_after_the_delimiter_is_truncated(tmp_path):
    path = tmp_path / "cut.csv"
    path.write_text('"Iteration","Drag Monitor: Drag Monitor (N)"\n1,0.5\n2,')
    with pytest.raises(ParseError, match="truncated") as err:
        registry.read(path)
    assert err.value.line == 3


# --- inline: empty and header-only files in every dialect ----------------------------------

TABLE_FORMATS = ["starccm-csv", "starccm-report", "cfx-mondata", "cfx-post", "fluent-report",
                 "fluent-legacy", "plain-table", "fluent-transcript", "published-fit-csv"]


@pytest.mark.parametrize("fmt", TABLE_FORMATS)
@pytest.mark.parametrize("content", [b"", b"\n  \n\n"], ids=["empty", "blank-lines"])
def test_empty_file_in_every_format_names_line_1(tmp_path, fmt, content):
    path = tmp_path / "empty.dat"
    path.write_bytes(content)
    with pytest.raises(ParseError) as err:
        registry.read(path, format=fmt)
    assert (err.value.path, err.value.line) == (str(path), 1)


@pytest.mark.parametrize("content", [b"", b"\r\n\r\n   \n"])
def test_empty_file_detection_error(tmp_path, content):
    path = tmp_path / "run.csv"
    path.write_bytes(content)
    with pytest.raises(FormatDetectionError, match="the file is empty") as err:
        registry.detect(path)
    assert err.value.line == 1


@pytest.mark.parametrize("fmt, text, line", [
    ("starccm-csv", '"Iteration","Drag Monitor: Drag Monitor (N)"\n', 2),
    ("starccm-csv", '"Iteration","Drag Monitor: Drag Monitor (N)"\r\n\r\n\r\n', 2),
    ("cfx-mondata", '"ACCUMULATED TIMESTEP","USER POINT,Drag X [N]"\n', 2),
    ("cfx-post", "[Name]\nx\n\n[Data]\nVelocity [ m s^-1 ], Drag [ N ]\n\n", 6),
    ("fluent-report", '"d-rfile"\n"Iteration" "d"\n("Iteration" "d")\n', 4),
    ("fluent-legacy", '"Drag"\n"Flow Time" "cd"\n', 3),
    ("plain-table", "# hand-made\nspeed (m/s),drag (N)\n\n", 3),
    ("starccm-report", "Report Name, Value, Unit, \n", 2),
])
def test_header_only_file_names_the_line_after_the_header(tmp_path, fmt, text, line):
    path = tmp_path / "header-only.dat"
    path.write_text(text)
    with pytest.raises(ParseError, match="no (data )?rows") as err:
        registry.read(path, format=fmt)
    assert err.value.line == line


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(ParseError, match="file not found") as err:
        registry.read(tmp_path / "nope.csv")
    assert err.value.path == str(tmp_path / "nope.csv")
    with pytest.raises(ParseError, match="file not found"):
        registry.read(tmp_path / "nope.csv", format="plain-table")
    with pytest.raises(ParseError, match="directory"):
        registry.read(tmp_path, format="starccm-report")


def test_refused_files_are_not_modified():
    before = {p.name: p.read_bytes() for p in BAD.iterdir()}
    for name, *_ in REFUSED_ON_READ:
        with pytest.raises(AuvModelError):
            registry.read(BAD / name)
    assert {p.name: p.read_bytes() for p in BAD.iterdir()} == before


def test_table_records_are_read_only():
    t = registry.read(BAD / "starccm-nan.csv")
    assert isinstance(t, Table)
    with pytest.raises(ValueError):
        t.columns[1].values[0] = 0.273                # a NaN cannot be patched in place
    with pytest.raises(ValueError):
        t.row_lines[0] = 1
