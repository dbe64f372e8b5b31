"""The dialects of the one table reader (parsers/dialects.py, parsers/table.py).

Small inline cases are written to ``tmp_path``; the CISCREA fixtures are checked against
the numbers in fixtures/ciscrea/README.md (mean of the last 100 printed samples equals the
seed-000 Table 7 value to 1e-9, sample counts from its convergence table).
"""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from auvmodel.parsers import registry
from auvmodel.parsers.errors import ParseError, UnitError
from auvmodel.parsers.records import ReportTable, Table
from auvmodel.parsers.table import parse_number, split_unit

from conftest import CISCREA, PARSE_REL

KNOT, LBF = 1852.0 / 3600.0, 0.45359237 * 9.80665


def write(tmp_path, name, text, newline="\n", bom=False):
    path = tmp_path / name
    raw = text.replace("\n", newline).encode("utf-8")
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + raw)
    return path


def read(path, **kw) -> Table:
    table = registry.read(path, **kw)
    assert isinstance(table, Table)
    return table


# --- STAR-CCM+ monitor CSV -----------------------------------------------------------------

STAR = '"Iteration","Drag Monitor: Drag Monitor (N)","Cd Monitor: Cd Monitor"\n' \
       "1,1.0E-4,0.5\n2,3.0000000000000003E-4,0.25\n3,-6.138024913162155E-4,0.125\n"


def test_starccm_iteration_history(tmp_path):
    t = read(write(tmp_path, "run.csv", STAR))
    assert (t.format, t.x_kind, t.is_history, t.header_line) == ("starccm-csv", "iteration",
                                                                   True, 1)
    assert [c.name for c in t.columns] == ["Iteration", "Drag Monitor: Drag Monitor",
                                           "Cd Monitor: Cd Monitor"]
    drag = t.column("Drag Monitor")
    assert (drag.unit_text, drag.unit.symbol, drag.unit_source) == ("N", "N", "file")
    # Java Double.toString numbers read bit for bit
    assert drag.values.tolist() == [1.0e-4, 3.0000000000000003e-4, -6.138024913162155e-4]
    assert t.row_lines.tolist() == [2, 3, 4]
    assert t.x.values.tolist() == [1.0, 2.0, 3.0]


def test_starccm_dimensionless_column_has_no_unit_group(tmp_path):
    cd = read(write(tmp_path, "run.csv", STAR)).column("Cd Monitor")
    assert (cd.unit_text, cd.unit.dimension, cd.unit_source) == (None, "dimensionless",
                                                                  "file-dimensionless")
    with pytest.raises(UnitError, match="dimensionless.*expected a force.*--units"):
        cd.si("run.csv", "force")


def test_starccm_physical_time_and_colons_inside_names(tmp_path):
    text = ('"Physical Time: Physical Time (s)",'
            '"InletVel Monitor: Surface Average of Velocity: Magnitude (m/s)"\n'
            "1.0E-4,0.5\n2.0E-4,0.75\n")
    t = read(write(tmp_path, "rh.csv", text))
    assert t.x_kind == "time"
    assert (t.x.name, t.x.unit.symbol) == ("Physical Time: Physical Time", "s")
    vel = t.columns[1]
    assert vel.name == "InletVel Monitor: Surface Average of Velocity: Magnitude"
    assert vel.unit.symbol == "m/s"
    assert_array_equal(t.x.si(t.path, "time"), [1e-4, 2e-4])


def test_starccm_localised_time_column(tmp_path):
    path = write(tmp_path, "Drag_Monitor_绘图.csv",
                 '"时间","Drag Monitor: Drag Monitor (N)"\n1.0E-4,387563.8\n2.0E-4,431382.5\n')
    t = read(path)
    assert (t.x_kind, t.x.name, t.x.unit, t.x.unit_source) == ("time", "时间", None, "none")
    with pytest.raises(UnitError, match="'时间' has no unit"):       # never silently seconds
        t.x.si(t.path, "time")
    t = read(path, units={"时间": "s"})
    assert t.x.unit_source == "user"
    assert_array_equal(t.x.si(t.path, "time"), [1e-4, 2e-4])


