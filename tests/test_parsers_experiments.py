"""The experiment readers: bollard-thrust tables, pool camera-timing logs, marker tracks and
free-decay rig files (parsers/thrust.py, timing.py, tracks.py, decay_setup.py).

Good inputs are the synthetic fixtures of fixtures/pool/ and fixtures/decay/ (their READMEs
give the hand-computed values used here) and the real exports of ../shared/corpus/tracking
(read in place; values read off the files with a text editor and Python's csv module).  Bad
inputs are fixtures/bad/pool-*, track-* with the lines of fixtures/bad/README_experiments.md.
"""
from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from auvmodel.parsers import decay_setup, registry, thrust, timing, timing_events
from auvmodel.parsers.errors import AuvModelError, ParseError, UnitError
from auvmodel.parsers.thrust import ThrustTable
from auvmodel.parsers.timing import TimingLog
from auvmodel.parsers.tracks import MIN_TRACK_POINTS, TrackSet

from conftest import BAD, FIXTURES
from format_samples import RECORD, SAMPLES as ALL_SAMPLES

POOL, DECAY = FIXTURES / "pool", FIXTURES / "decay"
FAMILIES = ("thrust-table", "timing-log", "track", "decay-setup")
FORMATS = {n: f for n, f in registry.formats().items() if f.family in FAMILIES}



@pytest.fixture(scope="module")
def table() -> ThrustTable:
    return thrust.read_thrust_table(POOL / "thrust_ciscrea.csv")


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_formats_and_families():
    assert {n: f.family for n, f in FORMATS.items()} == {
        "thrust-table": "thrust-table", "timing-log": "timing-log",
        "timing-events": "timing-log", "tracker-text": "track",
        "tracker-autotracker": "track", "dltdv-xypts": "track", "plain-track": "track",
        "decay-setup": "decay-setup"}
    assert all(f.description and f.sniffer for f in FORMATS.values())


SAMPLES = {k: v for k, v in ALL_SAMPLES.items() if k in FORMATS}


@pytest.mark.parametrize("fmt", sorted(SAMPLES))
def test_each_format_detects_its_sample_with_and_without_suffix(tmp_path, fmt):
    text, suffix = SAMPLES[fmt]
    for name in ("sample" + suffix, "no_suffix"):
        path = write(tmp_path, name, text)
        assert registry.detect(path).name == fmt
        record = registry.read(path)
        assert type(record).__name__ == RECORD.get(fmt, "TrackSet") and record.format == fmt
    assert set(SAMPLES) == set(FORMATS)


# --- bollard thrust --------------------------------------------------------------------------

def test_thrust_table_fixture(table):
    assert registry.detect(POOL / "thrust_ciscrea.csv").name == "thrust-table"
    assert [c.column for c in table.curves] == [
        "surge+ (N)", "surge- (N)", "sway+ (N)", "sway- (N)", "heave+ (N)", "heave- (N)",
        "yaw+ (N.m)", "yaw- (N.m)"]
    assert [(c.dof, c.direction) for c in table.curves][:2] == [("surge", 1), ("surge", -1)]
    assert (table.header_line, table.thrust_deduction, table.deduction_line) == (3, 0.10, 2)
    assert table.deduction_factor == pytest.approx(0.9)
    c = table.curve("yaw", -1)
    assert c.command_range == (30.0, 120.0) and c.lines.tolist() == list(range(4, 14))
    assert not c.thrust.flags.writeable and not c.commands.flags.writeable


@pytest.mark.parametrize("dof, direction, command, value", [
    ("surge", 1, 80, 3.80), ("surge", -1, 80, 2.55), ("surge", 1, 120, 7.40),
    ("sway", 1, 100, 7.85), ("yaw", -1, 90, 1.03), ("heave", 1, 30, 0.35)])
def test_thrust_at_measured_points_is_the_table_value(table, dof, direction, command, value):
    assert table.thrust(dof, direction, command) == value


def test_thrust_between_points_is_pchip_and_monotone(table):
    from scipy.interpolate import PchipInterpolator
    c = table.curve("surge", 1)
    assert table.thrust("surge", 1, 85.0) == pytest.approx(
        float(PchipInterpolator(c.commands, c.thrust)(85.0)), rel=1e-14)
    grid = np.linspace(30, 120, 901)
    values = np.array([table.thrust("surge", 1, g) for g in grid])
    assert (np.diff(values) >= 0).all() and 3.80 < table.thrust("surge", 1, 85) < 4.75


@settings(max_examples=50, deadline=None)
@given(st.lists(st.integers(0, 5000).map(lambda i: i / 100), min_size=2, max_size=8),
       st.floats(0.0, 1.0))              # thrusts measured to 0.01 N
