"""Mesh-independence studies (Celik et al. 2008) and seed 001 Table 4."""
from __future__ import annotations

import pickle
import warnings

import pytest

from auvmodel.parsers.errors import AuvModelError, FitError, FitWarning, ParseError, UnitError
from auvmodel.pipeline.cfd.mesh_study import celik, mesh_study

from conftest import FIXTURES

TABLE4 = FIXTURES / "seed001" / "mesh_study_table4.csv"


def _study(path, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = mesh_study(str(path), **kw)
    return r, [str(w.message) for w in caught if issubclass(w.category, FitWarning)]


def _write(tmp_path, text, name="mesh.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.fixture(scope="module")
def table4():
    return _study(TABLE4, selected=0.025, tolerance_percent=3.0)


def test_table4_failed_run_is_reported_and_excluded(table4):
    r, msgs = table4
    assert [x.line for x in r.failed] == [8]
    assert r.failed[0].face_size == pytest.approx(0.1) and r.failed[0].marker == "abnormal"
    assert len(r.runs) == 6 and all(x.face_size != 0.1 for x in r.runs)
    assert any(m.startswith(f"{TABLE4}:8:") and "failed" in m for m in msgs)
    assert r.as_block()["failed"] == [{"line": 8, "face_size": 0.1, "cells": None,
                                       "marker": "abnormal"}]


def test_table4_converged_range_within_2_8_of_selected_2_9_of_finest(table4):
    r, _ = table4
    b = r.as_block()["converged_range"]
    assert b["cells"] == [2919002.0, 5062880.0]
    assert b["face_size"] == pytest.approx([0.02, 0.035])
    assert b["reference_line"] == 3
    assert b["max_deviation_from_selected_percent"] == pytest.approx(2.7706, abs=1e-4)
    assert b["max_deviation_from_finest_percent"] == pytest.approx(2.9151, abs=1e-4)
    assert b["max_deviation_from_selected_percent"] == pytest.approx(2.8, abs=5e-2)
    assert b["max_deviation_from_finest_percent"] == pytest.approx(2.9, abs=5e-2)


def test_table4_successive_changes_and_coarse_meshes_non_monotonic(table4):
    r, msgs = table4
    assert r.changes_percent == pytest.approx([0.14856, 0.46576, 2.31564, 20.2448, 6.50526],
                                              abs=1e-4)
    assert r.non_monotonic_lines == (6, 7)            # 0.05 m and 0.075 m
    runs = r.as_block()["runs"]
    assert [x["face_size"] for x in runs if not x["monotonic"]] == [0.05, 0.075]
    assert any(f"{TABLE4}:6:" in m and "asymptotic" in m for m in msgs)


def test_table4_ratios_and_observed_order_far_above_formal(table4):
    r, msgs = table4
    fs, nc = r.richardson, r.richardson_cells
    assert fs.lines == (2, 3, 4) and fs.measure == "face size"
    assert (fs.r21, fs.r32) == pytest.approx((1.25, 1.20))
    assert (nc.r21, nc.r32) == pytest.approx((1.04056, 1.08573), abs=1e-5)
    assert fs.observed_order == pytest.approx(6.7773, abs=1e-3)
    assert nc.observed_order == pytest.approx(6.6370, abs=1e-3)
    assert fs.convergence == nc.convergence == "monotonic"
    assert sum("below 1.3" in m for m in msgs) == 4
    high = [m for m in msgs if "above 1.5 x the formal order 2" in m]
    assert len(high) == 2 and "6.78" in high[0] and "6.64" in high[1]
    assert list(r.warnings) == msgs


def test_table4_capped_order_gives_gci(table4):
    r, _ = table4
    fs = r.richardson
    assert fs.order_used == 2.0 and fs.safety_factor == 1.25
    assert fs.extrapolated == pytest.approx(2113.868, abs=1e-3)
    assert fs.gci_fine_percent == pytest.approx(0.33012, abs=1e-4)
    assert r.richardson_cells.extrapolated == pytest.approx(2146.139, abs=1e-3)


def test_safety_factor_option_keeps_observed_order():
    r, _ = _study(TABLE4, high_order="safety-factor")
    fs = r.richardson
    assert fs.order_used == pytest.approx(fs.observed_order) and fs.safety_factor == 3.0
    rp = 1.25 ** fs.observed_order
    assert fs.extrapolated == pytest.approx((rp * 2108.3 - 2105.168) / (rp - 1))
    assert fs.extrapolated == pytest.approx(2109.185, abs=1e-3)
    assert fs.gci_fine_percent == pytest.approx(3 * 100 * 3.132 / 2108.3 / (rp - 1))


def test_default_tolerance_uses_finest_reference():
    r, _ = _study(TABLE4)
    b = r.as_block()["converged_range"]
    assert b["tolerance_percent"] == 5.0 and b["reference_line"] == 2
    assert b["lines"] == [2, 3, 4, 5] and b["max_deviation_from_selected_percent"] is None


def test_synthetic_second_order_constant_ratio_is_exact(tmp_path):
    f_exact, c = 10.0, 3.0
    hs = [0.01, 0.02, 0.04, 0.08]
    text = "face size (mm),drag (kN)\n" + "".join(
        f"{h * 1000:g},{(f_exact + c * h ** 2) / 1000!r}\n" for h in reversed(hs))
    r, msgs = _study(_write(tmp_path, text))
    g = r.richardson
    assert g.r21 == pytest.approx(2.0) and g.r32 == pytest.approx(2.0)
    assert g.observed_order == pytest.approx(2.0, abs=1e-9) and g.iterations == 0
    assert g.extrapolated == pytest.approx(f_exact, rel=1e-12)
    f1, f2 = f_exact + c * 1e-4, f_exact + c * 4e-4
    assert g.e_a_percent == pytest.approx(100 * abs((f1 - f2) / f1))
    assert g.gci_fine_percent == pytest.approx(1.25 * 100 * abs((f1 - f2) / f1) / 3.0)
    assert g.e_ext_percent == pytest.approx(100 * c * 1e-4 / f_exact, rel=1e-6)
    assert msgs == [] and r.non_monotonic_lines == ()


def test_synthetic_varying_ratio_recovers_order_by_iteration():
    f = lambda h: 5.0 + 2.0 * h ** 1.5
    h = (1.0, 1.5, 2.4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g = celik(h, tuple(f(x) for x in h), formal_order=2.0)
    assert g.iterations > 1
    assert g.observed_order == pytest.approx(1.5, abs=1e-9)
    assert g.extrapolated == pytest.approx(5.0, abs=1e-9)


def test_cell_counts_only_use_cube_root(tmp_path):
    text = "mesh scale,drag (N)\n1000,13.0\n8000,10.75\n64000,10.1875\n"
    r, _ = _study(_write(tmp_path, text))
    g = r.richardson
    assert g.measure == "cell count" and r.richardson_cells is None
    assert (g.r21, g.r32) == pytest.approx((2.0, 2.0))
    assert g.observed_order == pytest.approx(2.0) and g.extrapolated == pytest.approx(10.0)


def test_oscillatory_convergence_warns(tmp_path):
    text = "face size (m),drag (N)\n0.01,10.0\n0.02,10.4\n0.04,9.0\n"
    r, msgs = _study(_write(tmp_path, text))
    assert r.richardson.convergence == "oscillatory"
    assert any("oscillatory" in m for m in msgs)


def test_markers_and_blanks_are_failed_runs(tmp_path):
    text = ("# comment\nface size (m);drag (N)\n0.01;10.0003\n0.02;10.0012\n0.04;\n"
            "0.05;NaN\n0.06;failed\n0.08;10.0192\n")
    r, _ = _study(_write(tmp_path, text))
    assert [x.line for x in r.failed] == [5, 6, 7]
    assert [x.marker for x in r.failed] == ["", "NaN", "failed"]
    assert r.richardson.observed_order == pytest.approx(2.0, abs=1e-3)


def test_fewer_than_three_valid_meshes_is_an_error(tmp_path):
    p = _write(tmp_path, "face size (m),drag (N)\n0.01,10.0\n0.02,10.4\n0.04,failed\n")
    with pytest.raises(FitError) as exc, pytest.warns(FitWarning, match="failed"):
        mesh_study(str(p))
    assert exc.value.line == 4 and "2 valid mesh(es)" in str(exc.value)
    assert str(exc.value).startswith(f"{p}:4: ")
    assert "needs at least three" in str(exc.value)
    again = pickle.loads(pickle.dumps(exc.value))
    assert isinstance(again, AuvModelError) and again.line == 4


def test_bad_number_names_path_and_line(tmp_path):
    p = _write(tmp_path, "face size (m),drag (N)\n0.01,10.0\n0.02,1O.4\n0.04,11\n")
    with pytest.raises(ParseError) as exc:
        mesh_study(str(p))
    assert exc.value.line == 3 and "'1O.4'" in str(exc.value)


def test_missing_size_unit_and_unknown_quantity_unit(tmp_path):
    p = _write(tmp_path, "face size,drag (N)\n0.01,10\n0.02,11\n0.04,12\n")
    with pytest.raises(UnitError) as exc:
        mesh_study(str(p))
    assert exc.value.line == 1
    p = _write(tmp_path, "face size (m),drag (furlong)\n0.01,10\n0.02,11\n0.04,12\n", "b.csv")
    with pytest.raises(UnitError) as exc:
        mesh_study(str(p))
    assert exc.value.line == 1 and "furlong" in str(exc.value)


def test_duplicate_mesh_size_is_an_error(tmp_path):
    p = _write(tmp_path, "face size (m),drag (N)\n0.01,10\n0.02,11\n0.02,12\n0.04,13\n")
    with pytest.raises(ParseError) as exc:
        mesh_study(str(p))
    assert exc.value.line in (3, 4) and "same size" in str(exc.value)


def test_identical_fine_values_are_an_error(tmp_path):
    p = _write(tmp_path, "face size (m),drag (N)\n0.01,10\n0.02,10\n0.04,12\n")
    with pytest.raises(FitError) as exc:
        mesh_study(str(p))
    assert exc.value.line == 2 and "undefined" in str(exc.value)


def test_as_block_is_plain_data(table4):
    r, _ = table4
    b = r.as_block()
    assert list(b) == ["file", "quantity", "unit", "runs", "failed", "richardson",
                       "richardson_cells", "converged_range", "non_monotonic_lines", "warnings"]
    assert b["quantity"] == "drag" and b["unit"] == "N"
    assert b["runs"][3]["deviation_from_selected_percent"] == pytest.approx(2.7706, abs=1e-4)

    def plain(v):
        if isinstance(v, dict):
            return all(isinstance(k, str) and plain(x) for k, x in v.items())
        if isinstance(v, list):
            return all(plain(x) for x in v)
        return v is None or type(v) in (str, int, float, bool)
    assert plain(b)
