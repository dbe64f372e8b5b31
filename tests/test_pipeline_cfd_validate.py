"""Validation of CFD against experiment: seed 001 Tables 5 and 6."""
from __future__ import annotations

import warnings

import pytest

from auvmodel.parsers.errors import FitError, FitWarning, ParseError
from auvmodel.pipeline.cfd.validate import rounding_allowance, validate

from conftest import FIXTURES

SEED = FIXTURES / "seed001"
TABLE5_PRINTED = [3.63, 1.45, 0.72, 0.97, 1.04, 2.82]
TABLE6_PRINTED = [3.45, 5.78, 1.23, 6.79, 2.67]


def _validate(path, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = validate(str(path), **kw)
    return r, [str(w.message) for w in caught if issubclass(w.category, FitWarning)]


def test_table5_rows_1_to_5_reproduce_row_6_is_misprinted():
    r, msgs = _validate(SEED / "validation_table5.csv")
    errs = [x.error_percent for x in r.rows]
    assert errs[0] == pytest.approx(TABLE5_PRINTED[0], abs=0.15)
    assert errs[1:5] == pytest.approx(TABLE5_PRINTED[1:5], abs=0.05)
    assert errs[5] == pytest.approx(2.7834, abs=1e-4)            # 2.82 printed
    assert [x.printed_percent for x in r.rows] == TABLE5_PRINTED
    assert r.mismatches == (7,)                                   # file line of row 6
    assert [x.printed_mismatch for x in r.rows] == [False] * 5 + [True]
    assert len(msgs) == 1 and msgs[0].startswith(f"{SEED / 'validation_table5.csv'}:7:")
    assert "2.78 %" in msgs[0] and "2.82" in msgs[0]


def test_table5_mean_max_and_pass():
    r, _ = _validate(SEED / "validation_table5.csv", tolerance_percent=5.0)
    assert r.mean_percent == pytest.approx(1.77088, abs=1e-5)
    assert r.max_percent == pytest.approx(3.66133, abs=1e-5)
    assert r.passed
    b = r.as_block()
    assert b["result"] == "pass" and b["max_error_line"] == 2
    assert b["x"] == {"column": "velocity", "unit": "knot"}
    assert b["rows"][0]["x_si"] == pytest.approx(5.92 * 1852 / 3600)
    assert not _validate(SEED / "validation_table5.csv", tolerance_percent=3.0)[0].passed


def test_table6_row_5_is_misprinted_and_the_case_fails_at_5_percent():
    r, msgs = _validate(SEED / "validation_table6.csv")
    errs = [x.error_percent for x in r.rows]
    assert errs[:4] == pytest.approx(TABLE6_PRINTED[:4], abs=0.05)
    assert errs[4] == pytest.approx(1.2237, abs=1e-4)             # 2.67 printed
    assert r.mismatches == (6,)
    assert r.as_block()["rows"][4]["difference_pp"] == pytest.approx(-1.4463, abs=1e-4)
    assert r.mean_percent == pytest.approx(3.68993, abs=1e-5)
    assert r.max_percent == pytest.approx(6.78966, abs=1e-5)
    assert not r.passed and r.as_block()["result"] == "fail"
    assert _validate(SEED / "validation_table6.csv", tolerance_percent=7.0)[0].passed
    assert len(msgs) == 1 and ":6:" in msgs[0]


def test_rounding_allowance_and_fixed_tolerance():
    # row 6 of Table 5: drags to 0.1 N change the error by at most ~0.0145 pp
    assert rounding_allowance(697.0, 716.4, 2.82) == pytest.approx(0.0195, abs=2e-4)
    assert rounding_allowance(87.4, 90.6, 3.63) == pytest.approx(0.1216, abs=2e-4)
    r, _ = _validate(SEED / "validation_table5.csv", printed_tolerance_pp=0.05)
    assert r.mismatches == ()
    r, _ = _validate(SEED / "validation_table5.csv", printed_tolerance_pp=0.02)
    assert r.mismatches == (2, 7)


def test_without_printed_column(tmp_path):
    p = tmp_path / "v.csv"
    p.write_text("speed (m/s),CFD drag (N),test drag (N)\n0.5,10.5,10.0\n1.0,38.0,40.0\n")
    r, msgs = _validate(p)
    assert [x.error_percent for x in r.rows] == pytest.approx([5.0, 5.0])
    assert [x.signed_error_percent for x in r.rows] == pytest.approx([5.0, -5.0])
    assert r.experiment_column == "test drag" and r.numerical_column == "CFD drag"
    assert r.passed and r.mismatches == () and msgs == []
    assert r.as_block()["rows"][0]["printed_error_percent"] is None


def test_unknown_columns_and_zero_experiment(tmp_path):
    p = tmp_path / "a.csv"
    p.write_text("speed (m/s),drag a (N),drag b (N)\n0.5,10.5,10.0\n")
    with pytest.raises(ParseError) as exc:
        validate(str(p))
    assert exc.value.line == 1 and "experimental" in str(exc.value)
    r = validate(str(p), experiment="drag a", numerical="drag b")
    assert r.rows[0].error_percent == pytest.approx(0.5 / 10.5 * 100)
    q = tmp_path / "z.csv"
    q.write_text("speed (m/s),experiment (N),numerical (N)\n0.5,1.0,1.1\n0.0,0.0,0.0\n")
    with pytest.raises(FitError) as exc:
        validate(str(q))
    assert exc.value.line == 3 and str(exc.value).startswith(f"{q}:3: ")
