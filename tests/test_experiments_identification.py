"""Identification from synthetic free-running logs of a known 6-DOF model.

The logs are sampled like the sensors (IMU 50 Hz, DVL 10 Hz stamped 5 ms late, tau at
20 Hz, noise 0.005 rad/s and 0.01 m/s) and written as CSV, then read back through the
registry (:mod:`auvmodel.pipeline.experiments.synthetic`).  One synthesis per module: three
independent 60-s runs, each identified alone, and the first two identified together (twice
the data).  A Savitzky–Golay window of 0.1 s makes the accelerations as noisy as the sensors
make them, so the equation-error step is visibly biased.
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
from auvmodel.pipeline.experiments.segments import steady_segments
from auvmodel.pipeline.stages.trajectory import read_series

pytestmark = pytest.mark.slow
TRUE = {"inertia": sy.ROV.mass, "linear": sy.ROV.linear, "quadratic": sy.ROV.quadratic}
NOISY = IdentifyOptions(window=0.1)
SEEDS = (101, 102, 103)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("traj")
    out = []
    for seed in SEEDS:
        path = folder / f"run{seed}.csv"
        sy.write_csv(sy.synthesize(duration=60.0, seed=seed), path)
        out.append(read_series([str(path)])[0])
    return out


@pytest.fixture(scope="module")
def fits(runs):
    """Each run alone, and the first two together."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        return [identify([s], NOISY) for s in runs], identify(runs[:2], NOISY)


def _z(ident):
    """Per coefficient (DOF, term): (estimate − truth) / stderr."""
    return np.array([(getattr(ident.dofs[d], t).value - TRUE[t][j])
                     / getattr(ident.dofs[d], t).stderr
                     for j, d in enumerate(DOFS) for t in TERMS])


def test_true_coefficients_inside_their_95_percent_intervals_over_independent_runs(fits):
    singles, pair = fits
    every = singles + [pair]
    assert all(getattr(r, t).status == "identified" for i in every for r in i.dofs.values()
               for t in TERMS)
    z = np.array([_z(i) for i in every])                   # (4 fits, 18 coefficients)
    inside = np.abs(z) <= 1.959964
    print("coverage", inside.mean(), "per coefficient", inside.mean(axis=0))
    # 72 coefficient intervals: ≥ 90 % hold the truth (95 % expected)
    assert inside.mean() >= 0.90, z.round(2)
    # no coefficient systematically outside: each one inside in at least 3 of the 4 fits,
    # and its mean z over the three independent runs (sd 1/√3 if honest) below 1.7
    assert inside.sum(axis=0).min() >= 3, z.round(2)
    assert np.abs(z[:3].mean(axis=0)).max() < 1.7, z[:3].mean(axis=0).round(2)
    # the intervals are not inflated either: the spread of z is about 1
    assert 0.5 < np.std(z[:3]) < 1.3


def test_twice_the_data_narrows_the_intervals_by_about_one_over_root_two(fits):
    singles, pair = fits
    ratios = [getattr(pair.dofs[d], t).stderr
              / np.sqrt(0.5 * (getattr(singles[0].dofs[d], t).stderr ** 2
                               + getattr(singles[1].dofs[d], t).stderr ** 2))
              for d in DOFS for t in TERMS]
    print("stderr ratios", np.round(ratios, 3), np.median(ratios))
    assert 0.6 <= np.median(ratios) <= 0.85
    # each one narrower (by how much varies with the speed range the second run adds)
    assert np.all((np.array(ratios) > 0.35) & (np.array(ratios) < 0.95))


def test_sensor_clock_offsets_are_estimated(fits):
    singles, pair = fits
    for ident in singles + [pair]:
        dvl, imu = ident.offsets
        assert dvl.channels == ("u", "v", "w") and imu.channels == ("p", "q", "r")
        # the DVL is stamped 5 ms late, the IMU on time
        assert abs(dvl.value - 0.005) < 4 * dvl.stderr and dvl.stderr < 0.002
        assert abs(imu.value) < 4 * imu.stderr and imu.stderr < 0.001


def test_restoring_terms_estimated_or_stated_as_held(fits):
    pair = fits[1]
    wb = pair.restoring["heave.net_weight"]                # the truth is neutral: W − B = 0
    assert wb.ci95[0] <= 0.0 <= wb.ci95[1] and wb.stderr < 0.05
    # the synthetic log has no attitude: the stiffnesses are stated, not silently dropped
    assert any(h.startswith("W GM_T") and "no phi" in h for h in pair.held)
    assert any(h.startswith("W GM_L") and "no theta" in h for h in pair.held)


