"""Real solver exports from ../shared/corpus/cfd (see its PROVENANCE.md) are detected as the
right format and parse to the values they hold.

The files are read in place and never copied into the project; every test takes the
``corpus_cfd`` fixture, so the module skips cleanly when the corpus is absent.  Expected
values were read off the files with a text editor (first/last rows, header lines).
"""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from auvmodel.parsers import registry
from auvmodel.parsers.errors import UnitError
from auvmodel.parsers.records import ReportTable, ResidualHistory, Table

from conftest import PARSE_REL

# file -> the format it must be detected as
EXPECTED_FORMAT = {
    "cfx_profile_inlet_Re20__pyCFDtoolkit.csv": "cfx-post",
    "fluent_legacy_monitor_cd-1-history__BJM07.txt": "fluent-legacy",
    "fluent_steady_drag-rfile__jaijypaul.out": "fluent-report",
    "fluent_steady_report-def-0-rfile__adipatel28.out": "fluent-report",
    "fluent_transcript_residuals_excerpt__adipatel28.trn": "fluent-transcript",
    "fluent_transient_cd-rfile_EXCERPT__Lydurthor.out": "fluent-report",
    "fluent_transient_report-def-0-rfile__gideoliver.out": "fluent-report",
    "starccm_macro_report_table__dciliberti.csv": "starccm-report",
    "starccm_monitor_physical-time_RHfile__danfeng_HumidityControl.csv": "starccm-csv",
    "starccm_plot_export_zh-locale_DragMonitor_EXCERPT__Bccccccs.csv": "starccm-csv",
    "starccm_plot_export_zh-locale_ReportsPlot_EXCERPT__Bccccccs.csv": "starccm-csv",
}

# file -> (x_kind, n_rows, header_line, first row line, last row line, column names,
#          unit texts, first x, last x, first y, last y)   y = the second column
TABLES = {
    "fluent_steady_drag-rfile__jaijypaul.out": (
        "iteration", 65, 3, 4, 68, ["Iteration", "drag"], [None, None],
        1.0, 65.0, 0.08136941547776438, 0.01798180883278491),
    "fluent_steady_report-def-0-rfile__adipatel28.out": (
        "iteration", 400, 3, 4, 403, ["Iteration", "report-def-0"], [None, None],
        1.0, 400.0, 341.0332, 334.3007),
    "fluent_transient_cd-rfile_EXCERPT__Lydurthor.out": (
        "time_step", 201, 3, 4, 204, ["Time Step", "cd", "flow-time"], [None] * 3,
        0.0, 200.0, 2.766960540211561e-28, 0.0433062858580471),
    "fluent_transient_report-def-0-rfile__gideoliver.out": (
        "time_step", 2001, 3, 4, 2004, ["Time Step", "vazao-mass-porta", "flow-time"],
        [None] * 3, 0.0, 2000.0, 0.02090708516238086, 0.08860617195912365),
    "fluent_legacy_monitor_cd-1-history__BJM07.txt": (
        "time", 3334, 2, 3, 3336, ["Flow Time", "cd"], [None, None],
        5.0e-3, 16.67, 7.61066e-2, 1.78545e-2),
    "starccm_plot_export_zh-locale_DragMonitor_EXCERPT__Bccccccs.csv": (
        "time", 100, 1, 2, 101, ["时间", "Drag Monitor: Drag Monitor"], [None, "N"],
        1.0e-4, 0.009999999999999995, 387563.83818134875, 143058.51318267372),
    "cfx_profile_inlet_Re20__pyCFDtoolkit.csv": (
        "position", 1000, 8, 9, 1008, ["y", "Velocity u", "Velocity v", "Velocity w"],
        ["m", "m/s", "m/s", "m/s"], 0.0, 0.41, 0.0, 0.0),
}


def test_every_corpus_file_is_covered(corpus_cfd):
    found = {p.name for p in corpus_cfd.iterdir() if p.name != "PROVENANCE.md"}
    assert found == set(EXPECTED_FORMAT)


@pytest.mark.parametrize("name", sorted(EXPECTED_FORMAT))
def test_detected_format(corpus_cfd, name):
    fmt = registry.detect(corpus_cfd / name)
    assert fmt.name == EXPECTED_FORMAT[name]
    assert registry.read(corpus_cfd / name).format == EXPECTED_FORMAT[name]


@pytest.mark.parametrize("name", sorted(TABLES))
def test_table_values(corpus_cfd, name):
    (kind, n, header_line, first_line, last_line, names, units,
     x0, x1, y0, y1) = TABLES[name]
    t = registry.read(corpus_cfd / name)
    assert isinstance(t, Table)
    assert (t.x_kind, t.n_rows, t.header_line) == (kind, n, header_line)
    assert (t.row_lines[0], t.row_lines[-1]) == (first_line, last_line)
    assert [c.name for c in t.columns] == names
    assert [c.unit_text for c in t.columns] == units
    # as printed (to PARSE_REL: pandas 2's converter on 17-digit numbers)
    assert (t.x.values[0], t.x.values[-1]) == pytest.approx((x0, x1), rel=PARSE_REL, abs=0)
    assert (t.columns[1].values[0], t.columns[1].values[-1]) == pytest.approx(
        (y0, y1), rel=PARSE_REL, abs=0)
    assert all(np.isfinite(c.values).all() for c in t.columns)