def test_interpolant_never_leaves_the_neighbouring_points(tmp_path_factory, ys, frac):
    path = tmp_path_factory.mktemp("t") / "t.csv"
    path.write_text("command,surge+ (N)\n" + "".join(f"{10 * i},{y!r}\n"
                                                     for i, y in enumerate(ys)))
    t = thrust.read_thrust_table(path)
    for i in range(len(ys) - 1):
        v = t.thrust("surge", 1, 10 * (i + frac))
        assert min(ys[i], ys[i + 1]) - 1e-9 <= v <= max(ys[i], ys[i + 1]) + 1e-9


@pytest.mark.parametrize("command", [29.9, 120.5, 0.0, float("nan")])
def test_command_outside_the_table_is_an_error_at_the_asking_line(table, command):
    with pytest.raises(ParseError, match="outside the surge\\+ \\(N\\) bollard-thrust table "
                                         "\\(30 to 120\\)") as err:
        table.thrust("surge", 1, command, where=("log.csv", 7))
    assert (err.value.path, err.value.line) == ("log.csv", 7)
    assert "never extrapolated" in err.value.hint


def test_missing_curve_names_what_the_table_has(tmp_path):
    t = thrust.read_thrust_table(write(tmp_path, "t.csv", "command,surge+ (N)\n1,1\n2,2\n"))
    with pytest.raises(ParseError, match="no sway - column") as err:
        t.thrust("sway", -1, 1.5, where=("log.csv", 4))
    assert err.value.line == 4 and "surge+ (N)" in err.value.hint


def test_units_decimal_comma_and_gaps(tmp_path):
    text = "command;surge+ (lbf);surge- (kgf);yaw+ (N-m)\n10;1,0;;0,5\n20;2,0;1,0;1,0\n" \
           "30;3,0;2,0;\n"
    t = thrust.read_thrust_table(write(tmp_path, "t.csv", text))
    assert_allclose(t.curve("surge", 1).thrust, np.array([1.0, 2.0, 3.0]) * 4.4482216152605)
    assert t.curve("surge", -1).commands.tolist() == [20.0, 30.0]      # 10: not measured
    assert t.curve("surge", -1).lines.tolist() == [3, 4]
    assert_allclose(t.curve("yaw", 1).thrust, [0.5, 1.0])
    assert t.thrust_deduction is None and t.deduction_factor == 1.0


@pytest.mark.parametrize("text, line, cls, words", [
    ("command,surge+\n1,1\n2,2\n", 1, ParseError, "'surge\\+' has no unit"),
    ("command,yaw+ (N)\n1,1\n2,2\n", 1, UnitError, "is a force \\(N\\), expected a moment"),
    ("command,surge+ (furlong)\n1,1\n2,2\n", 1, UnitError, "unknown unit 'furlong'"),
    ("speed,surge+ (N)\n1,1\n2,2\n", 1, ParseError, "first column must be 'command'"),
    ("command,drag (N)\n1,1\n2,2\n", 1, ParseError, "is not '<dof>\\+' or '<dof>-'"),
    ("command,surge+ (N)\n1,1\n3,2\n2,3\n", 4, ParseError, "command 2 does not increase"),
    ("command,surge+ (N)\n1,1\n2,-2\n", 3, ParseError, "not a thrust magnitude"),
    ("command,surge+ (N)\n1,1\n2,x\n", 3, ParseError, "'x' is not a number"),
    ("command,surge+ (N),surge- (N)\n1,1,\n2,2,1\n", 1, ParseError,
     "'surge- \\(N\\)' has 1 measured point"),
    ("# thrust_deduction: 1.5\ncommand,surge+ (N)\n1,1\n2,2\n", 1, ParseError,
     "not a fraction"),
    ("command,surge+ (N)\n", 2, ParseError, "no data rows")])
def test_bad_thrust_tables(tmp_path, text, line, cls, words):
    path = write(tmp_path, "t.csv", text)
    with pytest.raises(cls, match=words) as err:
        thrust.read_thrust_table(path)
    assert (err.value.path, err.value.line) == (str(path), line) and err.value.hint


def test_thrust_deduction_option_and_conflict(tmp_path):
    path = write(tmp_path, "t.csv", "# thrust_deduction: 0.1\ncommand,surge+ (N)\n1,1\n2,2\n")
    assert thrust.read_thrust_table(path, thrust_deduction=0.1).thrust_deduction == 0.1
    with pytest.raises(ParseError, match="disagrees") as err:
        thrust.read_thrust_table(path, thrust_deduction=0.2)
    assert err.value.line == 1
    plain = write(tmp_path, "p.csv", "command,surge+ (N)\n1,1\n2,2\n")
    t = thrust.read_thrust_table(plain, thrust_deduction=0.15)
    assert (t.thrust_deduction, t.deduction_line, t.isclose(t)) == (0.15, None, True)