@pytest.mark.parametrize("newline, bom", [("\r\n", False), ("\n", True), ("\r\n", True),
                                          ("\r", False)])
def test_starccm_bom_and_line_endings_read_like_plain_lf(tmp_path, newline, bom):
    ref = read(write(tmp_path, "lf.csv", STAR))
    t = read(write(tmp_path, "v.csv", STAR, newline, bom))
    assert t.format == "starccm-csv"
    assert [c.header for c in t.columns] == [c.header for c in ref.columns]
    assert not t.x.header.startswith("\ufeff")
    for a, b in zip(t.columns, ref.columns):
        assert_array_equal(a.values, b.values)
    assert t.row_lines.tolist() == [2, 3, 4]


# (dof, speed, samples, Table 7 value): fixtures/ciscrea/README.md, convergence table
STAR_RUNS = [(dof, f"0.{i + 1}", n, value) for dof, runs in [
    ("surge", [(1249, 0.273), (1453, 1.06), (1073, 2.39), (878, 4.253), (941, 6.539)]),
    ("sway", [(923, 0.5077), (813, 2.011), (1090, 4.4531), (1347, 8.0222), (1342, 12.2759)]),
    ("heave", [(1497, 0.8393), (1291, 3.298), (1013, 7.43), (902, 12.974), (962, 20.745)])]
    for i, (n, value) in enumerate(runs)]
STAR_COLUMN = {"surge": "Drag Monitor", "sway": "Fy Monitor", "heave": "Fz Monitor"}


@pytest.mark.parametrize("dof, v, samples, value", STAR_RUNS)
def test_starccm_fixture_histories(dof, v, samples, value):
    t = read(CISCREA / "starccm" / dof / f"run_{v}ms.csv")
    assert (t.format, t.x_kind, t.n_rows) == ("starccm-csv", "iteration", samples)
    assert t.x.values[0] == 1 and t.x.values[-1] == samples
    assert t.row_lines[0] == 2 and t.row_lines[-1] == samples + 1
    force = t.column(STAR_COLUMN[dof]).si(t.path, "force")
    assert force[-100:].mean() == pytest.approx(value, rel=1e-9)


def test_starccm_yaw_plot_is_an_angular_rate_sweep():
    t = read(CISCREA / "starccm" / "yaw_plot.csv")
    assert (t.x_kind, t.is_history, t.n_rows) == ("angular_rate", False, 8)
    moment = t.column("Yaw Moment")
    assert (moment.unit_text, moment.unit.symbol) == ("N-m", "N.m")
    assert_allclose(t.x.si(t.path, "angular_velocity"), np.arange(1, 9) * 0.5, rtol=1e-15)
    assert_allclose(moment.si(t.path, "moment"),
                    [0.038, 0.149, 0.338, 0.593, 0.932, 1.33, 1.792, 2.381], rtol=1e-15)
    tab = read(CISCREA / "tables" / "table7_yaw_tab.tsv")          # same numbers, CFX units
    assert (tab.format, tab.x_kind, tab.x.unit_text) == ("plain-table", "angular_rate",
                                                         "rad s^-1")
    assert_array_equal(tab.column("yaw").si(tab.path, "moment"), moment.si(t.path))


# --- STAR-CCM+ report table (user macro) ---------------------------------------------------

def test_starccm_report_table_with_trailing_separator(tmp_path):
    path = write(tmp_path, "report.csv", "Report Name, Value, Unit, \nCD_main, 0.0045, \n"
                 "Drag, 12.5, N, \nCD_rudder, -2.9659841497696053E-4, \n")
    rep = registry.read(path)
    assert isinstance(rep, ReportTable) and rep.format == "starccm-report"
    assert [(e.name, e.value, e.unit_text, e.line) for e in rep.entries] == [
        ("CD_main", 0.0045, None, 2), ("Drag", 12.5, "N", 3),
        ("CD_rudder", -2.9659841497696053e-4, None, 4)]
    assert rep.entry("Drag").unit.dimension == "force"
    assert rep.entry("CD_main").unit.dimension == "dimensionless"
    with pytest.raises(UnitError, match="'CD' matches 2 reports"):
        rep.entry("CD")
    path.write_text("Report Name, Value, Unit, \nA, 1.0, \nB, x1, N, \n")
    with pytest.raises(ParseError, match="'x1' is not a number") as err:
        registry.read(path)
    assert err.value.line == 3