def test_fluent_reports_carry_no_units(corpus_cfd):
    t = registry.read(corpus_cfd / "fluent_steady_drag-rfile__jaijypaul.out")
    assert t.meta["report_file"] == "drag-rfile"
    with pytest.raises(UnitError, match="column 'drag' has no unit"):
        t.column("drag").si(t.path, "force")
    t = registry.read(corpus_cfd / "fluent_steady_drag-rfile__jaijypaul.out",
                      units={"drag": "N"})
    assert t.column("drag").si(t.path, "force")[-1] == pytest.approx(0.01798180883278491,
                                                                     rel=PARSE_REL, abs=0)


def test_fluent_transient_flow_time_and_time_step_change(corpus_cfd):
    t = registry.read(corpus_cfd / "fluent_transient_report-def-0-rfile__gideoliver.out")
    flow_time = t.column("flow-time").values
    step = t.x.values
    assert step.tolist() == list(range(2001))
    assert flow_time[6] == 0.6000000000000001                      # float noise kept
    assert t.line_of_row(6) == 10
    dt = np.diff(flow_time)
    assert_allclose(dt[:500], 0.1, rtol=1e-9)                      # 0.1 s up to step 500
    assert_allclose(dt[500:], 0.01, rtol=1e-9)                     # then 0.01 s
    assert (flow_time[500], flow_time[-1]) == (50.0, 65.0)
    assert (t.column("vazao").values[1:1001] == 0).all()           # 1000 exact zeros


def test_fluent_transient_excerpt_has_step_zero_row(corpus_cfd):
    t = registry.read(corpus_cfd / "fluent_transient_cd-rfile_EXCERPT__Lydurthor.out")
    assert t.meta["report_file"] == "cd-rfile"
    assert (t.x.values[0], t.column("flow-time").values[0]) == (0.0, 0.0)
    assert_allclose(np.diff(t.column("flow-time").values), 5e-4, rtol=1e-9)
    assert t.column("flow-time").values[-1] == 0.1


def test_fluent_legacy_monitor_crlf_fixed_width(corpus_cfd):
    path = corpus_cfd / "fluent_legacy_monitor_cd-1-history__BJM07.txt"
    assert b"\r\n" in path.read_bytes()[:80]                       # the file really is CRLF
    t = registry.read(path)
    assert t.meta["title"] == "Drag Convergence"
    assert_allclose(np.diff(t.x.values), 5e-3, atol=1e-9)          # %.5e: 6 digits
    assert t.column("cd").values[1] == 2.74378e-3


def test_starccm_physical_time_monitor(corpus_cfd):
    t = registry.read(
        corpus_cfd / "starccm_monitor_physical-time_RHfile__danfeng_HumidityControl.csv")
    assert (t.x_kind, t.n_rows, len(t.columns)) == ("time", 21, 30)
    assert (t.x.name, t.x.unit_text) == ("Physical Time: Physical Time", "s")
    assert t.x.si(t.path, "time").tolist() == [30.0 * k for k in range(1, 22)]
    rh = t.column("InletDoor Monitor")
    assert (rh.unit_text, rh.unit.dimension, rh.unit_source) == (None, "dimensionless",
                                                                  "file-dimensionless")
    assert (rh.values[0], rh.values[-1]) == (49.9690826629987, 40.3067837965649)
    vel = t.column("InletVelDoor Monitor")                   # colon inside the quantity
    assert vel.name == "InletVelDoor Monitor: Surface Average of Velocity: Magnitude"
    assert vel.unit.symbol == "m/s"
    velocities = [c for c in t.columns if c.unit_text == "m/s"]
    assert len(velocities) == 4
    assert [c.values[1] for c in velocities] == [0.0, 2.0, 0.0, 3.0]   # integers as written
    point = t.column("点10RH Monitor: Sum of RH")             # non-ASCII name, exact match
    assert point.index == 9 and point.values[0] == 49.9690826629984


def test_starccm_zh_locale_drag_monitor(corpus_cfd):
    t = registry.read(
        corpus_cfd / "starccm_plot_export_zh-locale_DragMonitor_EXCERPT__Bccccccs.csv")
    assert t.x.values[2] == 3.0000000000000003e-4            # Java Double.toString
    assert (t.x.unit, t.x.unit_source) == (None, "none")      # "时间" carries no "(s)"
    with pytest.raises(UnitError, match="'时间' has no unit"):
        t.x.si(t.path, "time")
    drag = t.column("Drag Monitor").si(t.path, "force")
    assert drag.max() == pytest.approx(431382.54376095167, rel=1e-15)
    timed = registry.read(t.path, units={"时间": "s"})
    assert_allclose(np.diff(timed.x.si(t.path, "time")), 1e-4, rtol=1e-9)


