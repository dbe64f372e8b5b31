"""WAMIT readers and writer (parsers/wamit.py).

Real files are read in place from ../shared/corpus/wamit (values from its PROVENANCE.md;
the tests skip when the folder is absent).  fixtures/wamit/ciscrea_ma1.1 is seed 000 eq. 12
written in WAMIT form (fixtures/wamit/README.md); fixtures/bad/README_added_mass.md lists
the malformed inputs and their lines.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from auvmodel.parsers import wamit_files, registry, wamit
from auvmodel.parsers.errors import ConventionError, ParseError
from auvmodel.parsers.matrix import (
    ADDED_MASS, HYDROSTATIC_RESTORING, NONDIMENSIONAL, SI, WAMIT_ORIGIN, WAMIT_TO_FOSSEN,
    WAMIT_ZUP)
from auvmodel.parsers.wamit_records import HydroCoefficients
from auvmodel.parsers.textfile import head_lines

from conftest import BAD, FIXTURES





T = np.diag(WAMIT_TO_FOSSEN)
CIS = FIXTURES / "wamit"
# seed 000 eq. 12 (MA1, WAMIT), as printed [kg, kg m, kg m^2], paper frame = Fossen's
MA1 = np.array([[11.985, -0.091, -0.105, 0.039, 0.308, 0.012],
                [0.149, 20.261, -0.147, 0.085, -0.013, -0.758],
                [0.111, -0.129, 67.141, -0.033, 2.530, 0.064],
                [0.122, 0.319, -0.056, 0.385, 0.003, -0.011],
                [0.407, -0.001, 2.543, -0.002, 0.791, 0.002],
                [-0.003, -0.758, 0.064, -0.003, 0.004, 0.138]])


def write(tmp_path, name, text, newline="\n"):
    path = tmp_path / name
    path.write_bytes(text.replace("\n", newline).encode())
    return path


# --- corpus: MSS semisub (v6.314, quarter symmetry, CRLF) ----------------------------------

SEMI_A0 = [1.308480e04, 4.564919e04, 6.486900e04, 6.895461e07, 5.516091e07, 4.975603e07]
SEMI_AINF = [7.183676e03, 3.310462e04, 5.784468e04, 5.917383e07, 4.898533e07, 3.664832e07]
SEMI_WRITTEN = {(1, 1), (1, 5), (2, 2), (2, 4), (3, 3), (4, 2), (4, 4), (5, 1), (5, 5), (6, 6)}


def test_semisub_1_limits_symmetry_and_rows(corpus_wamit):
    path = corpus_wamit / "mss_semisub" / "semisub.1"
    assert b"\r\n" in path.read_bytes()[:100]
    c = wamit.read_wamit_1(path, nondimensional=True)
    assert (c.units, c.header, c.n_dof, len(c.blocks)) == (NONDIMENSIONAL, None, 6, 29)
    assert_array_equal(np.diag(c.zero.a), SEMI_A0)                 # exact, as printed
    assert_array_equal(np.diag(c.infinite.a), SEMI_AINF)
    for blk in c.all_blocks():
        assert {(i + 1, j + 1) for i, j in zip(*np.nonzero(blk.present))} == SEMI_WRITTEN
    assert (c.zero.a[0, 4], c.zero.a[4, 0]) == (-2.058967e05, -2.068768e05)  # not symmetric
    assert c.zero.b is None and c.infinite.b is None
    t45 = c.block(2 * math.pi / 4.5)
    assert (t45.a[0, 0], t45.b[0, 0], t45.lines[0, 0]) == (7.972324e03, 4.448559e03, 21)
    assert_allclose(c.periods[[0, -1]], [100.0, 4.5], rtol=1e-15)   # ascending omega


def test_semisub_out_summary(corpus_wamit):
    run = wamit.read_wamit_out(corpus_wamit / "mss_semisub" / "semisub.out")
    assert (run.version, run.method, run.gdf_files, run.n_bodies) == (
        "6.314", "high-order", ("semisub.gdf",), 1)
    assert (run.gravity, run.length, run.length_unit, run.depth, run.rho) == (
        9.81, 1.0, "m", math.inf, 1025.0)
    assert run.symmetry == ("X=0,Y=0",) and run.xbody == ((0.0, 0.0, 0.0, 0.0),)
    assert run.volumes == ((50708.6, 50713.5, 50713.9),)
    assert run.buoyancy_centre == ((0.0, 0.0, -13.783781),)
    assert run.gravity_centre == ((0.0, 0.0, -0.5),)
    c = run.restoring[0]
    assert (c[(3, 3)], c[(4, 4)], c[(5, 5)]) == (973.14, 0.28036e06, 0.28036e06)
    assert run.lines == {"gravity": 69, "length": 69, "depth": 70, "rho": 70}


def test_semisub_out_tables_equal_the_1_file(corpus_wamit):
    folder = corpus_wamit / "mss_semisub"
    tables = wamit.read_wamit_out(folder / "semisub.out").coefficients
    numeric = wamit.read_wamit_1(folder / "semisub.1", nondimensional=True)
    assert tables.isclose(numeric, rtol=0.0) and len(tables.blocks) == 29
    assert tables.zero.lines[0, 0] == 117 and tables.infinite.lines[0, 0] == 138


def test_semisub_redimensionalised_with_rho_and_ulen_from_its_out(corpus_wamit):
    folder = corpus_wamit / "mss_semisub"
    c = wamit.read_wamit_1(folder / "semisub.1", out=folder / "semisub.out")
    assert (c.units, c.rho, c.length) == (SI, 1025.0, 1.0)
    assert c.provenance == {"rho": f"{folder / 'semisub.out'}:70",
                            "length": f"{folder / 'semisub.out'}:69"}
    ma = c.added_mass("infinite")
    assert ma.values[0, 0] == pytest.approx(7.363e6, rel=1e-4)      # 1025 x 7183.676
    assert ma.values[0, 0] == 1025.0 * 7183.676
    assert (ma.frame, ma.reference_point, ma.quantity, ma.omega) == (
        WAMIT_ZUP, WAMIT_ORIGIN, ADDED_MASS, math.inf)
    with pytest.raises(ConventionError, match="rho = 1000.0 disagrees with 1025.0") as err:
        wamit.read_wamit_1(folder / "semisub.1", rho=1000.0, out=folder / "semisub.out")
    assert err.value.line == 70


# --- corpus: WEC-Sim sphere (v7.2, NUMHDR header, descending periods) ---------------------

def test_sphere_1_analytic_limits(corpus_wamit):
    c = wamit.read_wamit_1(corpus_wamit / "wecsim_sphere" / "sphere.1", nondimensional=True)
    assert c.header.startswith("WAMIT Numeric Output -- Filename  sphere.1")
    assert (len(c.blocks), c.n_dof) == (420, 6)
    assert all(b.present.all() for b in c.all_blocks())             # all 36 written
    analytic = math.pi * 5.0 ** 3 / 3.0                             # 130.8997
    assert c.zero.a[0, 0] == 1.308978e02 and c.infinite.a[2, 2] == 1.308590e02
    assert c.zero.a[0, 0] == pytest.approx(analytic, rel=2e-5)
    assert c.infinite.a[2, 2] == pytest.approx(analytic, rel=4e-4)
    assert c.zero.a[0, 4] / c.zero.a[0, 0] == pytest.approx(2.0, rel=1e-3)   # origin 2 m low
    assert c.infinite.a[0, 4] / c.infinite.a[0, 0] == pytest.approx(2.0, rel=1e-3)
    assert (c.infinite.a[0, 0], c.zero.a[2, 2]) == (7.172882e01, 2.015387e02)
    assert_allclose(c.omegas[[0, -1]], [0.02, 8.40], rtol=1e-6)
    first = c.blocks[0]                                             # T = 314.1593 s
    assert (first.a[2, 2], first.b[2, 2], first.lines[2, 2]) == (2.646304e02, 3.082726e01, 88)
    assert first.a[0, 0] == pytest.approx(130.91, abs=0.01)          # surge limit check


def test_sphere_hst(corpus_wamit):
    path = corpus_wamit / "wecsim_sphere" / "sphere.hst"
    c = wamit.read_wamit_hst(path, nondimensional=True)
    assert (c.quantity, c.units, c.values[2, 2]) == (HYDROSTATIC_RESTORING, NONDIMENSIONAL,
                                                     7.848768e01)
    assert c.values[3, 3] == c.values[4, 4] == 5.229197e02
    assert c.values[2, 2] == pytest.approx(math.pi * 25.0, rel=1e-3)
    assert c.line(2, 2) == 16 and c.present.all()
    d = wamit.read_wamit_hst(path, rho=1000.0, gravity=9.81, length=1.0)
    assert d.values[2, 2] == pytest.approx(1000 * 9.81 * 78.48768, rel=1e-15)
    assert (d.unit(2, 2), d.unit(2, 4), d.unit(3, 3)) == ("N/m", "N", "N.m")
    with pytest.raises(ConventionError, match="gravity is unknown"):
        wamit.read_wamit_hst(path, rho=1000.0, length=1.0)


# --- corpus: GDF geometry ------------------------------------------------------------------

def test_tanker_gdf_half_hull_volumes(corpus_wamit):
    m = wamit.read_wamit_gdf(corpus_wamit / "mss_tanker" / "tanker.gdf")
    assert m.header == "Tanker Lpp = 246 m, B = 46 m, T = 10 m"
    assert (m.ulen, m.gravity, m.length_unit, m.isx, m.isy) == (1.0, 9.80665, "m", 0, 1)
    assert m.format == "wamit-gdf"
    assert (m.n_panels, int(m.triangles.sum()), bool(m.triangles[0])) == (2375, 4, True)
    assert m.lines[:2].tolist() == [5, 9]                           # one vertex per line
    full = m.full()
    assert full.n_panels == 4750                                    # tanker.out total
    assert_allclose(full.volumes(), (92309.5, 92313.2, 92314.5), rtol=2e-5)
    assert full.waterplane_area() == pytest.approx(10222, rel=1e-4)  # C(3,3), ULEN = 1


def test_sphere_gdf_lid_panels(corpus_wamit):
    m = wamit.read_wamit_gdf(corpus_wamit / "wecsim_sphere" / "sphere.gdf")
    assert (m.n_panels, int(m.triangles.sum()), m.isx, m.isy) == (5000, 200, 0, 0)
    lid = m.in_plane(2.0)                                           # body z = +2: free surface
    assert lid.sum() == 2500
    body = m.without(lid)
    assert_allclose(body.volumes(2.0), (261.364, 261.364, 261.363), rtol=1e-5)
    assert body.volumes(2.0)[2] == pytest.approx(2 / 3 * math.pi * 125, rel=2e-3)
    assert body.waterplane_area() == pytest.approx(7.848768e01, rel=1e-4)


@pytest.mark.parametrize("rel, fmt", [("mss_semisub/semisub.1", "wamit-1"),
                                      ("mss_semisub/semisub.out", "wamit-out"),
                                      ("mss_tanker/tanker.gdf", "wamit-gdf"),
                                      ("wecsim_sphere/sphere.1", "wamit-1"),
                                      ("wecsim_sphere/sphere.hst", "wamit-hst"),
                                      ("wecsim_sphere/sphere.gdf", "wamit-gdf")])
def test_corpus_detection_by_suffix_and_content(corpus_wamit, tmp_path, rel, fmt):
    path = corpus_wamit / rel
    assert registry.detect(path).name == fmt
    link = tmp_path / "no_suffix"
    link.symlink_to(path)                                           # read in place
    assert registry.detect(link).name == fmt


def test_every_corpus_file_is_covered(corpus_wamit):
    found = {p.relative_to(corpus_wamit).as_posix() for p in corpus_wamit.rglob("*")
             if p.is_file() and p.name != "PROVENANCE.md"}
    assert found == {"mss_semisub/semisub.1", "mss_semisub/semisub.out",
                     "mss_tanker/tanker.gdf", "wecsim_sphere/sphere.1",
                     "wecsim_sphere/sphere.hst", "wecsim_sphere/sphere.gdf"}


# --- the CISCREA fixture: seed 000 eq. 12 --------------------------------------------------

def test_ciscrea_eq12_diagonal_exactly_and_whole_after_t_a_t():
    c = wamit.read_wamit_1(CIS / "ciscrea_ma1.1", rho=1025.0, length=0.5)
    for at in ("zero", "infinite"):
        ma = c.added_mass(at)
        assert (ma.frame, ma.reference_point, ma.units) == (WAMIT_ZUP, WAMIT_ORIGIN, SI)
        assert_allclose(np.diag(ma.values), np.diag(MA1), rtol=0, atol=5e-4)   # as printed
        assert_allclose(np.diag(ma.values), np.diag(MA1), rtol=1e-13)
        assert_allclose(T @ ma.values @ T, MA1, rtol=1e-13, atol=1e-15)     # eq. 12 entire
    assert c.header.startswith("WAMIT-style numeric output")
    assert c.added_mass().lines[0, 0] == 38 and c.zero.lines[0, 0] == 2


def test_ciscrea_rho_and_ulen_from_its_out():
    c = wamit.read_wamit_1(CIS / "ciscrea_ma1.1", out=CIS / "ciscrea_ma1.out")
    assert (c.rho, c.length) == (1025.0, 0.5)
    user = wamit.read_wamit_1(CIS / "ciscrea_ma1.1", rho=1025.0, length=0.5)
    assert c.isclose(user, rtol=0.0)
    run = wamit.read_wamit_out(CIS / "ciscrea_ma1.out")
    assert (run.length, run.gravity, run.rho, run.symmetry) == (0.5, 9.80665, 1025.0, ("none",))
    # the .out prints E14.6 (7 digits), the .1 fixture 15
    assert run.coefficients.isclose(user.nondimensional(), rtol=6e-7)


# --- inline cases --------------------------------------------------------------------------

LIMITS = ("-1.0 1 1 2.0\n-1.0 2 2 3.0\n-1.0 3 3 4.0\n-1.0 4 4 0.5\n-1.0 5 5 0.6\n"
          "-1.0 6 6 0.7\n")


def diag_block(per, values, b=None) -> str:
    return "".join(f"{per} {i} {i} {v}" + (f" {b}" if b is not None else "") + "\n"
                   for i, v in enumerate(values, start=1))


def test_fortran_d_exponents_tabs_blank_lines_and_a_limit_damping_column(tmp_path):
    text = ("  -0.1D+01\t1\t1\t0.2D+01\n\n" + LIMITS.split("\n", 1)[1] +
            diag_block("0.0", [1, 2, 3, 4, 5, 6], b=0.0))
    c = wamit.read_wamit_1(write(tmp_path, "d.1", text), nondimensional=True)
    assert c.zero.a[0, 0] == 2.0 and c.infinite.b is not None
    assert c.dimensional(1.0, 1.0).infinite.b is None                # B = 0 at the limits


def test_blocks_in_any_order_and_frequency_column(tmp_path):
    text = (diag_block("2.0", [1] * 6, b=0.5) + diag_block("0.0", [2] * 6) +
            diag_block("0.5", [3] * 6, b=0.25) + LIMITS)
    path = write(tmp_path, "f.1", text)
    by_period = wamit.read_wamit_1(path, nondimensional=True)
    assert_allclose(by_period.omegas, [math.pi, 4 * math.pi], rtol=1e-15)
    assert by_period.blocks[0].a[0, 0] == 1.0                       # T = 2 s first
    by_freq = wamit.read_wamit_1(path, column1="frequency", nondimensional=True)
    assert_array_equal(by_freq.omegas, [0.5, 2.0]) and by_freq.column1 == "frequency"
    assert by_freq.block(0.5).a[0, 0] == 3.0 and by_freq.infinite.a[0, 0] == 2.0
    d = wamit.read_wamit_1(path, column1="frequency", rho=2.0, length=1.0)
    assert d.damping(2.0).values[0, 0] == 2.0 * 2.0 * 0.5           # rho omega L^3 Bbar
    with pytest.raises(ParseError, match="column1 'wavenumber'"):
        wamit.read_wamit_1(path, column1="wavenumber")


def test_two_bodies_omitted_entries_and_units(tmp_path):
    text = diag_block("0.0", [1.0] * 12) + "0.0 1 7 0.25\n0.0 7 1 0.25\n"
    c = wamit.read_wamit_1(write(tmp_path, "two.1", text), rho=1000.0, length=2.0)
    ma = c.added_mass()
    assert (ma.n, ma.n_bodies, ma.dofs[6]) == (12, 2, "surge2")
    assert ma.values[0, 6] == 1000.0 * 8 * 0.25 and ma.values[3, 3] == 1000.0 * 32
    assert ma.values[9, 9] == 1000.0 * 32 and ma.unit(9, 9) == "kg.m^2"
    assert not ma.present[0, 1] and ma.values[0, 1] == 0.0 and ma.line(0, 1) is None
    assert ma.line(6, 0) == 14


@pytest.mark.parametrize("row, line, words", [
    ("0.0 1 1", 7, "3 fields where a limit row"),
    ("2.0 1 1 1.0 2.0 3.0", 7, "6 fields where a period row has 5"),
    ("0.0 1.5 1 1.0", 7, "I '1.5' is not a mode number"),
    ("0.0 1 -2 1.0", 7, "J = -2: WAMIT numbers modes from 1"),
    ("0.0 1 2 **************", 7, "overflowed WAMIT's E14.6 field"),
    ("0.0 1 2 inf", 7, "A is inf"),
    ("FORCE run date", 7, "PER 'FORCE' is not a number"),
    ("-1.0 1 1 9.0", 7, r"\(1,1\) is given twice in the PER = -1 \(zero-frequency limit\) "
                        "block \\(first at line 1\\)")])
def test_malformed_rows_name_their_line(tmp_path, row, line, words):
    path = write(tmp_path, "bad.1", LIMITS + row + "\n")
    with pytest.raises(ParseError, match=words) as err:
        wamit.read_wamit_1(path, nondimensional=True)
    assert (err.value.line, err.value.text) == (line, row)
    assert str(err.value).startswith(f"{path}:{line}: ") and err.value.hint


def test_empty_or_header_only_file(tmp_path):
    for text in ("", " WAMIT Numeric Output -- header only\n"):
        with pytest.raises(ParseError, match="no coefficient rows") as err:
            wamit.read_wamit_1(write(tmp_path, "e.1", text), nondimensional=True)
        assert err.value.line == 1


def test_length_and_bodies_from_gdf_and_out(tmp_path):
    gdf = write(tmp_path, "b.gdf", "body\n0.5 9.80665 ULEN GRAV\n0 0\n1\n" +
                "0 0 0\n1 0 0\n1 1 0\n0 1 0\n")
    c = wamit.read_wamit_1(write(tmp_path, "l.1", LIMITS), rho=1000.0, gdf=gdf)
    assert c.length == 0.5 and c.provenance["length"] == f"{gdf}:2"
    with pytest.raises(ConventionError, match="length = 1.0 disagrees with 0.5"):
        wamit.read_wamit_1(tmp_path / "l.1", rho=1000.0, length=1.0, gdf=gdf)
    with pytest.raises(ConventionError, match="bodies = 2 disagrees with 1"):
        wamit.read_wamit_1(tmp_path / "l.1", bodies=2, out=CIS / "ciscrea_ma1.out")


def test_gdf_in_feet_twelve_numbers_a_line_and_refusals(tmp_path):
    panel = "0 0 0 1 0 0 1 1 0 0 1 0\n"
    ft = wamit.read_wamit_gdf(write(tmp_path, "ft.gdf", f"h\n2.0 32.174\n1 0\n2\n{panel * 2}"))
    assert (ft.length_unit, ft.ulen, ft.n_panels, ft.isx) == ("ft", 2 * 0.3048, 2, 1)
    assert ft.vertices[0, 2, 1] == 0.3048 and ft.gravity == pytest.approx(9.80665, rel=1e-4)
    cases = [(f"h\n1 5.0\n0 0\n1\n{panel}", 2, "GRAV = 5.0 implies no known length unit"),
             (f"h\n1 9.81\n0 2\n1\n{panel}", 3, "ISX and ISY must be 0 or 1"),
             (f"h\n1 9.81\n0 0\n2\n{panel}", 5, "ends after 1 of NPAN = 2 panels"),
             (f"h\n1 9.81\n0 0\n1\n{panel}{panel}", 6, "more numbers than NPAN = 1"),
             (f"h\n1 9.81\n0 0\n1\n0 0 0\n1 0\n", 6, "2 numbers where a vertex line has 3"),
             (f"h\n1 9.81\n0 0\n1\n0 0 nan\n1 0 0\n1 1 0\n0 1 0\n", 5, "coordinate is nan")]
    for text, line, words in cases:
        with pytest.raises(ParseError, match=words) as err:
            wamit.read_wamit_gdf(write(tmp_path, "bad.gdf", text))
        assert err.value.line == line
    assert wamit.read_wamit_gdf(tmp_path / "ft.gdf", length_unit="m").ulen == 2.0


# --- writer and round trips ----------------------------------------------------------------

def _written(path, text: str):
    path.write_bytes(text.encode())             # bytes: the line endings exactly as formatted
    return path


def test_writer_wamit_layout_exact_text(tmp_path):
    c = HydroCoefficients.from_arrays(
        zero=np.diag([1.30848e04, 2, 3, 4, 5, 6]), infinite=np.eye(6), omegas=[2 * math.pi / 4.5],
        a=[np.eye(6) * 7.972324e03], b=[np.eye(6) * 4.448559e03], units=NONDIMENSIONAL,
        present=np.eye(6, dtype=bool))
    path = _written(tmp_path / "w.1", wamit.format_wamit_1(c, newline="\r\n"))
    lines = path.read_bytes().decode().split("\r\n")
    assert lines[0] == " -1.000000E+00     1     1  1.308480E+04"
    assert lines[6] == "  0.000000E+00     1     1  1.000000E+00"
    assert lines[12] == "  4.500000E+00     1     1  7.972324E+03  4.448559E+03"
    assert len(lines) == 19 and lines[-1] == ""
    back = wamit.read_wamit_1(path, nondimensional=True)
    assert back.isclose(c, rtol=1e-6) and back.zero.present.sum() == 6


def test_writer_round_trips_the_ciscrea_fixture(tmp_path):
    c = wamit.read_wamit_1(CIS / "ciscrea_ma1.1", rho=1025.0, length=0.5)
    _written(tmp_path / "rt.1", wamit.format_wamit_1(c, digits=17, header=" round trip"))
    back = wamit.read_wamit_1(tmp_path / "rt.1", rho=1025.0, length=0.5)
    assert back.isclose(c, rtol=1e-15) and back.header == "round trip"


def spd(draw) -> np.ndarray:
    elems = st.floats(-1.0, 1.0, allow_nan=False)
    m = np.array(draw(st.lists(elems, min_size=36, max_size=36))).reshape(6, 6)
    scales = np.array(draw(st.lists(st.floats(1e-3, 1e3), min_size=6, max_size=6)))
    a = m @ m.T + 0.1 * np.eye(6)
    return a * np.sqrt(np.outer(scales, scales))                  # kg ... kg m^2 spread


@st.composite
def runs(draw):
    return (spd(draw), spd(draw), draw(st.floats(0.01, 30.0)), draw(st.floats(1.0, 1100.0)),
            draw(st.floats(0.05, 20.0)))


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(run=runs())
def test_any_spd_matrix_written_as_wamit_reads_back(tmp_path_factory, run):
    a, b, omega, rho, length = run
    c = HydroCoefficients.from_arrays(infinite=a, zero=a, omegas=[omega], a=[a], b=[b],
                                      units=SI, rho=rho, length=length)
    path = tmp_path_factory.mktemp("rt") / "m.1"
    _written(path, wamit.format_wamit_1(c, digits=17))
    back = wamit.read_wamit_1(path, rho=rho, length=length)
    assert_allclose(back.added_mass("infinite").values, a, rtol=1e-10)
    assert_allclose(back.damping(omega).values, b, rtol=1e-10)
    assert back.isclose(c, rtol=1e-10)


# --- malformed fixtures (fixtures/bad/README_added_mass.md) --------------------------------

BAD_WAMIT = [
    ("wamit-wrong-columns.1", {}, ParseError, 15, "4 fields where a period row has 5"),
    ("wamit-zero-index.1", {}, ParseError, 9, "I = 0: WAMIT numbers modes from 1"),
    ("wamit-beyond-bodies.1", {"bodies": 1}, ParseError, 4, "I = 7 is beyond mode 6 of 1 body"),
    ("wamit-beyond-bodies.1", {}, ParseError, 7, r"no diagonal entry A\(7,7\) \(body 2 of 2"),
    ("wamit-body-without-diagonal.1", {}, ParseError, 8,
     r"PER = 0 \(infinite-frequency limit\) block has no diagonal entry A\(7,7\)"),
    ("wamit-missing-limit.1", {"require": "both"}, ParseError, 12,
     r"no PER = 0 \(infinite-frequency limit\) block"),
    ("wamit-nan.1", {}, ParseError, 5, "A is NaN"),
]


@pytest.mark.parametrize("name, options, error, line, words", BAD_WAMIT,
                         ids=[f"{r[0]}{'+' if r[1] else ''}" for r in BAD_WAMIT])
def test_bad_wamit_fixture_refused_with_type_and_line(name, options, error, line, words):
    path = BAD / name
    with pytest.raises(error, match=words) as err:
        wamit.read_wamit_1(path, nondimensional=True, **options)
    assert (err.value.path, err.value.line) == (str(path), line)
    assert str(err.value).startswith(f"{path}:{line}: ") and err.value.hint


def test_missing_limit_is_fine_unless_asked_for():
    c = wamit.read_wamit_1(BAD / "wamit-missing-limit.1", nondimensional=True,
                           require="zero")
    assert c.infinite is None and c.zero is not None and len(c.blocks) == 1


def test_rho_unknown_is_refused_saying_how_to_give_it():
    path = BAD / "wamit-no-rho.1"
    with pytest.raises(ConventionError, match="water density rho is unknown") as err:
        wamit.read_wamit_1(path, length=1.0)
    assert (err.value.path, err.value.line) == (str(path), None)
    assert str(err.value).startswith(f"{path}: ")
    assert "rho=1025" in err.value.hint and "--rho" in err.value.hint
    out = BAD / "wamit-no-density.out"
    with pytest.raises(ConventionError, match="prints no 'Water density'") as err:
        wamit.read_wamit_1(path, out=out)
    assert (err.value.path, err.value.line) == (str(out), 12) and "--rho" in err.value.hint
    c = wamit.read_wamit_1(path, out=out, rho=1025.0)               # ULEN from the .out
    assert (c.rho, c.length, c.provenance["rho"]) == (1025.0, 0.5, "user")
    with pytest.raises(ConventionError, match="water density"):     # through the registry
        registry.read(path, length=1.0)


def test_higher_order_gdf_is_refused_with_a_clear_message():
    path = BAD / "wamit-higher-order.gdf"
    with pytest.raises(ParseError, match=r"NPATCH IGDEF = 6 -10\): a higher-order GDF") as err:
        registry.read(path)
    assert err.value.line == 4 and "ILOWHI=0" in err.value.hint


# --- registry ------------------------------------------------------------------------------

def test_formats_and_families():
    fmts = registry.formats()
    assert {n: fmts[n].family for n in ("wamit-1", "wamit-out", "wamit-hst", "wamit-gdf")} == {
        "wamit-1": "added-mass", "wamit-out": "wamit-out", "wamit-hst": "hydrostatics",
        "wamit-gdf": "mesh"}
    assert registry.read(CIS / "ciscrea_ma1.1", rho=1025.0, length=0.5).format == "wamit-1"
    assert registry.read(CIS / "ciscrea_ma1.out").format == "wamit-out"
    assert registry.read(BAD / "wamit-no-rho.1", nondimensional=True).format == "wamit-1"
    assert registry.detect(CIS / "ciscrea_ma1.out").name == "wamit-out"
    assert registry.detect(CIS / "ciscrea_ma1.1", families=("added-mass",)).name == "wamit-1"


def test_sniffers_do_not_claim_each_other(tmp_path):
    one = head_lines(CIS / "ciscrea_ma1.1")
    assert wamit._sniff_1(one) == 0.8 and wamit_files._sniff_hst(one) == 0.0
    assert wamit_files._sniff_out(one) == 0.0 and wamit_files._sniff_gdf(one) == 0.0
    hst = write(tmp_path, "h.txt", " WAMIT -- Force Output File -- x.hst\n1 1 0.0\n1 2 0.5\n")
    assert registry.detect(hst).name == "wamit-hst"
    renamed = write(tmp_path, "added_mass", LIMITS)
    assert registry.detect(renamed).name == "wamit-1"


def test_bodies_known_from_the_out_bound_the_modes():
    with pytest.raises(ParseError, match="I = 7 is beyond mode 6 of 1 body") as err:
        wamit.read_wamit_1(BAD / "wamit-beyond-bodies.1", out=CIS / "ciscrea_ma1.out")
    assert err.value.line == 4


OUT_TWO_BODIES = """ WAMIT  Version 7.2(x64)
 Input from Geometric Data Files:
                               N=  1     float.gdf
                               N=  2     spar.gdf

 Gravity:     32.1740                Length scale:        2.00000
 Water depth:        100.0
 Global Symmetries: none
 XBODY =    1.0000 YBODY =    0.0000 ZBODY =   -1.0000 PHIBODY =  90.0
 Volumes (VOLX,VOLY,VOLZ):           100.0      100.0      100.0
 C(3,3),C(3,4),C(3,5):   1.5E+01-2.0E+00   0.0000
 XBODY =   -1.0000 YBODY =    0.0000 ZBODY =   -1.0000 PHIBODY =   0.0
 Volumes (VOLX,VOLY,VOLZ):           200.0      200.0      200.0

 Wave period = zero                 Wavenumber = infinite
    ADDED-MASS COEFFICIENTS
     I     J         A(I,J)