# --- ANSYS CFX: cfx5mondata and CFD-Post ---------------------------------------------------

MONDATA = ('"ACCUMULATED TIMESTEP","USER POINT,Drag X [N]","USER POINT,Probe,""Default '
           'Domain"",""x= 1.00E+00,y= 0.00E+00,z= 0.00E+00"",Pressure [Pa]"\n'
           "1,9.17400006e-01,1.01324944e+05\n2,7.12171296e-01,1.01325004e+05\n")


def test_cfx_mondata_quoted_headers_with_commas_and_doubled_quotes(tmp_path):
    t = read(write(tmp_path, "mon.csv", MONDATA))
    assert (t.format, t.x_kind, t.n_rows) == ("cfx-mondata", "iteration", 2)
    assert [c.name for c in t.columns] == [
        "ACCUMULATED TIMESTEP", "USER POINT,Drag X",
        'USER POINT,Probe,"Default Domain","x= 1.00E+00,y= 0.00E+00,z= 0.00E+00",Pressure']
    assert [c.unit_text for c in t.columns] == [None, "N", "Pa"]
    assert t.column("Drag X").si(t.path, "force").tolist() == [0.917400006, 0.712171296]
    assert t.column("Pressure").unit.dimension == "pressure"


@pytest.mark.parametrize("v, samples, value", [("0.1", 287, 0.287), ("0.2", 209, 1.146),
                                               ("0.3", 230, 2.577), ("0.4", 204, 4.579),
                                               ("0.5", 249, 7.222)])
def test_cfx_fixture_histories(v, samples, value):
    t = read(CISCREA / "cfx" / "surge" / f"run_{v}ms.csv")
    assert (t.format, t.n_rows, t.x.values[-1]) == ("cfx-mondata", samples, samples)
    drag = t.column("Drag X").si(t.path, "force")
    assert drag[-100:].mean() == pytest.approx(value, rel=1e-9)
    assert_allclose(t.columns[2].si(t.path, "pressure"), 101325.0, rtol=1e-3)   # synthetic probe


def test_cfd_post_table_stops_at_next_section(tmp_path):
    text = ("\n[Name]\nline probe\n\n[Data]\nVelocity [ m s^-1 ], Drag [ N ]\n"
            "1.0e-01, 2.0e+00\n2.0e-01, 3.0e+00\n\n[Lines]\n0, 1\n")
    t = read(write(tmp_path, "post.csv", text))
    assert (t.format, t.x_kind, t.header_line, t.meta["name"]) == ("cfx-post", "speed", 6,
                                                                    "line probe")
    assert (t.x.unit_text, t.x.unit.symbol) == ("m s^-1", "m/s")
    assert t.row_lines.tolist() == [7, 8]
    assert t.column("Drag").values.tolist() == [2.0, 3.0]


def test_cfd_post_fixture_sweep():
    t = read(CISCREA / "cfx" / "post_sway_heave.csv")
    assert (t.format, t.x_kind, t.header_line, t.n_rows) == ("cfx-post", "speed", 6, 5)
    assert t.meta["name"] == "CISCREA sweep"
    assert_allclose(t.x.si(t.path, "velocity"), [0.1, 0.2, 0.3, 0.4, 0.5], rtol=1e-15)
    assert_allclose(t.column("Sway Force").si(t.path, "force"),
                    [0.537, 2.14, 4.815, 8.561, 13.382], rtol=1e-15)
    assert_allclose(t.column("Heave").si(t.path, "force"),
                    [0.51, 3.319, 7.47, 13.28, 20.751], rtol=1e-15)


# --- ANSYS Fluent --------------------------------------------------------------------------