def test_equation_error_bias_with_noisy_accelerations_removed_by_output_error(fits):
    ident = fits[0][0]
    k = {n: i for i, n in enumerate(ident.names)}
    se_ee = np.sqrt(np.diag(ident.ee_covariance))
    for dof, j in (("surge", 0), ("heave", 2), ("yaw", 5)):
        i = k[f"{dof}.inertia"]
        ee, oe = ident.equation_error[i], ident.dofs[dof].inertia
        # errors in variables: a noisy ν̇ regressor attenuates m by several percent
        assert ee < sy.ROV.mass[j] * 0.97 and ee < sy.ROV.mass[j] - 5 * se_ee[i], (dof, ee)
        assert oe.ci95[0] <= sy.ROV.mass[j] <= oe.ci95[1]                # bias gone
        assert not oe.ci95[0] <= ee <= oe.ci95[1]
        assert abs(oe.value - sy.ROV.mass[j]) < 0.05 * abs(ee - sy.ROV.mass[j])


def test_unexcited_dof_and_narrow_speed_range_are_not_identifiable(tmp_path):
    # sway and pitch never driven (pitch would couple heave into surge through m3 w q)
    model = replace(sy.ROV, amplitude=sy.ROV.amplitude * np.array([1, 0, 1, 1, 0, 1]))
    path = tmp_path / "narrow.csv"
    # surge held at 62 % of full thrust: one speed, 0.8 m/s, disturbed only by the coupling
    sy.write_csv(sy.synthesize(model, duration=60.0, seed=5, narrow={0: (0.62, 0.62)}), path)
    with pytest.warns(FitWarning, match="not identifiable"):
        ident = identify(read_series([str(path)]), IdentifyOptions(output_error=False))
    assert "sway" not in ident.dofs and "not excited" in ident.idle["sway"]
    assert "pitch" not in ident.dofs and "not excited" in ident.idle["pitch"]
    surge = ident.dofs["surge"]
    assert surge.linear.value is None and surge.linear.status == "not-identifiable"
    assert "corr(D_L, D_Q)" in surge.linear.reason and not surge.damping_identified
    assert ident.dofs["heave"].damping_identified


def test_steady_thrust_segments_leave_out_a_joystick_stretch(tmp_path):
    path = tmp_path / "manual.csv"
    sy.write_csv(sy.synthesize(duration=60.0, seed=9, manual=(20.0, 32.0)), path)
    s = read_series([str(path)])[0]
    segs = [(float(s.t[a]), float(s.t[b - 1])) for a, b in steady_segments(s)]
    assert len(segs) == 2, segs
    # the log's grid starts 5 ms after the commands (the DVL's offset): times within 1 s
    assert segs[0][0] == pytest.approx(0.0, abs=0.1)
    assert segs[0][1] == pytest.approx(20.0, abs=1.0)
    assert segs[1][0] == pytest.approx(32.0, abs=1.0)
    assert segs[1][1] == pytest.approx(s.t[-1], abs=0.1)
    auto = read_series([str(path)], segments="auto")[0]
    assert auto.segments == tuple(steady_segments(s))


def test_roll_and_pitch_stiffness_identified_where_the_attitude_moves(tmp_path):
    # a bottom-heavy vehicle: W GM_T = 3 N m, W GM_L = 4 N m; phi and theta logged at 50 Hz
    path = tmp_path / "restoring.csv"
    sy.write_csv(sy.synthesize(duration=60.0, seed=21, stiffness=(3.0, 4.0)), path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        ident = identify(read_series([str(path)]))
    assert ident.held == ()                                  # every restoring term fitted
    for name, truth in (("roll.stiffness", 3.0), ("pitch.stiffness", 4.0),
                        ("heave.net_weight", 0.0)):
        c = ident.restoring[name]
        assert c.ci95[0] <= truth <= c.ci95[1], (name, c)
    assert ident.restoring["roll.stiffness"].stderr < 0.01
    # the inertias: within 0.3 % — not always inside their intervals here: at 20–26° RMS
    # of roll and pitch the restoring force taken as a line between the 50-Hz attitude
    # samples leaves a bias of about two standard errors in the pitch inertia (a limitation)
    for j, dof in enumerate(DOFS):
        r = ident.dofs[dof]
        assert r.damping_identified and r.inertia.value == pytest.approx(sy.ROV.mass[j],
                                                                         rel=0.003)


def test_a_negative_estimate_is_not_identified_and_says_why():
    """The equation-error step is unbounded: on damaged data it gave a linear damping of
    -2.9e-47, refused only when the spec was written (naming a spec key, not the log)."""
    from auvmodel.pipeline.experiments.identification import _dof_results
    speed = np.zeros((200, 6))
    speed[:, 0] = np.linspace(0.05, 1.0, 200)
    theta, cov = np.array([30.0, -2.9, 25.0]), np.diag([1e-4, 1e-4, 1e-4])
    with pytest.warns(FitWarning, match=r"surge linear: not identifiable .*-2\.9 .* negative"):
        r = _dof_results(theta, cov, [0, 6, 12], [0], speed, np.ones(6), np.ones(6),
                         IdentifyOptions())["surge"]
    assert r.linear.status == "not-identifiable" and r.linear.value is None
    assert (r.inertia.status, r.quadratic.status) == ("identified", "identified")
    assert not r.damping_identified             # so no damping source is written from it