def test_starccm_zh_locale_reports_plot(corpus_cfd):
    t = registry.read(
        corpus_cfd / "starccm_plot_export_zh-locale_ReportsPlot_EXCERPT__Bccccccs.csv")
    assert (t.x_kind, t.n_rows, len(t.columns)) == ("time", 10, 12)
    assert all(c.unit_text == "Pa" and c.unit.dimension == "pressure" for c in t.columns[1:])
    inlet = t.column("入口 Monitor")
    assert inlet.header == "入口 Monitor: 入口 Monitor (Pa)"
    assert t.columns[1].values[0] == pytest.approx(-0.21853323744106906, rel=PARSE_REL, abs=0)
    assert t.columns[-1].name == "左后 Monitor: 左后 Monitor"
    assert (t.columns[-1].values[0], t.columns[-1].values[-1]) == pytest.approx(
        (-378.41624880748566, -41.263155482880144), rel=PARSE_REL, abs=0)
    assert t.x.values[-1] == pytest.approx(0.0010000000000000002, rel=PARSE_REL, abs=0)


def test_starccm_macro_report_table(corpus_cfd):
    rep = registry.read(corpus_cfd / "starccm_macro_report_table__dciliberti.csv")
    assert isinstance(rep, ReportTable)
    assert [e.name for e in rep.entries] == [
        "CD_main", "CL_main", "CRoll_main", "CN_main", "CY_main", "CD_rudder", "CL_rudder",
        "CN_rudder", "CRoll_rudder", "CY_rudder", "CH"]
    assert [e.line for e in rep.entries] == list(range(2, 13))
    assert rep.entry("CD_main").value == 0.004512752561850201
    assert rep.entry("CD_rudder").value == -2.9659841497696053e-4        # Java E-4
    assert all(e.unit_text is None and e.unit.dimension == "dimensionless"
               for e in rep.entries)
    assert rep.entry("CH").value == -0.05415090581970644


def test_cfx_profile_is_a_cfd_post_table(corpus_cfd):
    t = registry.read(corpus_cfd / "cfx_profile_inlet_Re20__pyCFDtoolkit.csv")
    assert t.meta["name"] == "inlet"
    assert t.x_kind == "position" and not t.is_history
    assert [c.unit.symbol for c in t.columns] == ["m", "m/s", "m/s", "m/s"]
    y, u = t.x.si(t.path, "length"), t.column("Velocity u").si(t.path, "velocity")
    assert (y[1], u[1]) == (0.000410, 0.001200)                 # file line 10
    assert t.line_of_row(1) == 10
    assert (np.diff(y) > 0).all()
    assert (t.column("Velocity v").values == 0).all() and (t.column("Velocity w").values == 0).all()
    assert u.max() > 0 and u[0] == u[-1] == 0.0                 # no-slip at both walls


def test_fluent_transcript_residuals(corpus_cfd):
    res = registry.read(corpus_cfd / "fluent_transcript_residuals_excerpt__adipatel28.trn")
    assert isinstance(res, ResidualHistory) and res.format == "fluent-transcript"
    # the residual table, not the hybrid-initialisation 'scalar-0' table; time/iter dropped
    assert res.names == ("continuity", "x-velocity", "y-velocity", "z-velocity", "energy")
    assert res.iterations.tolist() == list(range(1, 401))
    assert res.values.shape == (400, 5)
    assert res.values[0].tolist() == [1.0, 2.0979e-02, 8.9548e-03, 1.8138e-03, 1.3594e-04]
    assert res.values[-1].tolist() == [4.2338e-03, 2.0882e-05, 1.3695e-05, 4.5674e-06,
                                       6.1884e-08]
    assert (res.lines[0], res.lines[-1]) == (36, 507)
    # the 37 repeated headers, blank lines and GUI journal lines in between are skipped
    text = (corpus_cfd / "fluent_transcript_residuals_excerpt__adipatel28.trn").read_text()
    lines = text.splitlines()
    assert all(lines[n - 1].split()[0] == str(int(i))
               for n, i in zip(res.lines, res.iterations))
    assert sum("iter  continuity" in line for line in lines) == 38
    assert res.converged_line is None             # continuity ends near 4e-3: never converged
    assert res.values[:, 0].min() > 1e-3


def test_corpus_files_are_read_not_written(corpus_cfd):
    before = {p.name: p.stat().st_mtime_ns for p in corpus_cfd.iterdir()}
    for name in EXPECTED_FORMAT:
        registry.read(corpus_cfd / name)
    assert {p.name: p.stat().st_mtime_ns for p in corpus_cfd.iterdir()} == before