def test_fluent_steady_report_file(tmp_path):
    t = read(write(tmp_path, "drag-rfile.out", '"drag-rfile"\n"Iteration" "drag"\n'
                   '("Iteration" "drag")\n1 0.08136941547776438\n2 0.06836330010201679\n'))
    assert (t.format, t.x_kind, t.header_line, t.meta["report_file"]) == (
        "fluent-report", "iteration", 3, "drag-rfile")
    drag = t.column("drag")
    assert (drag.unit, drag.unit_source) == (None, "none")          # Fluent writes no units
    assert drag.values.tolist() == pytest.approx([0.08136941547776438, 0.06836330010201679],
                                                 rel=PARSE_REL, abs=0)
    assert t.row_lines.tolist() == [4, 5]


def test_fluent_transient_report_with_truncated_second_line(tmp_path):
    t = read(write(tmp_path, "cd-rfile.out", '"cd-rfile"\n"Time Step" "cd etc.."\n'
                   '("Time Step" "cd" "flow-time")\n0 2.766960540211561e-28 0\n'
                   "1 0.2157319004382198 0.0005\n2 0.21 0.6000000000000001\n"))
    assert (t.x_kind, t.is_history) == ("time_step", True)
    assert [c.name for c in t.columns] == ["Time Step", "cd", "flow-time"]   # line 3 wins
    assert t.column("flow-time").values.tolist() == [0.0, 0.0005, 0.6000000000000001]
    assert t.column("cd").values[0] == 2.766960540211561e-28


@pytest.mark.parametrize("v, samples, value", [("0.1", 683, 0.8393), ("0.2", 524, 3.298),
                                               ("0.3", 595, 7.43), ("0.4", 544, 12.974),
                                               ("0.5", 814, 20.745)])
def test_fluent_fixture_reports_need_the_unit_given(v, samples, value):
    path = CISCREA / "fluent" / "heave" / f"fz-{v}ms-rfile.out"
    with pytest.raises(UnitError, match="'fz' has no unit"):
        read(path).column("fz").si(str(path), "force")
    t = read(path, units={"fz": "N", "fx": "N"})
    assert (t.n_rows, t.column("fz").unit_source) == (samples, "user")
    assert t.column("fz").si(t.path, "force")[-100:].mean() == pytest.approx(value, rel=1e-9)


def test_fluent_legacy_monitor_crlf(tmp_path):
    path = write(tmp_path, "cd-1-history", '"Drag Convergence"\n"Flow Time" "cd"\n'
                 "5.00000e-03     7.61066e-02\n1.00000e-02     2.74378e-03\n", "\r\n")
    t = read(path)
    assert (t.format, t.x_kind, t.header_line, t.meta["title"]) == (
        "fluent-legacy", "time", 2, "Drag Convergence")
    assert t.x.values.tolist() == [5e-3, 1e-2]
    assert t.column("cd").values.tolist() == [7.61066e-2, 2.74378e-3]


# --- plain tables --------------------------------------------------------------------------

@pytest.mark.parametrize("name, text", [
    ("c.csv", "speed (m/s),drag (N)\n0.1,0.273\n0.2,1.06\n"),
    ("s.csv", "speed [m/s];drag [N]\n0.1;0.273\n0.2;1.06\n"),
    ("t.tsv", "speed [ m s^-1 ]\tdrag [ N ]\n0.1\t0.273\n0.2\t1.06\n"),
    ("d.csv", "speed [m/s];drag [N]\n0,1;0,273\n0,2;1,06\n"),            # decimal commas
    ("f.dat", "speed (m/s),drag (N)\n0.1D+00,0.273d0\n0.2,0.106D+01\n"),  # Fortran exponents
    ("h.csv", "# sweep typed by hand\nspeed (m/s), drag (N)\n0.1, 0.273\n0.2, 1.06\n"),
])
def test_plain_table_delimiters_and_unit_styles(tmp_path, name, text):
    t = read(write(tmp_path, name, text))
    assert (t.format, t.x_kind, t.is_history) == ("plain-table", "speed", False)
    assert [c.name for c in t.columns] == ["speed", "drag"]
    assert (t.x.unit.symbol, t.column("drag").unit.symbol) == ("m/s", "N")
    assert_allclose(t.x.si(t.path, "velocity"), [0.1, 0.2], rtol=1e-15)
    assert_allclose(t.column("drag").si(t.path, "force"), [0.273, 1.06], rtol=1e-15)