# --- camera-timing logs ------------------------------------------------------------------------

# run -> (line, dof, direction, frames, rate, distance, hand-computed U or r) (pool README)
RUNS = {"s1": (3, "surge", 1, (45, 123), 15.0, 2.50, 0.480769),
        "s2": (4, "surge", -1, (60, 170), 15.0, 2.50, 0.340909),
        "s3": (5, "surge", 1, (85, 190), 24.98, 2.50, 0.594762),
        "w1": (6, "sway", 1, (30, 102), 15.0, 2.00, 0.416667),
        "y1": (7, "yaw", 1, (100, 350), 25.0, 4 * math.pi, 1.256637),
        "y2": (8, "yaw", -1, (40, 390), 25.0, 4 * math.pi, 0.897598)}


def test_run_per_row_log(table):
    path = POOL / "timing_runs.csv"
    assert registry.detect(path).name == "timing-log"
    log = registry.read(path)
    assert isinstance(log, TimingLog) and (log.layout, log.header_line) == ("run-per-row", 2)
    assert [r.run for r in log.runs] == list(RUNS)
    for r in log.runs:
        line, dof, sign, frames, rate, distance, speed = RUNS[r.run]
        assert (r.line, r.dof, r.direction, (r.frame_start, r.frame_end)) == (
            line, dof, sign, frames)
        assert (r.rate, r.path) == (rate, str(path))
        assert r.distance == pytest.approx(distance, rel=1e-15)
        assert r.distance / r.elapsed == pytest.approx(speed, abs=5e-7)
        assert r.t_start is None and r.lines["frame_end"] == line
    s1, s2, s3, y1, y2 = (log.run(n) for n in ("s1", "s2", "s3", "y1", "y2"))
    assert (s1.frame_thrust_on, s1.runup, s2.frame_thrust_on, s3.runup) == (0, 0.6, 12, 0.8)
    assert (s3.fps, s3.fps_true, s2.notes) == (25.0, 24.98, "reverse, cable on the left")
    assert (y1.thrust, y1.command, y1.laps, y2.laps) == (0.80, None, 2.0, 2.0)
    assert [r.thrust_value(table) for r in log.runs] == [3.80, 2.55, 7.40, 7.85, 0.80, 1.03]
    assert 1 / (math.sqrt(6) * s1.fps) == pytest.approx(0.0272166, abs=1e-7)   # σ_Δt, README


def test_seconds_log_with_header_units():
    log = registry.read(POOL / "timing_seconds.csv")
    h1, h2 = log.runs
    assert (h1.t_start, h1.t_end, h1.distance, h1.thrust, h1.fps) == (2.4, 8.65, 1.5, 4.7, None)
    assert (h1.distance / h1.elapsed, h2.distance / h2.elapsed) == pytest.approx((0.24, 0.1875))
    assert (h1.line, h2.line, h2.direction, h1.frame_start) == (2, 3, -1, None)


def test_event_per_row_log(table):
    path = POOL / "timing_events.csv"
    assert registry.detect(path).name == "timing-events"
    log = registry.read(path)
    assert (log.layout, log.header_line, log.meta["video"]) == ("event-per-row", 5, "run07.mp4")
    run07, run08 = log.runs
    assert (run07.line, run07.dof, run07.command, run07.frame_thrust_on) == (6, "surge", 80.0, 40)
    assert (run07.frame_start, run07.frame_end, run07.fps, run07.fps_true) == (112, 243, 25.0,
                                                                                 24.98)
    assert run07.distance / run07.elapsed == pytest.approx(0.476718, abs=1e-6)
    assert run07.lines["distance"] == 2 and run07.lines["command"] == 3
    assert (run08.line, run08.dof, run08.direction, run08.thrust) == (9, "yaw", -1, 0.63)
    assert (run08.frame_start, run08.frame_end, run08.laps) == (250, 562, 2.0)
    assert run08.distance / run08.elapsed == pytest.approx(1.006115, abs=1e-6)
    assert run08.notes == "yaw from the heading mark; lap 1; lap 2"
    assert run07.thrust_value(table) == 3.80


REFERENCE_EXAMPLE = """\
# auvmodel timing log v1
# video=run07.mp4 fps_nominal=25 fps_true=24.98 pool_length_m=10.00
run_id,event,frame,note
run07,start_line,112,
run07,end_line,643,
run07,lap,1290,yaw lap 1
"""


