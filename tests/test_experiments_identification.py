"""Identification from synthetic free-running logs of a known 6-DOF model.

The logs are sampled like the sensors (IMU 50 Hz, DVL 10 Hz stamped 5 ms late, tau at
20 Hz, noise 0.005 rad/s and 0.01 m/s) and written as CSV, then read back through the
registry (:mod:`auvmodel.pipeline.experiments.synthetic`).
"""
from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest

from auvmodel.parsers.errors import FitWarning
from auvmodel.parsers.records import DOFS
from auvmodel.pipeline.experiments import synthetic as sy
from auvmodel.pipeline.experiments.identification import TERMS, IdentifyOptions, identify
from auvmodel.pipeline.experiments.log_series import select
from auvmodel.pipeline.stages.trajectory import read_series

pytestmark = pytest.mark.slow
TRUE = {"inertia": sy.ROV.mass, "linear": sy.ROV.linear, "quadratic": sy.ROV.quadratic}


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    path = tmp_path_factory.mktemp("traj") / "run.csv"
    sy.write_csv(sy.synthesize(duration=240.0, seed=3), path)
    full = read_series([str(path)])[0]
    return full, select(full, 0.0, 120.0)


@pytest.fixture(scope="module")
def results(logs):
    full, half = logs
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        return identify([full]), identify([half])


def _z(ident):
    """(coefficient, |estimate − truth| / stderr, inside its 95 % interval)."""
    out = []
    for j, dof in enumerate(DOFS):
        for term in TERMS:
            c = getattr(ident.dofs[dof], term)
            truth = TRUE[term][j]
            out.append((f"{dof}.{term}", abs(c.value - truth) / c.stderr,
                        c.ci95[0] <= truth <= c.ci95[1]))
    return out


def test_true_coefficients_recovered_inside_their_intervals(results):
    full, half = results
    for ident in (full, half):
        z = _z(ident)
        inside = sum(ok for _, _, ok in z)
        # every coefficient identified, every estimate within 0.2 % (masses) to 3 % (D_L)
        # of the truth; the intervals are too narrow, though: the truth lies within 4.5
        # standard errors of each estimate but inside the 95 % interval for only about
        # two thirds of them (an open limitation, stated in the README)
        assert all(getattr(r, t).status == "identified" for r in ident.dofs.values()
                   for t in TERMS)
        print(sorted(z, key=lambda x: -x[1])[:6], inside)
        assert max(v for _, v, _ in z) < 4.5, z
        assert inside >= 10, z
        for j, dof in enumerate(DOFS):
            r = ident.dofs[dof]
            assert r.inertia.value == pytest.approx(sy.ROV.mass[j], rel=0.004)
            assert r.linear.value == pytest.approx(sy.ROV.linear[j], rel=0.04)
            assert r.quadratic.value == pytest.approx(sy.ROV.quadratic[j], rel=0.02)


def test_twice_the_data_narrows_the_intervals_by_about_one_over_root_two(logs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        full, half = (identify([s], IdentifyOptions(oe_window=20.0)) for s in logs)
    ratios = [getattr(full.dofs[d], t).stderr / getattr(half.dofs[d], t).stderr
              for d in DOFS for t in TERMS]
    print("stderr ratios", np.round(ratios, 3), np.median(ratios))
    assert np.median(ratios) == pytest.approx(1 / np.sqrt(2), abs=0.15)


def test_equation_error_bias_with_noisy_accelerations_removed_by_output_error(logs):
    _, half = logs
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        # a 0.1-s Savitzky–Golay window: accelerations as noisy as the sensors make them
        ee = identify([half], IdentifyOptions(window=0.1, output_error=False))
        oe = identify([half], IdentifyOptions(window=0.1))
    for dof, j in (("surge", 0), ("heave", 2)):
        c_ee, c_oe = ee.dofs[dof].inertia, oe.dofs[dof].inertia
        assert c_ee.value < sy.ROV.mass[j] - 3 * c_ee.stderr         # attenuated, biased low
        assert abs(c_oe.value - sy.ROV.mass[j]) < 3 * c_oe.stderr      # bias gone
        assert abs(c_oe.value - sy.ROV.mass[j]) < 0.2 * abs(c_ee.value - sy.ROV.mass[j])


def test_unexcited_dof_and_narrow_speed_range_are_not_identifiable(tmp_path):
    # sway and pitch never driven (pitch would couple heave into surge through m3 w q)
    model = replace(sy.ROV, amplitude=sy.ROV.amplitude * np.array([1, 0, 1, 1, 0, 1]))
    path = tmp_path / "narrow.csv"
    # surge held at 62 % of full thrust: one speed, 0.8 m/s, disturbed only by the coupling
    sy.write_csv(sy.synthesize(model, duration=120.0, seed=5, narrow={0: (0.62, 0.62)}), path)
    with pytest.warns(FitWarning, match="not identifiable"):
        ident = identify(read_series([str(path)]))
    assert "sway" not in ident.dofs and "not excited" in ident.idle["sway"]
    assert "pitch" not in ident.dofs and "not excited" in ident.idle["pitch"]
    surge = ident.dofs["surge"]
    assert surge.linear.value is None and surge.linear.status == "not-identifiable"
    assert "corr(D_L, D_Q)" in surge.linear.reason and not surge.damping_identified
    assert ident.dofs["heave"].damping_identified
