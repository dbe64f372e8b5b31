"""Design sweeps: seed 001 Tables 11, 13 and 15 (fixtures/seed001_sweeps/README.md)."""
import pickle
import warnings
from pathlib import Path

import numpy as np
import pytest

from auvmodel.parsers.errors import AuvModelError, FitError, FitWarning
from auvmodel.pipeline.cfd.design_sweep import design_sweep, fit_polynomial

FIX = Path(__file__).resolve().parent.parent / "fixtures" / "seed001_sweeps"
T11 = FIX / "table11_parameter1.csv"
T13 = FIX / "table13_convex_parameter2.csv"
T15 = FIX / "table15_pre_post.csv"


def _quiet(*args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        return design_sweep(*args, **kw)


def test_table11_cubic_minimum_at_27_5_degrees():
    r = _quiet(T11, order=3, quantities=["drag_x"])
    q = r.quantity("drag_x")
    assert q.fit.order == 3 and q.fit.chosen_by == "given"
    assert q.fit.coefficients == pytest.approx([247.8404, -0.58798, -0.283535, 0.00712586],
                                               rel=1e-4)
    assert q.optimum.parameter == pytest.approx(27.5, abs=5e-2)
    assert q.optimum.parameter == pytest.approx(27.5256, abs=1e-3)
    assert q.optimum.bracket == (27.0, 28.0)
    assert not q.optimum.at_boundary
    assert q.raw_best.parameters == (28.0,) and not q.raw_best.tie
    assert r.parameter_unit == "deg" and q.unit == "N"


def test_table11_near_tie_reported_as_tie():
    q = _quiet(T11, order=3, quantities=["drag_x"], tie_tolerance=1e-4).quantity("drag_x")
    assert q.raw_best.tie and q.raw_best.parameters == (27.0, 28.0)
    assert q.raw_best.lines == (9, 10)
    assert q.as_block()["raw_best"]["parameter"] == [27.0, 28.0]


def test_optimum_outside_data_is_boundary_and_flagged():
    with pytest.warns(FitWarning, match="outside the sampled range"):
        r = design_sweep(T11, order=2, quantities=["drag_x"])
    o = r.quantity("drag_x").optimum
    assert o.at_boundary and o.parameter == 30.0 and o.bracket == (30.0, 30.0)
    with pytest.warns(FitWarning):
        o13 = design_sweep(T13, order=2, quantities=["drag_x"]).quantity("drag_x").optimum
    assert o13.at_boundary and o13.parameter == 332.0


def test_table13_raw_best_290_mm():
    r = _quiet(T13, order=3)
    q = r.quantity("drag_x")
    assert q.raw_best.parameters == (290.0,) and q.raw_best.value == 114.5748
    assert q.raw_best.lines == (10,)
    assert r.parameter == "parm2" and r.parameter_unit == "mm"
    # the cubic's interior minimum is near the raw best
    assert q.optimum.parameter == pytest.approx(311.78, abs=0.05)
    assert q.optimum.bracket == (310.0, 320.0)


def test_table15_percent_change():
    r = design_sweep(T15, order=None, change=True)
    x, z = r.quantity("drag_x").change, r.quantity("drag_z").change
    assert x.reduction_percent == pytest.approx(18.338, abs=5e-4)
    assert z.reduction_percent == pytest.approx(32.083, abs=5e-4)
    assert x.change_percent == pytest.approx(-18.3377, abs=1e-4)
    assert (x.baseline, x.final) == (338.0139, 276.0298)
    block = r.as_block()
    assert list(block) == ["conventions", "parameter", "quantities", "provenance"]
    assert block["quantities"]["drag_z"]["change"]["reduction_percent"] == pytest.approx(32.0825,
                                                                                        abs=1e-4)
    assert "fit" not in block["quantities"]["drag_x"]


def test_change_between_named_parameter_values():
    c = _quiet(T11, order=3, quantities=["drag_x"], change=True, baseline=0, final=28
               ).quantity("drag_x").change
    assert c.reduction_percent == pytest.approx((249.4229 - 163.5312) / 249.4229 * 100)
    with pytest.raises(FitError, match="matches 0 rows"):
        _quiet(T11, order=3, change=True, baseline=27.5)


def test_order_by_cross_validation():
    r = _quiet(T11, quantities=["drag_x"])
    f = r.quantity("drag_x").fit
    assert f.chosen_by == "leave-one-out cross-validation"
    assert set(f.cv_scores) == {1, 2, 3, 4, 5}
    assert f.order == min(f.cv_scores, key=f.cv_scores.get) == 4
    # a known cubic with noise: CV picks 3 or more and recovers the coefficients
    x = np.linspace(-2, 2, 25)
    y = 1 + 2 * x - 0.5 * x ** 2 + 0.3 * x ** 3
    fit = fit_polynomial(x, y + 1e-3 * np.sin(7 * x), "cv", max_order=4)
    assert fit.order == 3
    assert fit.coefficients == pytest.approx([1, 2, -0.5, 0.3], abs=5e-3)


def test_two_parameter_table_is_out_of_scope(tmp_path):
    p = tmp_path / "t12.csv"
    p.write_text("parm2 (mm),parm3 (mm),drag_x (N)\n100,100,176.2649\n100,150,180.1904\n"
                 "150,100,171.6083\n150,150,176.0831\n")
    with pytest.raises(FitError, match="2-D fit") as e:
        design_sweep(p, order=1)
    assert e.value.line == 1
    assert isinstance(pickle.loads(pickle.dumps(e.value)), AuvModelError)


def test_too_few_points_for_order():
    with pytest.raises(FitError, match="at least order \\+ 2"):
        design_sweep(T15, order=1)
    with pytest.raises(FitError, match="cross-validation"):
        design_sweep(T15)