def test_reference_example_of_the_event_layout(tmp_path):
    """cfd_exports.md §4.4 verbatim mixes an end line and a lap in one run: refused at the
    lap; with the lap dropped and the DOF, direction and command stated it reads."""
    path = write(tmp_path, "run07.csv", REFERENCE_EXAMPLE)
    assert registry.detect(path).name == "timing-events"
    with pytest.raises(ParseError, match="both an end_line and lap events") as err:
        registry.read(path)
    assert err.value.line == 6
    fixed = REFERENCE_EXAMPLE.replace("run07,lap,1290,yaw lap 1\n", "").replace(
        "run_id", "# dof=surge direction=+1 command=80\nrun_id")
    run = registry.read(write(tmp_path, "fixed.csv", fixed)).runs[0]
    assert (run.frame_start, run.frame_end, run.distance, run.line) == (112, 643, 10.0, 5)
    assert run.distance / run.elapsed == pytest.approx(10.0 / (531 / 24.98))


BAD_POOL = [("pool-end-before-start.csv", 3, "end frame 60 is not after start frame 170"),
            ("pool-fps-zero.csv", 4, "'fps' must be positive"),
            ("pool-missing-distance.csv", 3, "run 's2' has no distance"),
            ("pool-unknown-dof.csv", 4, "unknown DOF 'forward'"),
            ("pool-timecode-frame.csv", 2, "frame 25 is not below the fps 25")]


@pytest.mark.parametrize("name, line, words", BAD_POOL, ids=[b[0] for b in BAD_POOL])
def test_bad_pool_logs(name, line, words):
    path = BAD / name
    with pytest.raises(ParseError, match=words) as err:
        registry.read(path)
    assert isinstance(err.value, AuvModelError) and isinstance(err.value, ValueError)
    assert (err.value.path, err.value.line) == (str(path), line)
    assert str(err.value).startswith(f"{path}:{line}: ") and err.value.hint
    assert err.value.text == (BAD / name).read_text().splitlines()[line - 1]
    assert pickle.loads(pickle.dumps(err.value)).line == line


def test_command_outside_the_table_names_the_log_line(table):
    path = BAD / "pool-command-outside.csv"
    log = registry.read(path)                                 # the log itself is valid
    assert log.run("s1").thrust_value(table) == 3.80
    with pytest.raises(ParseError, match="command 130 is outside the surge\\+ \\(N\\) "
                                         "bollard-thrust table \\(30 to 120\\)") as err:
        log.run("s2").thrust_value(table)
    assert (err.value.path, err.value.line) == (str(path), 3)
    assert str(POOL / "thrust_ciscrea.csv") in err.value.message
    with pytest.raises(ParseError, match="gives a command \\(130\\), not a thrust"):
        log.run("s2").thrust_value(None)


H = "run,dof,direction,command,thrust,fps,frame_start,frame_end,distance,laps\n"


@pytest.mark.parametrize("rows, line, words", [
    ("a,surge,+1,80,2.0,15,1,9,2.5,\n", 2, "either a command or a thrust, not both"),
    ("a,surge,+1,,,15,1,9,2.5,\n", 2, "either a command or a thrust"),
    ("a,surge,+1,80,,15,1,9,,2\n", 2, "laps are for roll, pitch or yaw runs"),
    ("a,yaw,+1,80,,15,1,9,6.3,2\n", 2, "both distance and laps"),
    ("a,surge,up,80,,15,1,9,2.5,\n", 2, "direction must be \\+1 or -1"),
    ("a,surge,+1,80,,15,1.5,9,2.5,\n", 2, "whole frame number ≥ 0, not 1.5"),
    ("a,surge,+1,80,,15,-3,9,2.5,\n", 2, "whole frame number ≥ 0, not -3"),
    ("a,surge,+1,80,,15,00:61:00:00,9,2.5,\n", 2, "'00:61:00:00' is not a number"),
    ("a,surge,+1,80,,15,1,9,2.5,\nb,surge,+1,80,,15,1,1,2.5,\n", 3, "end frame 1 is not after"),
    ("a,surge,+1,80,,15,1,9,2.5,\na,sway,+1,80,,15,1,9,2.5,\n", 3, "'a' is given twice"),
    ("a,surge,+1,80,,,1,9,2.5,\n", 2, "gives frames but no fps"),
    ("a,surge,+1,80,,inf,1,9,2.5,\n", 2, "must be a finite number"),
    ("a,surge,+1,80,,25,00:00:01;05,00:00:02:00,2.5,\n", 2, "drop-frame timecode"),
    ("a,surge,+1,80,,15,1,9,2.5,,extra\n", 2, "11 fields where the header has 10"),
    ("", 2, "no runs below it")])
def test_bad_rows(tmp_path, rows, line, words):
    path = write(tmp_path, "log.csv", H + rows)
    with pytest.raises(ParseError, match=words) as err:
        timing.read_timing_log(path)
    assert (err.value.path, err.value.line) == (str(path), line)


