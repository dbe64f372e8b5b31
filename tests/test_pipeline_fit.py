"""Damping fits: seed 000 Table 8 goldens, NNLS behaviour, statistics, directions."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitError, FitWarning
from auvmodel.parsers.records import CfdConventions
from auvmodel.pipeline.damping.fit import fit_direction, fit_sweep
from auvmodel.pipeline.damping.sweep import DragSweep, sweep_from_file, sweep_from_table

from conftest import CISCREA

# seed 000 Table 8 (STAR-CCM+), printed digits, and the full-precision NNLS values
TABLE8 = {"surge": (0.2406, 25.75, 0.02294), "sway": (0.4512, 48.39, 0.0595),
          "heave": (None, 82.44, 0.1144)}
FULL = {"surge": (0.240621, 25.7540, 0.0229391), "sway": (0.451178, 48.3893, 0.0595037),
        "heave": (0.0, 82.4423, 0.114354)}


def _sweep(v, f, dof="surge", name="synthetic"):
    v, f = np.asarray(v, float), np.asarray(f, float)
    return DragSweep(dof, name, "cfd", v, f, np.zeros_like(v),
                     tuple(f"x.csv:{i + 2}" for i in range(len(v))))


def _table7_fits():
    table = registry.read(CISCREA / "tables" / "table7_starccm.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        return {dof: fit_sweep(sweep_from_table(table, dof, "starccm", CfdConventions()))
                for dof in ("surge", "sway", "heave")}


def _as_printed(printed: float):
    """Equal to ``printed`` to its last printed digit (half a unit of that digit)."""
    decimals = len(str(printed).split(".")[1])
    return pytest.approx(printed, abs=0.5 * 10.0 ** -decimals)


@pytest.mark.parametrize("dof", ["surge", "sway", "heave"])
def test_table7_reproduces_table8_to_printed_digits(dof):
    d = _table7_fits()[dof].directions[0]
    lin, quad, rmse = TABLE8[dof]
    assert d.quadratic.value == pytest.approx(quad, abs=5e-3)
    assert d.rmse == _as_printed(rmse)
    if lin is None:
        assert d.linear.state == "dropped" and d.linear.value == 0.0
        assert d.linear.ci95 is None and d.p == 1
    else:
        assert d.linear.value == pytest.approx(lin, abs=5e-5)


@pytest.mark.parametrize("dof", ["surge", "sway", "heave"])
def test_table7_full_precision(dof):
    d = _table7_fits()[dof].directions[0]
    lin, quad, rmse = FULL[dof]
    assert d.quadratic.value == pytest.approx(quad, rel=1e-4)
    assert d.rmse == pytest.approx(rmse, rel=1e-4)
    assert d.linear.value == pytest.approx(lin, rel=1e-4, abs=1e-12)
    assert d.n_observations == 6 and d.n_points == 5


@pytest.mark.parametrize("dof", ["surge", "sway", "heave"])
def test_monitor_histories_give_the_same_fit(dof):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        fit = fit_sweep(sweep_from_file(registry.read(CISCREA / "starccm" / f"{dof}.yaml")))
    assert len(fit.directions) == 1 and fit.directions[0].direction == +1
    lin, quad, rmse = FULL[dof]
    assert fit.quadratic == pytest.approx(quad, rel=1e-4)
    assert fit.directions[0].rmse == pytest.approx(rmse, rel=1e-4)


def test_heave_drop_is_reported():
    table = registry.read(CISCREA / "tables" / "table7_starccm.csv")
    with pytest.warns(FitWarning, match="linear term dropped"):
        fit = fit_sweep(sweep_from_table(table, "heave", "s", CfdConventions()))
    assert fit.directions[0].linear.unconstrained == pytest.approx(-0.4528, abs=1e-4)


def test_yaw_and_cfx_refits_show_the_papers_flaws():
    yaw = registry.read(CISCREA / "starccm" / "yaw_plot.csv")
    fit = fit_sweep(sweep_from_table(yaw, "yaw", "s", CfdConventions()))
    d = fit.directions[0]
    # seed 000 prints 0.1479 x^2 + 0.001328 x (RMSE 0.009881); Table 7 gives:
    assert d.quadratic.value == pytest.approx(0.147698, rel=1e-4)
    assert d.linear.value == pytest.approx(0.000979904, rel=1e-4)
    assert d.rmse == pytest.approx(0.00991322, rel=1e-4)
    cfx = registry.read(CISCREA / "tables" / "table7_cfx_semicolon.csv")
    with pytest.warns(FitWarning):
        surge = fit_sweep(sweep_from_table(cfx, "surge", "cfx", CfdConventions()))
    # Table 8 prints 28.6 v^2 + 0.0089 v; NNLS of Table 7 drops the linear term
    assert surge.quadratic == pytest.approx(28.7924, rel=1e-4)
    assert surge.directions[0].linear.state == "dropped"


def test_statistics_conventions():
    v = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    f = 2.0 * v + 30.0 * v * v + np.array([0.01, -0.02, 0.015, -0.01, 0.005])
    d = fit_direction(v, f, +1)
    sse = float(np.sum(d.residuals ** 2))
    assert d.rmse == pytest.approx(np.sqrt(sse / (6 - 2)))        # zero point counted
    assert d.rms == pytest.approx(np.sqrt(sse / 5))               # real points only
    # stderr from the real points, n - p = 3 degrees of freedom
    x = np.column_stack([v, v * v])
    cov = sse / 3 * np.linalg.inv(x.T @ x)
    assert d.linear.stderr == pytest.approx(np.sqrt(cov[0, 0]))
    from scipy import stats
    t = stats.t.ppf(0.975, 3)
    assert d.quadratic.ci95[1] - d.quadratic.value == pytest.approx(t * np.sqrt(cov[1, 1]))
    assert d.speed_range == (0.0, 0.5)
    # a sweep that already has a zero-speed run does not get a second one
    d0 = fit_direction(np.r_[0.0, v], np.r_[0.0, f], +1)
    assert d0.n_observations == 6 and d0.n_points == 6


def test_synthetic_sweeps_recovered_within_their_intervals():
    rng = np.random.default_rng(20261213)
    v = np.linspace(0.1, 1.0, 8)
    hits, trials = 0, 400
    for _ in range(trials):
        f = 3.0 * v + 40.0 * v * v + rng.normal(0.0, 0.3, v.size)
        d = fit_direction(v, f, +1)
        if d.linear.state != "fitted":
            continue
        lo_l, hi_l = d.linear.ci95
        lo_q, hi_q = d.quadratic.ci95
        hits += (lo_l <= 3.0 <= hi_l) and (lo_q <= 40.0 <= hi_q)
    # two 95 % intervals jointly: coverage between 0.9^2-ish and 1
    assert 0.85 * trials <= hits <= trials


def test_both_directions_give_a_fit_each_and_a_symmetric_nominal():
    # seed 001 Table 7 style: Z+ and Z- runs of one sweep
    v = np.array([-0.5, -0.3, -0.1, 0.1, 0.3, 0.5])
    f = np.where(v > 0, 1.0 * v + 20.0 * v * v, 2.0 * v - 24.0 * v * v)
    fit = fit_sweep(_sweep(v, f, "heave"))
    assert [d.direction for d in fit.directions] == [1, -1]
    pos, neg = fit.directions
    assert pos.quadratic.value == pytest.approx(20.0) and neg.quadratic.value == pytest.approx(24.0)
    assert fit.quadratic == pytest.approx(22.0) and fit.linear == pytest.approx(1.5)
    assert fit.half_difference == pytest.approx((0.5, 2.0))


@pytest.mark.parametrize("model,expect", [("linear", ("fitted", "excluded")),
                                          ("quadratic", ("excluded", "fitted"))])
def test_single_term_models(model, expect):
    v = np.array([0.1, 0.2, 0.3, 0.4])
    d = fit_direction(v, 5.0 * v * v + 0.1 * v, +1, model)
    assert (d.linear.state, d.quadratic.state) == expect
    assert d.p == 1


def test_auto_model_picks_the_lowest_rmse():
    v = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    pure_quadratic = 30.0 * v * v + np.array([1e-3, -1e-3, 2e-3, -2e-3, 1e-3])
    d = fit_direction(v, pure_quadratic, +1, "auto")
    assert d.model in ("quadratic", "both")
    both = fit_direction(v, pure_quadratic, +1, "both")
    quad = fit_direction(v, pure_quadratic, +1, "quadratic")
    assert d.rmse == pytest.approx(min(both.rmse, quad.rmse))
    linear_data = 4.0 * v
    assert fit_direction(v, linear_data, +1, "auto").model == "linear"


def test_one_speed_cannot_be_fitted():
    with pytest.raises(FitError, match="distinct speed"):
        fit_sweep(_sweep([0.3], [2.39]))


def test_conventions_flip_direction_not_coefficients():
    table = registry.read(CISCREA / "tables" / "table7_starccm.csv")
    plain = fit_sweep(sweep_from_table(table, "surge", "a", CfdConventions()))
    inflow = CfdConventions(velocity="inflow", force="on-body", axes="FRD",
                            stated=frozenset({"velocity", "force", "axes"}))
    sw = sweep_from_table(table, "surge", "b", inflow)
    assert np.all(sw.speeds < 0) and np.all(sw.forces < 0)      # the body moved aft
    fit = fit_sweep(sw)
    assert fit.directions[0].direction == -1
    assert fit.quadratic == pytest.approx(plain.quadratic)
    tunnel = CfdConventions(velocity="inflow", force="on-body", axes="BRU",
                            stated=frozenset({"velocity", "force", "axes"}))
    assert np.all(sweep_from_table(table, "surge", "c", tunnel).speeds > 0)


def test_wrong_sign_is_refused_with_the_fix():
    table = registry.read(CISCREA.parent / "bad" / "plain-wrong-sign.csv")
    with pytest.raises(FitError, match="wrong sign") as err:
        sweep_from_table(table, "surge", "s", CfdConventions())
    assert "--force on-body" in str(err.value)
    on_body = CfdConventions(force="on-body", stated=frozenset({"force"}))
    assert np.all(sweep_from_table(table, "surge", "s", on_body).forces > 0)