def test_plain_decimal_comma_when_first_row_has_no_comma(tmp_path):
    t = read(write(tmp_path, "z.csv", "speed [m/s];surge [N]\n0;0\n0,1;0,287\n0,2;1,146\n"))
    assert_allclose(t.column("surge").values, [0.0, 0.287, 1.146], rtol=1e-15)


@pytest.mark.parametrize("name", ["table7_starccm.csv", "table7_cfx_semicolon.csv",
                                  "ftps_kts.csv"])
def test_plain_fixture_tables_in_si(name):
    t = read(CISCREA / "tables" / name)
    assert (t.x_kind, t.n_rows) == ("speed", 5)
    speed, surge = t.x.si(t.path, "velocity"), t.column("surge").si(t.path, "force")
    expected = [0.287, 1.146, 2.577, 4.579, 7.222] if "cfx" in name else \
        [0.273, 1.06, 2.39, 4.253, 6.539]
    assert_allclose(speed, [0.1, 0.2, 0.3, 0.4, 0.5], rtol=1e-9)   # ftps: 10 digits printed
    assert_allclose(surge, expected, rtol=1e-9)


# --- numbers -------------------------------------------------------------------------------

@pytest.mark.parametrize("text, value", [
    ("0.1234D+02", 12.34), ("1D5", 1e5), ("1.5d-1", 0.15), ("-2.5D0", -2.5),
    ("1.0E-4", 1e-4), ("3.0000000000000003E-4", 3.0000000000000003e-4), (" 7 ", 7.0),
    ("Infinity", np.inf), ("-Infinity", -np.inf), ("+Infinity", np.inf), ("inf", np.inf),
    ("1.#INF", np.inf), ("-1.#INF", -np.inf)])
def test_parse_number(text, value):
    assert parse_number(text) == value


@pytest.mark.parametrize("text", ["NaN", "nan", "-nan", "1.#QNAN", "-1.#IND", "", "  "])
def test_parse_number_nan_and_empty(text):
    assert np.isnan(parse_number(text))


@pytest.mark.parametrize("text", ["1_000", "0.27x3", "1,5", "D5", "--1"])
def test_parse_number_refuses(text):
    with pytest.raises(ValueError):
        parse_number(text)


def test_nan_and_infinity_cells_read_as_floats(tmp_path):
    t = read(write(tmp_path, "r.csv", '"Iteration","D Monitor: D (N)"\n1,NaN\n2,Infinity\n'
                   "3,-Infinity\n4,1.5\n"))
    d = t.columns[1].values
    assert np.isnan(d[0]) and d[1] == np.inf and d[2] == -np.inf and d[3] == 1.5


@pytest.mark.parametrize("header, name, unit", [
    ("Drag Monitor: Drag Monitor (N)", "Drag Monitor: Drag Monitor", "N"),
    ("Line Probe: Direction [1,0,0] (m)", "Line Probe: Direction [1,0,0]", "m"),
    ("Velocity [ m s^-1 ]", "Velocity", "m s^-1"), ("Cd Monitor: Cd Monitor", None, None),
    ("(N)", None, None)])
def test_split_unit_takes_the_last_bracket_group(header, name, unit):
    assert split_unit(header) == (name or header, unit)


# --- x column, column selection, SI conversion, --units ------------------------------------

@pytest.mark.parametrize("header, kind", [
    ("Iteration", "iteration"), ("Time Step", "time_step"), ("ACCUMULATED TIMESTEP", "iteration"),
    ("Physical Time: Physical Time (s)", "time"), ("Flow Time", "time"), ("时间", "time"),
    ("t (ms)", "time"), ("speed (m/s)", "speed"), ("Velocity [ m s^-1 ]", "speed"),
    ("u (knot)", "speed"), ("U", "speed"), ("yaw rate (deg/s)", "angular_rate"),
    ("Angular Velocity", "angular_rate"), ("r", "angular_rate"), ("omega (rpm)", "angular_rate"),
    ("x (m)", "position"), ("y [ m ]", "position")])