@pytest.mark.parametrize("header, words", [
    ("run,dof,direction,command,fps,frame_start,frame_end,distanse", "unknown column 'distanse'"),
    ("run,dof,direction,command,fps,frame_start,frame_end", "no 'distance or laps' column"),
    ("run,dof,command,fps,frame_start,frame_end,distance", "no 'direction' column"),
    ("run,dof,direction,command,fps,frame_start,frame_end,distance,dof", "'dof' is given twice"),
    ("run,dof,direction,command,fps (rpm),frame_start,frame_end,distance", "takes no unit")])
def test_bad_headers(tmp_path, header, words):
    path = write(tmp_path, "log.csv", header + "\n")
    with pytest.raises(AuvModelError, match=words) as err:
        timing.read_timing_log(path)
    assert err.value.line == 1


def test_units_against_the_dof_and_metadata_defaults(tmp_path):
    head = "# fps=25\n# direction=+1\nrun,dof,command,frame_start,frame_end,distance (cm)\n"
    log = timing.read_timing_log(write(tmp_path, "a.csv", head + "a,surge,80,0,50,250\n"))
    run = log.runs[0]
    assert (run.fps, run.direction, run.distance, run.elapsed) == (25.0, 1, 2.5, 2.0)
    assert (run.lines["fps"], run.lines["direction"], run.line) == (1, 2, 4)
    with pytest.raises(ParseError, match="is a length, but run 'y' is a yaw run") as err:
        timing.read_timing_log(write(tmp_path, "b.csv", head + "a,surge,80,0,50,250\n"
                                                               "y,yaw,80,0,50,300\n"))
    assert err.value.line == 5 and "without a unit" in err.value.hint
    deg = "run,dof,direction,thrust (N.m),fps,frame_start,frame_end,distance (deg)\n" \
          "y,yaw,-1,0.5,25,0,100,720\n"
    y = timing.read_timing_log(write(tmp_path, "c.csv", deg)).runs[0]
    assert (y.distance, y.thrust) == (pytest.approx(4 * math.pi), 0.5)


@pytest.mark.parametrize("code, fps, frame", [("00:00:00:00", 25, 0), ("00:01:02:03", 25, 1553),
                                              ("01:00:00:14", 15, 54014),
                                              ("00:00:01:29", 29.97, 59)])
def test_timecodes(tmp_path, code, fps, frame):
    text = H + f"a,surge,+1,80,,{fps},{code},99:00:00:00,2.5,\n"
    run = timing.read_timing_log(write(tmp_path, "t.csv", text)).runs[0]
    assert run.frame_start == frame and run.frame_end == 99 * 3600 * round(fps)


@pytest.mark.parametrize("events, line, words, dof", [
    ("r,start_line,1,\nr,end_line,9,\nr,start_line,3,\n", 6, "second start_line event", "surge"),
    ("r,start_line,1,\n", 4, "has no end_line or lap event", "surge"),
    ("r,start,1,\nr,finish,9,\n", 5, "unknown event 'finish'", "surge"),
    ("r,start_line,1,\nr,lap,9,\n", 5, "laps are for roll, pitch or yaw runs", "surge"),
    ("r,start_line,1,\nr,end_line,9,\n", 4, "run 'r' has no dof", None)])
def test_bad_event_logs(tmp_path, events, line, words, dof):
    text = ("# auvmodel timing log v1\n# fps_nominal=25 direction=+1 command=80 "
            f"pool_length_m=2{' dof=' + dof if dof else ''}\nrun_id,event,frame,note\n")
    path = write(tmp_path, "e.csv", text + events)
    with pytest.raises(ParseError, match=words) as err:
        timing_events.read_timing_events(path)
    assert (err.value.path, err.value.line) == (str(path), line)


def test_event_log_version_is_checked(tmp_path):
    path = write(tmp_path, "e.csv", "# auvmodel timing log v2\nrun_id,event,frame\n")
    with pytest.raises(ParseError, match="version 2 is not supported") as err:
        timing_events.read_timing_events(path)
    assert err.value.line == 1


# --- tracks: the corpus ------------------------------------------------------------------------

CORPUS_FORMATS = {"dltdv_xypts__EthanF99.csv": "dltdv-xypts",
                  "osp_datatable_text_FirstPlotData_EXCERPT__OpenSourcePhysics_tracker.txt":
                      "tracker-text",
                  "tracker_autotracker_matchdata__Shass27_truss.csv": "tracker-autotracker"}


def test_every_tracking_corpus_file_is_covered(corpus_tracking):
    files = {p.name for p in corpus_tracking.iterdir() if p.name != "PROVENANCE.md"}
    assert files == set(CORPUS_FORMATS)
    for name, fmt in CORPUS_FORMATS.items():
        assert registry.detect(corpus_tracking / name).name == fmt
        assert isinstance(registry.read(corpus_tracking / name), TrackSet)


