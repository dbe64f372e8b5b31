"""Merging sources: seed 000 Table 9 surge nominal, margins, weights, density scaling."""
from __future__ import annotations

import pytest

from auvmodel.parsers.errors import ConventionError
from auvmodel.pipeline.damping.merge import SourceSummary, merge_sources

EXPERIMENT = SourceSummary("pool", 10.75, 21.4, speed_range=(0.0, 0.5))
CFX = SourceSummary("cfx", 0.0089, 28.6, speed_range=(0.0, 0.5))


def test_table9_surge_nominal():
    m = merge_sources([EXPERIMENT, CFX])
    assert m.nominal[0] == pytest.approx(5.379, abs=5e-4)
    assert m.nominal[1] == pytest.approx(25.0, abs=5e-2)
    assert m.nominal == pytest.approx((5.37945, 25.0))
    # two sources of equal weight: the margin is the half-width
    assert m.intervals == ((0.0089, 10.75), (21.4, 28.6))
    assert m.percent[0] == pytest.approx(100 * (10.75 - 5.37945) / 5.37945)
    assert m.percent[1] == pytest.approx(14.4, abs=5e-2)
    assert m.speed_range == (0.0, 0.5)


def test_force_spread_over_the_speed_range():
    m = merge_sources([EXPERIMENT, CFX])
    lo, nom, hi = m.force_band_at_max
    assert nom == pytest.approx(5.37945 * 0.5 + 25.0 * 0.25)
    assert lo == pytest.approx(0.0089 * 0.5 + 28.6 * 0.25)
    assert hi == pytest.approx(10.75 * 0.5 + 21.4 * 0.25)
    # largest relative half-spread is at the lowest speed, where the linear terms dominate
    assert m.force_spread_percent > 14.4


def test_weights_shift_the_nominal_but_not_the_span():
    heavy = SourceSummary("pool", 10.75, 21.4, weight=3.0)
    m = merge_sources([heavy, CFX])
    assert m.nominal[1] == pytest.approx((3 * 21.4 + 28.6) / 4)
    assert m.intervals[1] == (21.4, 28.6)


def test_direction_difference_widens_the_margin():
    directional = SourceSummary("yaw-exp", 0.07, 0.34, half_difference=(0.038, 0.0088))
    m = merge_sources([directional])
    assert m.nominal == pytest.approx((0.07, 0.34))
    assert m.intervals[1] == pytest.approx((0.34 - 0.0088, 0.34 + 0.0088))
    assert m.percent[1] == pytest.approx(100 * 0.0088 / 0.34)


def test_density_scaling_and_its_record():
    pool = SourceSummary("pool", 10.0, 20.0, rho=998.0)
    cfd = SourceSummary("cfd", 1.0, 30.0, rho=1023.0)
    m = merge_sources([pool, cfd], rho=1023.0)
    assert m.sources[0].quadratic == pytest.approx(20.0 * 1023.0 / 998.0)
    assert m.nominal[1] == pytest.approx((20.0 * 1023 / 998 + 30.0) / 2)
    assert len(m.scaling) == 1 and "pool" in m.scaling[0]
    with pytest.raises(ConventionError, match="different densities"):
        merge_sources([pool, cfd])


def test_a_zero_nominal_has_no_relative_margin():
    m = merge_sources([SourceSummary("a", 0.0, 1.0), SourceSummary("b", 0.0, 2.0)])
    assert m.percent[0] == 0.0
    assert m.percent[1] == pytest.approx(100 * 0.5 / 1.5)
