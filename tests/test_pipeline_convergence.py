"""Converged values of monitor histories and the sweeps built from them."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from auvmodel.parsers import registry
from auvmodel.parsers.errors import ConvergenceError, FitError, FitWarning, UnitError
from auvmodel.pipeline.damping.convergence import (Criteria, periodic_value, residuals_status,
                                           steady_value, window_value)
from auvmodel.pipeline.damping.sweep import run_value, sweep_from_file

from conftest import BAD, CISCREA

TABLE7_STAR = {"surge": [0.273, 1.06, 2.39, 4.253, 6.539],
               "sway": [0.5077, 2.011, 4.4531, 8.0222, 12.2759],
               "heave": [0.8393, 3.298, 7.43, 12.974, 20.745]}


def test_flat_window_is_converged_with_half_range_uncertainty():
    rng = np.random.default_rng(1)
    y = np.r_[np.linspace(5, 2, 300), 2.0 + rng.uniform(-1e-3, 1e-3, 200)]
    r = steady_value(y)
    assert r.converged and r.first == len(y) - 100 and r.count == 100
    assert r.value == pytest.approx(np.mean(y[-100:]))
    assert r.uncertainty == pytest.approx(np.ptp(y[-100:]) / 2)


def test_drift_is_caught_even_when_the_range_passes():
    y = 10.0 * (1 - np.linspace(0, 0.004, 100))     # 0.4 % range, 0.4 % drift
    r = steady_value(y)
    assert r.status == "drifting" and "drift" in r.reason
    assert steady_value(y, Criteria(rel_drift=0.005)).converged


def test_not_flat_and_too_short():
    assert steady_value(np.r_[np.ones(50), 2 * np.ones(50)]).status == "not-flat"
    assert steady_value(np.ones(20)).status == "too-short"


def test_absolute_tolerance_below_the_reference_scale():
    rng = np.random.default_rng(2)
    side = rng.normal(0, 1e-4, 100)                 # a side force near zero
    assert steady_value(side).status == "not-flat"
    ok = steady_value(side, Criteria(scale=1.0, abs_tol=2e-3))
    assert ok.converged and ok.range_rel <= 2e-3


def test_periodic_history_is_averaged_over_whole_periods():
    t = np.linspace(0, 20, 4001)
    y = 1.5 + 0.2 * np.sin(2 * np.pi * t / 2.0)
    r = periodic_value(y, t, periods=3)
    assert r.method == "periods" and r.periods == 3
    assert r.value == pytest.approx(1.5, abs=2e-3)
    w = window_value(t, y, 10.0, 16.0)
    assert w.value == pytest.approx(1.5, abs=1e-3) and w.uncertainty == pytest.approx(0.2, rel=1e-3)


def test_residual_status():
    ok, _ = residuals_status(np.array([[1.0, 1.0], [1e-4, 5e-4]]), target=1e-3)
    high, why = residuals_status(np.array([[1.0, 1.0], [0.17, 1e-5]]), target=1e-3)
    assert ok and not high and "1 residual" in why


def test_corpus_transcript_is_flat_monitor_high_residual(corpus_cfd):
    hist = registry.read(corpus_cfd / "fluent_transcript_residuals_excerpt__adipatel28.trn")
    ok, why = residuals_status(hist.values, target=1e-3)
    assert not ok and "residual" in why          # continuity stalls near 0.17 / 4e-3


@pytest.mark.parametrize("dof", ["surge", "sway", "heave"])
def test_history_window_means_equal_table7(dof):
    sweep = sweep_from_file(registry.read(CISCREA / "starccm" / f"{dof}.yaml"))
    np.testing.assert_allclose(np.abs(sweep.forces), TABLE7_STAR[dof], rtol=1e-6)
    np.testing.assert_allclose(sweep.speeds, [0.1, 0.2, 0.3, 0.4, 0.5])
    assert all(r.status == "converged" and r.used for r in sweep.runs)
    assert np.all(sweep.uncertainties > 0) and np.all(sweep.uncertainties < 0.003 * np.abs(sweep.forces))


def test_cfx_and_fluent_histories():
    cfx = sweep_from_file(registry.read(CISCREA / "cfx" / "surge.yaml"))
    np.testing.assert_allclose(cfx.forces, [0.287, 1.146, 2.577, 4.579, 7.222], rtol=1e-6)
    fluent = sweep_from_file(registry.read(CISCREA / "fluent" / "heave.yaml"))
    np.testing.assert_allclose(fluent.forces, TABLE7_STAR["heave"], rtol=1e-6)


def test_unconverged_run_is_named_and_refused():
    table = registry.read(BAD / "starccm-unconverged.csv")
    col = table.column("Drag Monitor")
    with pytest.raises(ConvergenceError) as err:
        run_value(table, col, Criteria())
    assert err.value.line == 302 and "has not converged" in str(err.value)
    forced = run_value(table, col, Criteria(), force=True)
    assert forced.status in ("not-flat", "drifting")


def _sweep_with_bad_run(tmp_path, force=False):
    good = CISCREA / "starccm" / "surge"
    text = (f"auvmodel_sweep: 1\nsource: s\ndof: surge\ncolumn: Drag Monitor\nruns:\n"
            f"  - {{speed: 0.1, file: {good / 'run_0.1ms.csv'}}}\n"
            f"  - {{speed: 0.2, file: {good / 'run_0.2ms.csv'}}}\n"
            f"  - {{speed: 0.3, file: {BAD / 'starccm-unconverged.csv'}"
            f"{', force: true' if force else ''}}}\n"
            f"  - {{speed: 0.4, file: {good / 'run_0.4ms.csv'}}}\n")
    path = tmp_path / "sweep.yaml"
    path.write_text(text)
    return registry.read(path)


def test_unconverged_run_is_excluded_from_a_sweep(tmp_path):
    with pytest.warns(FitWarning, match="run excluded"):
        sweep = sweep_from_file(_sweep_with_bad_run(tmp_path))
    assert len(sweep.speeds) == 3
    excluded = [r for r in sweep.runs if not r.used]
    assert len(excluded) == 1 and excluded[0].status == "not-converged"
    forced = sweep_from_file(_sweep_with_bad_run(tmp_path, force=True))
    assert len(forced.speeds) == 4 and "forced" in forced.runs[2].note


def test_too_few_converged_runs_is_an_error(tmp_path):
    text = (f"auvmodel_sweep: 1\nsource: s\ndof: surge\ncolumn: Drag Monitor\nruns:\n"
            f"  - {{speed: 0.1, file: {CISCREA / 'starccm/surge/run_0.1ms.csv'}}}\n"
            f"  - {{speed: 0.3, file: {BAD / 'starccm-unconverged.csv'}}}\n")
    (tmp_path / "s.yaml").write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        with pytest.raises(FitError, match="excluded as not converged"):
            sweep_from_file(registry.read(tmp_path / "s.yaml"))


def test_fluent_runs_need_their_units(tmp_path):
    src = (CISCREA / "fluent" / "heave.yaml").read_text()
    no_units = src.replace("units: {fz: N, fx: N}", "").replace(
        "file: heave/", f"file: {CISCREA / 'fluent' / 'heave'}/")
    path = tmp_path / "heave-no-units.yaml"
    path.write_text(no_units)
    with pytest.raises(UnitError, match="has no unit"):
        sweep_from_file(registry.read(path))
    ok = sweep_from_file(registry.read(path), units={"fz": "N"})
    assert "given by the user" in " ".join(ok.assumptions)


def test_sweep_file_criteria_apply_unless_the_command_line_says_otherwise(tmp_path):
    from auvmodel.pipeline.damping.convergence import criteria_from_options
    assert criteria_from_options() is None
    c = criteria_from_options(flat_tol_percent=1.0)
    assert (c.window, c.rel_range, c.rel_drift) == (100, 0.01, 0.001)
    src = (CISCREA / "starccm" / "surge.yaml").read_text().replace(
        "file: surge/", f"file: {CISCREA / 'starccm' / 'surge'}/")
    strict = tmp_path / "strict.yaml"
    strict.write_text(src.replace("runs:", "convergence: {rel_range: 1.0e-5}\nruns:"))
    with pytest.raises(FitError):                       # every run fails the file's 1e-5
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sweep_from_file(registry.read(strict), criteria_from_options())
    loose = sweep_from_file(registry.read(strict), criteria_from_options(flat_tol_percent=0.5))
    assert len(loose.speeds) == 5