def test_dltdv_corpus(corpus_tracking):
    s = registry.read(corpus_tracking / "dltdv_xypts__EthanF99.csv")
    assert s.names == tuple(f"pt{i}_cam1" for i in range(1, 8))
    gaps = {t.name: (np.flatnonzero(~t.finite) + 1).tolist() for t in s.tracks}   # frames
    assert gaps == {"pt1_cam1": [], "pt2_cam1": [41, 42, 43], "pt3_cam1": [2, 253],
                    "pt4_cam1": [1], "pt5_cam1": [], "pt6_cam1": [312], "pt7_cam1": []}
    pt1, pt3 = s.track("pt1_cam1"), s.track("pt3_cam1")
    assert pt1.frames.tolist() == list(range(1, 313)) and pt1.lines.tolist() == list(range(2, 314))
    assert (pt1.x[0], pt1.y[0], pt1.x[-1], pt1.y[-1]) == (388.914142, 191.065615, 524.09862,
                                                          770.268367)
    assert (pt3.y[0], pt3.columns) == (-150.459358, ("pt3_cam1_X", "pt3_cam1_Y"))
    assert (pt1.unit, pt1.y_up, pt1.frame_source, pt1.unit_factor) == ("px", None, "row", None)
    assert registry.read(corpus_tracking / "dltdv_xypts__EthanF99.csv",
                         y_up=False).tracks[0].y_up is False


def test_tracker_data_table_corpus(corpus_tracking):
    name = "osp_datatable_text_FirstPlotData_EXCERPT__OpenSourcePhysics_tracker.txt"
    t = registry.read(corpus_tracking / name).track()
    assert (t.name, len(t.frames), t.header_line, t.frame_source) == ("unnamed", 20, 2, "row")
    assert (t.x[0], t.y[0], t.x[3]) == (-10.0, 0.5440211108893699, -9.700000000000001)
    assert (t.x[-1], t.y[-1], t.lines[-1]) == (-8.100000000000007, -0.9698898108450846, 22)
    assert (t.unit, t.y_up, t.t) == (None, True, None)


def test_autotracker_corpus(corpus_tracking):
    s = registry.read(corpus_tracking / "tracker_autotracker_matchdata__Shass27_truss.csv")
    assert s.names == tuple(f"mass {c}" for c in "ABCDEFGHI")
    finite = [691, 685, 701, 682, 667, 658, 689, 691, 494]       # csv module count
    assert [t.n_finite for t in s.tracks] == finite
    a, f, i = s.track("mass A"), s.track("mass F"), s.track("mass I")
    assert a.frames[0] == 31 and a.frames[-1] == 747 and len(a.frames) == 717
    assert (a.x[0], a.y[0], a.lines[0], i.x[-1], i.y[-1], i.lines[-1]) == (
        3.417, -2.667, 3, 277.16, 42.56, 719)                       # last line: no newline
    k = int(np.flatnonzero(f.frames == 181)[0])
    assert np.isnan(f.x[k]) and np.isnan(f.y[k]) and f.lines[k] == 153    # "181,0.6,,,"
    assert (a.columns, a.unit, a.y_up) == (("x_target", "y_target"), None, True)


# --- tracks: fixtures, options and errors --------------------------------------------------------

def test_tracker_fixtures_agree_across_locales():
    tab = registry.read(DECAY / "surge_tracker.txt").track("mass_A")
    de = registry.read(DECAY / "surge_tracker_de.txt").track()
    assert registry.read(DECAY / "surge_tracker_de.txt").meta == {"delimiter": ";",
                                                                   "decimal": ","}
    assert (len(tab.frames), tab.frame_source, de.frame_source) == (91, "row", "column")
    assert_array_equal(tab.frames, de.frames)
    assert_allclose(tab.x, de.x, atol=5e-6) and assert_allclose(tab.y, de.y, atol=5e-6)
    assert (tab.x[0], tab.y[0], tab.x[45], tab.y[45]) == (0.09933, -0.49003, 0.07745, -0.49397)
    assert de.t[3] == pytest.approx(0.1) and (de.lines[0], de.lines[-1]) == (3, 93)


def test_tracker_multi_block():
    s = registry.read(DECAY / "multi_tracker.txt")
    assert s.names == ("mass A", "cm B")
    a, b = s.tracks
    assert (a.n_finite, b.n_finite, b.lines[3]) == (8, 7, 7) and np.isnan(b.x[3])
    assert_allclose(b.x[[0, 1]], [0.04967, 0.04892]) and a.t is not None
    assert_array_equal(a.t, b.t)


