"""Thrusters: the configuration matrix of a CISCREA-like layout against a hand computation,
rank and controlled DOFs, thrust curves, bounded allocation, attainable wrench, speed
envelope (pipeline/vehicle/thrusters.py, control/allocation.py, control/envelope.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auvmodel.parsers import registry
from auvmodel.parsers.errors import SpecError
from auvmodel.pipeline.control.allocation import (AllocationError, allocate,
                                                  attainable_polygon, attainable_wrench,
                                                  controllability, pseudo_inverse)
from auvmodel.pipeline.control.envelope import speed_envelope, steady_speed
from auvmodel.pipeline.stages.thrusters import actuators_block
from auvmodel.pipeline.vehicle.thrusters import ThrustCurve, thrusters_from_block

from conftest import CISCREA

LAYOUT = CISCREA / "thrusters" / "layout.yaml"
S = 1.0 / math.sqrt(2.0)
A = B = 0.15                           # horizontal corners [m]
YV = 0.16                              # vertical thrusters, port and starboard [m]
L = (A + B) * S                        # yaw lever of each horizontal thruster [m]
F_MAX, R_MAX = 10.0, 7.0711            # the bollard table's ends [N]


@pytest.fixture(scope="module")
def ciscrea():
    layout = registry.read(LAYOUT, format="thruster-layout")
    return thrusters_from_block(actuators_block(layout, 1023.0))


def hand_matrix() -> np.ndarray:
    """T by hand: columns [d; r × d] for H1 (a, b) → (1, −1)/√2, H2 (a, −b) → (1, 1)/√2,
    H3 (−a, b) → (1, 1)/√2, H4 (−a, −b) → (1, −1)/√2, V1 (0, −y) and V2 (0, y) → +z.
    Yaw of a horizontal one: x·d_y − y·d_x = ∓(a + b)/√2; roll of a vertical one: y·1."""
    return np.array([
        [S, S, S, S, 0, 0],
        [-S, S, S, -S, 0, 0],
        [0, 0, 0, 0, 1, 1],
        [0, 0, 0, 0, -YV, YV],
        [0, 0, 0, 0, 0, 0],
        [-L, L, -L, L, 0, 0]])


def test_configuration_matrix_equals_the_hand_computation(ciscrea):
    assert ciscrea.names == ("H1", "H2", "H3", "H4", "V1", "V2")
    np.testing.assert_allclose(ciscrea.matrix, hand_matrix(), rtol=0, atol=1e-15)


def test_rank_five_pitch_uncontrolled(ciscrea):
    c = controllability(ciscrea.matrix)
    assert c.rank == 5
    assert c.controlled == ("surge", "sway", "heave", "roll", "yaw")
    assert c.uncontrolled == ("pitch",)


def test_attainable_yaw_torque_equals_the_hand_computation(ciscrea):
    # X = Y = 0 forces f3 = −f2 and f4 = −f1, so N = 2L(f2 − f1); with every thrust in
    # [−R, F] both f2 and −f1 are at most min(F, R): N_max = 4·L·min(F, R)
    hand = 4 * L * min(F_MAX, R_MAX)
    aw = attainable_wrench(ciscrea.matrix, ciscrea.f_min, ciscrea.f_max)
    assert aw["yaw"].maximum == pytest.approx(hand, rel=1e-12)
    assert aw["yaw"].minimum == pytest.approx(-hand, rel=1e-12)
    assert hand == pytest.approx(6.0, abs=1e-4)           # Table 10's 6 N·m, by design
    # the others by the same reasoning: surge all four forward / all four in reverse
    assert aw["surge"].maximum == pytest.approx(4 * F_MAX * S, rel=1e-12)
    assert aw["surge"].minimum == pytest.approx(-4 * R_MAX * S, rel=1e-12)
    assert aw["sway"].maximum == pytest.approx(4 * R_MAX * S, rel=1e-12)
    assert aw["heave"].maximum == pytest.approx(2 * F_MAX, rel=1e-12)
    assert aw["heave"].minimum == pytest.approx(-2 * R_MAX, rel=1e-12)
    assert aw["roll"].maximum == pytest.approx(2 * YV * R_MAX, rel=1e-12)
    assert aw["pitch"].maximum == aw["pitch"].minimum == 0.0
    f = np.array(aw["yaw"].thrust_at_maximum)
    np.testing.assert_allclose(ciscrea.matrix @ f, [0, 0, 0, 0, 0, hand], atol=1e-9)


def test_bounded_allocation_inside_reproduces_the_wrench(ciscrea):
    T, lo, hi = ciscrea.matrix, ciscrea.f_min, ciscrea.f_max
    rng = np.random.default_rng(3)
    for _ in range(20):
        f = rng.uniform(lo, hi)
        tau = T @ f                                   # attainable by construction
        for priority in ("direction", "least-squares"):
            a = allocate(T, tau, lo, hi, priority)
            assert a.exact and np.max(np.abs(a.achieved - tau)) < 1e-9
            assert np.all(a.thrust >= lo - 1e-12) and np.all(a.thrust <= hi + 1e-12)
    # the minimum-norm answer is kept when it is inside the limits
    tau = np.array([3.0, -2.0, 4.0, 0.1, 0.0, 0.5])
    a = allocate(T, tau, lo, hi)
    assert a.method == "pseudo-inverse"
    np.testing.assert_allclose(a.thrust, pseudo_inverse(T, tau), rtol=0, atol=1e-15)
    # a τ that needs a saturated thruster but is still attainable: bvls, still exact
    tau = T @ np.array([10.0, 10.0, 10.0, 9.0, 0.0, 0.0])
    a = allocate(T, tau, lo, hi)
    assert a.method != "pseudo-inverse" and np.max(np.abs(a.residual)) < 1e-9


def test_bounded_allocation_outside_saturates_and_reports_the_residual(ciscrea):
    T, lo, hi = ciscrea.matrix, ciscrea.f_min, ciscrea.f_max
    n_max = 4 * L * R_MAX
    a = allocate(T, [0, 0, 0, 0, 0, 20.0], lo, hi)            # yaw beyond the 6 N·m
    # H1 and H3 at their reverse limit; H2 and H4 matched to them (|f| = R < F)
    assert not a.exact and list(a.saturated) == [True, False, True, False, False, False]
    np.testing.assert_allclose(a.achieved, [0, 0, 0, 0, 0, n_max], atol=1e-9)
    np.testing.assert_allclose(a.residual, [0, 0, 0, 0, 0, n_max - 20.0], atol=1e-9)
    ls = allocate(T, [0, 0, 0, 0, 0, 20.0], lo, hi, "least-squares")
    assert ls.norm <= a.norm + 1e-9          # the smallest residual, trading surge for yaw
    assert abs(ls.achieved[0]) > 1.0
    # pitch is outside the range of T: it stays in the residual, the rest is made
    b = allocate(T, [5.0, 0, 0, 0, 2.0, 0], lo, hi)
    np.testing.assert_allclose(b.achieved, [5.0, 0, 0, 0, 0, 0], atol=1e-9)
    assert b.residual[4] == pytest.approx(-2.0) and not b.exact


def test_attainable_polygon_surge_yaw(ciscrea):
    poly = attainable_polygon(ciscrea.matrix, ciscrea.f_min, ciscrea.f_max, ("surge", "yaw"))
    # by hand: the pure extremes on the axes, and the corners where all four horizontal
    # thrusters saturate (H2, H4 at +F, H1, H3 at −R): X = 2(F − R)/√2, N = 2L(F + R)
    corners = {(round(x, 6), round(y, 6)) for x, y in poly}
    assert (round(4 * F_MAX * S, 6), 0.0) in corners
    assert (round(-4 * R_MAX * S, 6), 0.0) in corners
    assert (round(2 * (F_MAX - R_MAX) * S, 6), round(2 * L * (F_MAX + R_MAX), 6)) in corners
    assert len(poly) == 4
    seg = attainable_polygon(ciscrea.matrix, ciscrea.f_min, ciscrea.f_max, ("pitch", "yaw"))
    assert np.allclose(seg[:, 0], 0.0)                     # pitch: a segment on the N axis
    with pytest.raises(AllocationError, match="two different DOFs"):
        attainable_polygon(ciscrea.matrix, ciscrea.f_min, ciscrea.f_max, ("yaw", "yaw"))


def test_speed_envelope_solves_the_steady_balance_with_its_interval(ciscrea):
    aw = attainable_wrench(ciscrea.matrix, ciscrea.f_min, ciscrea.f_max)
    lin, quad = np.zeros(6), np.zeros(6)
    lin[0], quad[0] = 5.379, 25.0                           # Table 9's surge nominal
    iv = {"surge": ((0.0089, 10.75), (21.4, 28.6))}         # its sources (CFX, pool)
    env = speed_envelope(aw, lin, quad, iv)["surge"]
    x = aw["surge"].maximum
    u = env.speed_max
    assert abs(5.379 * u + 25.0 * u * u - x) < 1e-9
    assert u == pytest.approx((-5.379 + math.sqrt(5.379 ** 2 + 4 * 25 * x)) / 50, rel=1e-12)
    lo_u, hi_u = env.speed_max_interval
    assert abs(10.75 * lo_u + 28.6 * lo_u ** 2 - x) < 1e-9     # slowest: both coefficients high
    assert abs(0.0089 * hi_u + 21.4 * hi_u ** 2 - x) < 1e-9    # fastest: both low
    assert lo_u < u < hi_u
    r = env.speed_min
    xr = aw["surge"].minimum
    assert r < 0 and abs(5.379 * r + 25.0 * r * abs(r) - xr) < 1e-9
    no_damping = speed_envelope(aw, np.zeros(6), np.zeros(6))
    assert no_damping["roll"].speed_max is None and "no damping" in no_damping["roll"].note
    assert no_damping["pitch"].speed_max is None and "no thruster" in no_damping["pitch"].note


def test_steady_speed_forms():
    assert steady_speed(2.0, 0.0, 4.0) == 2.0
    assert steady_speed(0.0, 4.0, -16.0) == -2.0
    assert steady_speed(1e-12, 25.0, 1e-6) == pytest.approx(2e-4, rel=1e-6)
    assert steady_speed(0.0, 0.0, 1.0) == math.inf and steady_speed(3.0, 1.0, 0.0) == 0.0


def test_table_curve_pchip_dead_band_inverse_and_no_extrapolation():
    c = ThrustCurve.table(([30, 60, 120], [0.3, 2.0, 9.0]), ([30, 120], [0.2, 6.0]), 20)
    assert c.thrust(0) == 0 and c.thrust(15) == 0 and c.thrust(-20) == 0
    assert c.thrust(60) == 2.0 and c.thrust(-120) == -6.0
    assert 0 < c.thrust(25) < 0.3 and 2.0 < c.thrust(90) < 9.0        # monotone between
    for f in (0.05, 0.3, 1.0, 5.0, 8.99, -0.1, -5.9):
        assert c.thrust(c.command(f)) == pytest.approx(f, abs=1e-10)
    assert c.command(20.0) == 120 and c.command(-20.0) == -120           # beyond: the end
    assert c.command_range == (-120.0, 120.0)
    with pytest.raises(SpecError, match="never extrapolated"):
        c.thrust(121)
    with pytest.raises(SpecError, match="says nothing below it"):
        ThrustCurve.table(([30, 60], [0.3, 2.0]))
    with pytest.raises(SpecError, match="inside the dead band"):
        ThrustCurve.table(([10, 60], [0.3, 2.0]), None, 20)
    with pytest.raises(SpecError, match="must not decrease"):
        ThrustCurve.table(([0, 30, 60], [0.0, 2.0, 1.0]))
    q = ThrustCurve.quadratic(2e-3, 1e-3)
    assert q.thrust(100) == pytest.approx(20.0) and q.thrust(-100) == pytest.approx(-10.0)
    assert q.command(-10.0) == pytest.approx(-100.0)
    g = ThrustCurve.gz(0.004, 0.1, 1000.0)            # C·ρ·D⁴ = 4e-4
    assert g.thrust(-50) == pytest.approx(-4e-4 * 2500)


def test_thruster_limits_and_saturation(ciscrea):
    h1 = ciscrea.thrusters[0]
    assert h1.command_limits == (-120.0, 120.0)
    assert h1.thrust_limits == (-7.0711, 10.0)
    assert h1.thrust_at(500) == 10.0 and h1.command_for(50.0) == 120.0
    assert h1.command_unit == "signal" and h1.time_constant is None