def test_x_kind_classification(tmp_path, header, kind):
    t = read(write(tmp_path, "x.csv", f"{header},drag (N)\n1,2\n2,3\n"), format="plain-table")
    assert t.x_kind == kind
    assert t.is_history == (kind in ("iteration", "time_step", "time"))


def test_unclassifiable_x_column_and_x_kind_override(tmp_path):
    path = write(tmp_path, "x.csv", "case,drag (N)\n1,2\n")
    with pytest.raises(ParseError, match="cannot tell what the first column 'case'") as err:
        read(path)
    assert err.value.line == 1
    assert read(path, x_kind="speed").x_kind == "speed"


def test_column_selection(tmp_path):
    t = read(CISCREA / "starccm" / "surge" / "run_0.1ms.csv")
    assert t.column("Drag Monitor: Drag Monitor").index == 1                 # name
    assert t.column("Side Force Monitor: Force (N)").index == 2              # header
    assert t.column("drag monitor").index == 1                               # substring
    assert t.column("Iteration").index == 0
    assert t.column("iter").index == 0                                      # x too
    for selector, what in [("Monitor", "matches several columns"), ("lift", "matches no")]:
        with pytest.raises(ParseError, match=what) as err:
            t.column(selector)
        assert err.value.line == 1 and "'Side Force Monitor: Force'" in err.value.hint


def test_si_refuses_wrong_dimension_and_accepts_a_tuple(tmp_path):
    t = read(CISCREA / "starccm" / "surge" / "run_0.1ms.csv")
    drag = t.column("Drag")
    with pytest.raises(UnitError, match="is a force \\(N\\), expected a velocity") as err:
        drag.si(t.path, "velocity")
    assert err.value.path == t.path
    first = drag.si(t.path, ("force", "moment"))[0]
    assert first == pytest.approx(-0.01709484143080272, rel=1e-15)
    assert not drag.values.flags.writeable


def test_si_refuses_unknown_and_absent_units(tmp_path):
    t = read(write(tmp_path, "u.csv", "speed (furlong/fortnight),drag\n1,2\n"))
    with pytest.raises(UnitError, match="unknown unit 'furlong/fortnight'"):
        t.x.si(t.path, "velocity")
    with pytest.raises(UnitError, match="column 'drag' has no unit.*--units 'drag=UNIT'"):
        t.column("drag").si(t.path, "force")


def test_units_override_by_column(tmp_path):
    path = write(tmp_path, "k.csv", "speed (knot),drag,lift (N)\n2,3,4\n")
    t = read(path, units={"drag": "lbf"})
    assert (t.column("drag").unit_source, t.column("lift").unit_source) == ("user", "file")
    assert t.column("drag").si(t.path, "force")[0] == pytest.approx(3 * LBF, rel=1e-12)
    assert t.x.si(t.path, "velocity")[0] == pytest.approx(2 * KNOT, rel=1e-12)
    assert read(path, units={"lift": "kN"}).column("lift").si(t.path, "force")[0] == 4000.0
    with pytest.raises(UnitError, match="--units gives 'furlong' for column 'drag'") as err:
        read(path, units={"drag": "furlong"})
    assert err.value.line == 1


@pytest.mark.parametrize("units", ["si", "SI", {"*": "si"}])
def test_units_si_applies_only_to_columns_without_a_unit(tmp_path, units):
    t = read(write(tmp_path, "s.csv", "speed,drag,lift (kN)\n0.5,3,4\n"), units=units)
    assert [c.unit_source for c in t.columns] == ["si-assumed", "si-assumed", "file"]
    assert t.x.si(t.path, "velocity").tolist() == [0.5]
    assert t.column("drag").si(t.path, "force").tolist() == [3.0]
    assert t.column("lift").si(t.path, "force").tolist() == [4000.0]


def test_units_override_exact_name_wins_over_substring(tmp_path):
    path = write(tmp_path, "c.out", '"r"\n"Iteration" "drag etc.."\n'
                 '("Iteration" "drag" "drag-coef")\n1 2 3\n')
    t = read(path, units={"drag": "N", "drag-coef": "-"})
    assert t.column("drag-coef").unit.dimension == "dimensionless"