def test_plain_track_fixture():
    t = registry.read(DECAY / "yaw_track.csv").track()
    assert (t.name, t.unit, t.y_up, len(t.frames), t.n_finite) == ("yaw_track", "px", False,
                                                                   30, 29)
    k = int(np.flatnonzero(~t.finite)[0])
    assert (t.frames[k], t.lines[k], t.x[0], t.y[0]) == (12, 15, 495.52, 335.89)
    assert not t.x.flags.writeable and t.isclose(t)


@pytest.mark.parametrize("name, line, words", [
    ("track-too-few.csv", 2, "has only 2 finite points \\(lines 3, 4\\)"),
    ("track-only-nan.csv", 1, "has no finite point")])
def test_bad_tracks(name, line, words):
    path = BAD / name
    with pytest.raises(ParseError, match=words) as err:
        registry.read(path)
    assert (err.value.path, err.value.line) == (str(path), line)
    assert f"at least {MIN_TRACK_POINTS}" in err.value.message and err.value.hint


def test_one_empty_track_in_a_multi_point_file(tmp_path):
    path = write(tmp_path, "x_xypts.csv", "pt1_cam1_X,pt1_cam1_Y,pt2_cam1_X,pt2_cam1_Y\n"
                 + "".join(f"{i},{i},NaN,NaN\n" for i in range(4)))
    s = registry.read(path)
    assert s.track("pt1_cam1").n_finite == 4
    with pytest.raises(ParseError, match="'pt2_cam1' has no finite point") as err:
        s.track("pt2_cam1")
    assert err.value.line == 1
    with pytest.raises(ParseError, match="holds 2 tracks"):
        s.track()


@pytest.mark.parametrize("text, fmt, line, words", [
    ("frame,x,y\n0,1,1\n1,abc,2\n2,3,3\n", "plain-track", 3, "'abc' is not a number"),
    ("frame,x,y\n0,1,1\n2,1,1\n1,1,1\n", "plain-track", 4, "frame 1 does not increase"),
    ("frame,x,y\n0,1,1\n,1,1\n", "plain-track", 3, "is not a whole number"),
    ("frame,x\n0,1\n", "plain-track", 1, "no y column"),
    ("m\nt,x,y\n0,1,5,2\n", "tracker-text", 3, "decimal comma with a comma delimiter"),
    ("pt1_cam1_X,pt1_cam1_Y,pt2_cam1_X\n1,2,3\n", "dltdv-xypts", 1, "lacks its Y column")])
def test_bad_track_inputs(tmp_path, text, fmt, line, words):
    path = write(tmp_path, "t.csv", text)
    with pytest.raises(ParseError, match=words) as err:
        registry.read(path, format=fmt)
    assert err.value.line == line


def test_track_gaps_units_and_options(tmp_path):
    text = ("frame,t (ms),x (mm),y (mm)\n0,0,1,1\n1,33.3,Infinity,2\n2,66.7,,\n3,100,4,4\n"
            "4,133.3,5,5\n")
    t = registry.read(write(tmp_path, "p.csv", text)).track()
    assert (t.unit, t.unit_factor, t.n_finite) == ("mm", 0.001, 3)
    assert np.isnan(t.x[1]) and np.isnan(t.x[2])             # Infinity and empty: gaps
    assert t.t[3] == pytest.approx(0.1)
    space = "pendulum\nt x y\n0 1 2\n0.033  3\n0.066 4 5\n0.1 6 7\n"
    s = registry.read(write(tmp_path, "s.txt", space), unit="cm", y_up=False).track()
    assert (s.unit, s.y_up, s.n_finite, s.y[1]) == ("cm", False, 3, 3.0)    # x[1] empty
    assert np.isnan(s.x[1])
    with pytest.raises(UnitError, match="not a length unit"):
        registry.read(write(tmp_path, "q.txt", space), unit="N")
    with pytest.raises(UnitError, match="different units"):
        registry.read(write(tmp_path, "u.csv", "frame,x (px),y (mm)\n0,1,1\n"))


# --- free-decay rig files ------------------------------------------------------------------------

def test_pendulum_setup_fixture():
    path = DECAY / "setup_surge.yaml"
    assert registry.detect(path).name == "decay-setup"
    s = registry.read(path)
    assert (s.dof, s.rig, s.rho, s.frame_rate, s.y_up, s.pivot) == (
        "surge", "pendulum", 998.2, 30.0, True, (0.0, 0.0))
    assert (s.rod.length, s.rod.mass, s.rod.inertia, s.rod.cg_from_pivot) == (0.5, 0.05,
                                                                              0.00417, 0.25)
    assert (s.model.mass, s.model.displaced_volume, s.model.cb_from_pivot) == (1.6, 5.5e-4,
                                                                                0.30)
    assert (s.scale.metres_per_unit, s.spring_constant, s.tank.depth) == (1.0, None, 0.5)
    assert s.tank.clearances == {"bottom": 0.10, "wall": 0.08}
    assert (s.lines["rod.length"], s.lines["model.mass"], s.lines["fluid.rho"]) == (10, 12, 4)
    assert s.track_file == str(DECAY / "surge_tracker.txt") and s.track_name == "mass_A"
    assert registry.read(s.track_file).track(s.track_name).n_finite == 91


