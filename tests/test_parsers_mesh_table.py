"""The mesh-independence table reader (parsers/mesh_table.py): seed 001 Table 4 as a record,
failed-run markers, column choice and bad tables with their lines."""
from __future__ import annotations

import pytest

from auvmodel.parsers import registry
from auvmodel.parsers.errors import ParseError, UnitError
from auvmodel.parsers.mesh_table import MeshTable, read_mesh_table

from conftest import FIXTURES

TABLE4 = FIXTURES / "seed001" / "mesh_study_table4.csv"


def test_table4_is_read_in_file_order_with_lines_and_si_values():
    t = registry.read(TABLE4)
    assert isinstance(t, MeshTable) and t.format == "mesh-study"
    assert (t.quantity, t.unit, t.face_size_column, t.cells_column) == (
        "drag", "N", "face size", "cells")
    assert [r.line for r in t.rows] == [2, 3, 4, 5, 6, 7, 8]
    assert t.rows[0].face_size == pytest.approx(0.02) and t.rows[0].cells == 5062880
    assert t.rows[0].value == pytest.approx(2108.3)
    last = t.rows[-1]
    assert last.failed and last.marker == "abnormal" and last.face_size == pytest.approx(0.1)
    assert last.cells is None and last.value is None


def test_units_are_converted_and_selectors_choose_columns(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("case,face size (mm);drag (kN);lift (kN)\n".replace(",", ";")
                 + "a;20;2.1;0.1\nb;25;2.2;0.2\n")
    t = read_mesh_table(p, quantity="lift")
    assert t.face_size_column == "face size" and t.cells_column is None
    assert [r.face_size for r in t.rows] == pytest.approx([0.020, 0.025])
    assert [r.value for r in t.rows] == pytest.approx([100.0, 200.0])
    with pytest.raises(ParseError, match="3 candidate quantity columns") as err:
        read_mesh_table(p)
    assert err.value.line == 1


@pytest.mark.parametrize("text, line, error, words", [
    ("", 1, ParseError, "empty table"),
    ("0.01,10\n0.02,11\n", 1, ParseError, "a number, not a header"),
    ("face size (m),drag (N)\n0.01,10,3\n", 2, ParseError, "3 values in a table of 2"),
    ("face size (m),drag (N)\n# c\n0.01,1O.4\n", 3, ParseError, "neither a number"),
    ("face size (m),drag (N)\nfailed,10\n", 2, ParseError, "a run without a mesh size"),
    ("face size,drag (N)\n0.01,10\n", 1, UnitError, "no mesh-size column"),
    ("face size (m),drag (furlong)\n0.01,10\n", 1, UnitError, "unknown unit 'furlong'"),
])
def test_bad_tables_name_the_line(tmp_path, text, line, error, words):
    p = tmp_path / "m.csv"
    p.write_text(text)
    with pytest.raises(error, match=words) as err:
        read_mesh_table(p)
    assert err.value.line == line and err.value.path == str(p)


def test_a_plain_drag_table_is_not_taken_for_a_mesh_study(tmp_path):
    p = tmp_path / "sweep.csv"
    p.write_text("speed (m/s),drag (N)\n0.1,0.27\n0.2,1.06\n")
    assert registry.detect(p).name == "plain-table"