""" + "".join(f"{i:6d}{i:6d}   1.000000E+00\n" for i in range(1, 13)) + """

 Wave period (sec) =  4.000000E+00        Wavenumber (kL) =  1.0
    ADDED-MASS AND DAMPING COEFFICIENTS
     I     J         A(I,J)         B(I,J)

""" + "".join(f"{i:6d}{i:6d}   2.000000E+00  3.000000E-01\n" for i in range(1, 13))


def test_out_with_two_bodies_in_feet(tmp_path):
    run = wamit.read_wamit_out(write(tmp_path, "two.out", OUT_TWO_BODIES))
    ft = 0.3048
    assert (run.gdf_files, run.n_bodies, run.symmetry) == (("float.gdf", "spar.gdf"), 2,
                                                           ("none",))
    assert (run.length_unit, run.length, run.depth, run.rho) == ("ft", 2 * ft, 100 * ft, None)
    assert run.xbody == ((1 * ft, 0.0, -1 * ft, 90.0), (-1 * ft, 0.0, -1 * ft, 0.0))
    assert_allclose(run.volumes, [[100 * ft ** 3] * 3, [200 * ft ** 3] * 3], rtol=1e-15)
    assert run.restoring == ({(3, 3): 15.0, (3, 4): -2.0, (3, 5): 0.0}, {})   # glued numbers
    c = run.coefficients
    assert (c.n_dof, len(c.blocks), c.zero) == (12, 1, None)
    assert c.block(2 * math.pi / 4.0).b[11, 11] == 0.3 and c.infinite.a[6, 6] == 1.0
    one = write(tmp_path, "two.1", "0.0 1 1 1.0\n0.0 2 2 1.0\n0.0 3 3 1.0\n0.0 4 4 1.0\n"
                "0.0 5 5 1.0\n0.0 6 6 1.0\n")
    with pytest.raises(ParseError, match=r"no diagonal entry A\(7,7\) \(body 2 of 2"):
        wamit.read_wamit_1(one, out=tmp_path / "two.out", nondimensional=True)


def test_write_one_matrix_as_both_limits(tmp_path):
    abar = T @ MA1 @ T / (1025.0 * 0.5 ** np.array(
        [[3 + (i >= 3) + (j >= 3) for j in range(6)] for i in range(6)]))
    _written(tmp_path / "m.1", wamit.format_wamit_1_matrix(abar, digits=17))
    back = wamit.read_wamit_1(tmp_path / "m.1", rho=1025.0, length=0.5, require="both")
    assert_allclose(T @ back.added_mass("zero").values @ T, MA1, rtol=1e-14, atol=1e-16)
    assert_array_equal(back.zero.a, back.infinite.a)
    assert back.zero.present.all() and back.infinite.lines[0, 0] == 37


def _same(a, b) -> bool:
    return a.n_dof == b.n_dof and a.header == b.header and len(a.all_blocks()) == len(
        b.all_blocks()) and all(x.isclose(y, rtol=0) and np.array_equal(x.lines, y.lines)
                                for x, y in zip(a.all_blocks(), b.all_blocks()))


@pytest.mark.parametrize("name", ["ciscrea_ma1.1"])
def test_fast_and_line_by_line_paths_agree(name):
    from auvmodel.parsers.wamit import _rows_1, assemble
    from auvmodel.parsers.wamit_fast import read_fast
    from auvmodel.parsers.textfile import read_text
    path = str(FIXTURES / "wamit" / name)
    fast = read_fast(path, "period", None, ())
    text = read_text(path)
    rows, header = _rows_1(path, text, "period", None)
    slow = assemble(path, "wamit-1", rows, header=header, text=text.splitlines())
    assert fast is not None and _same(fast, slow)


def test_fast_path_agrees_on_the_corpus(corpus_wamit):
    from auvmodel.parsers.wamit import _rows_1, assemble
    from auvmodel.parsers.wamit_fast import read_fast
    from auvmodel.parsers.textfile import read_text
    for path in (corpus_wamit / "mss_semisub" / "semisub.1", corpus_wamit / "wecsim_sphere" / "sphere.1"):
        fast = read_fast(str(path), "period", None, ())
        text = read_text(path)
        rows, header = _rows_1(str(path), text, "period", None)
        slow = assemble(str(path), "wamit-1", rows, header=header, text=text.splitlines())
        assert fast is not None and _same(fast, slow)