def test_torsion_setup_fixture():
    s = registry.read(DECAY / "setup_yaw.yaml")
    assert (s.rig, s.dof, s.spring_constant, s.rod, s.pivot, s.rho) == (
        "torsion", "yaw", 0.31, None, None, 1025.0)
    assert s.scale.points == ((120.0, 440.0), (520.0, 440.0))
    assert s.scale.metres_per_unit == pytest.approx(0.001, rel=1e-15)
    assert registry.read(s.track_file).track().unit == "px"


BASE = """auvmodel_decay_setup: 1
dof: surge
rig: pendulum
fluid: {rho: 998.2}
frame_rate: 30
pivot: [0, 0]
rod: {length: 0.5, mass: 0.08}
model: {mass: 0.6}
"""


@pytest.mark.parametrize("edit, line, words", [
    (("auvmodel_decay_setup: 1", "auvmodel_decay_setup: 2"), 1, "version 2 is not supported"),
    (("auvmodel_decay_setup: 1\n", ""), 1, "the key 'auvmodel_decay_setup' is missing"),
    (("fluid: {rho: 998.2}", "fluid: {name: water}"), 4, "'fluid' needs 'rho'"),
    (("dof: surge", "dof: forward"), 2, "unknown DOF"),
    (("rig: pendulum", "rig: swing"), 3, "rig must be 'pendulum' or 'torsion'"),
    (("frame_rate: 30", "frame_rate: 0"), 5, "'frame_rate' must be positive"),
    (("mass: 0.08", "mass: -0.08"), 7, "'rod.mass' must be positive"),
    (("length: 0.5", "length: 5 furlong"), 7, "not a length with a known unit"),
    (("length: 0.5", "length: 0.5, colour: red"), 7, "unknown key 'colour'"),
    (("rod: {length: 0.5, mass: 0.08}", "rod: {length: 0.5}"), 7, "'rod' needs 'mass'"),
    (("pivot: [0, 0]\n", ""), 3, "a pendulum needs 'pivot'"),
    (("pivot: [0, 0]", "pivot: [0, 0, 0]"), 6, "must be \\[x, y\\]"),
    (("model: {mass: 0.6}", "model: {mass: 0.6, inertia: 1 kg}"), 8, "must be a number in SI"),
    (("rig: pendulum", "rig: torsion"), 2, "a torsion rig turns in roll, pitch or yaw"),
    (("model:", "spring: {torsion_constant: 1}\nmodel:"), 8, "'spring' belongs to a torsion"),
    (("model:", "scale: {factor: 1, distance: 2}\nmodel:"), 8, "either 'factor' or"),
    (("model:", "scale: {points: [[1, 1], [1, 1]], distance: 2}\nmodel:"), 8,
     "the same point"),
    (("model:", "y_up: yes please\nmodel:"), 8, "y_up must be true or false"),
    (("model:", "track: {file: nowhere.txt}\nmodel:"), 8, "'nowhere.txt' does not exist")])
def test_bad_setups(tmp_path, edit, line, words):
    path = write(tmp_path, "s.yaml", BASE.replace(*edit))
    with pytest.raises(ParseError, match=words) as err:
        decay_setup.read_decay_setup(path)
    assert (err.value.path, err.value.line) == (str(path), line)


def test_setup_units_and_optional_blocks(tmp_path):
    text = BASE.replace("length: 0.5", 'length: "50 cm"').replace(
        "fluid: {rho: 998.2}", 'fluid: {rho: "998.2 kg/m^3"}') + "tank: {depth: 1.2 ft}\n"
    s = decay_setup.read_decay_setup(write(tmp_path, "s.yaml", text))
    assert (s.rod.length, s.rho, s.tank.depth, s.scale, s.y_up) == (0.5, 998.2,
                                                                    pytest.approx(0.36576),
                                                                    None, None)
    moved = decay_setup.read_decay_setup(write(tmp_path, "m.yaml", BASE.replace(
        "pivot: [0, 0]", "pivot: [-120.5, 3]")))
    assert moved.pivot == (-120.5, 3.0)                   # coordinates may be negative
    torsion = BASE.replace("dof: surge", "dof: yaw").replace("rig: pendulum", "rig: torsion")
    with pytest.raises(ParseError, match="needs spring.torsion_constant") as err:
        decay_setup.read_decay_setup(write(tmp_path, "t.yaml", torsion))
    assert err.value.line == 3
