"""The nonlinear compensator: seed 000 Tables 10–11 goldens, limits, bad input."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.pipeline.control.compensator import (Coeffs, CompensatorError, compensation_torque,
                                           design)

NOMINAL = Coeffs(0.021, 0.2496)       # D_L, D_N (Table 10)
MODEL = Coeffs(0.0013, 0.1479)        # D_LD, D_ND
PAPER = ["--dof", "yaw", "--range", "-4", "4", "--nominal-coeffs", "0.021", "0.2496",
         "--model-coeffs", "0.0013", "0.1479"]


def test_table11_golden():
    c = design("yaw", NOMINAL, MODEL, (-4, 4), d_la=1.8)
    assert c.delta_range == pytest.approx((0.0197, 0.4265))      # one-sided, not ±0.4265
    assert c.delta_bound == pytest.approx(0.4265)
    assert c.margin_percent == pytest.approx(23.7, abs=5e-2)
    assert (1.8 - c.delta_bound, 1.8 + c.delta_bound) == pytest.approx((1.3735, 2.2265))
    assert c.recentred_nominal == pytest.approx(2.0231, abs=5e-5)
    assert c.recentred_half_width == pytest.approx(0.2034, abs=5e-5)
    assert c.recentred_margin_percent == pytest.approx(10.1, abs=5e-2)
    assert c.absorbed_margin_percent == pytest.approx(96.0, abs=5e-2)
    assert c.limits is None


def test_limits_golden():
    c = design("yaw", NOMINAL, MODEL, (-4, 4), d_la=1.8, tau_max=6)
    lim = c.limits
    assert lim.compensation_max_d_la == pytest.approx(2.093, abs=5e-4)
    assert lim.reach_nominal_max_d_la == pytest.approx(1.5)
    assert lim.reach_worst_max_d_la == pytest.approx(1.07, abs=5e-3)
    assert lim.steady_thrust_at_max == pytest.approx(4.08, abs=5e-3)
    # Table 10's "select 1.2" meets every criterion; Table 11's 1.8 misses both reach ones
    assert len(lim.violations) == 2
    ok = design("yaw", NOMINAL, MODEL, (-4, 4), d_la=1.2, tau_max=6).limits
    assert len(ok.violations) == 1 and "worst" in ok.violations[0]
    assert design("yaw", NOMINAL, MODEL, (-4, 4), d_la=1.0, tau_max=6).limits.violations == ()


def test_compensation_torque_and_the_linearised_alternative():
    c = design("yaw", NOMINAL, MODEL, (-4, 4), d_la=1.8, x0=2.0)
    x = np.linspace(-4, 4, 9)
    np.testing.assert_allclose(compensation_torque(c, x), (1.8 - 0.0013 - 0.1479 * abs(x)) * x)
    assert c.linearised_nominal == pytest.approx(0.021 + 2 * 0.2496 * 2)
    secant = [0.021, 0.021 + 0.2496 * 4]
    gap = max(abs(s - c.linearised_nominal) for s in secant)
    assert c.linearised_margin_percent == pytest.approx(100 * gap / c.linearised_nominal)


def test_target_margin_and_interval_propagation():
    c = design("yaw", NOMINAL, MODEL, (-4, 4), target_margin=23.7)
    assert c.d_la == pytest.approx(0.4265 / 0.237)
    wide = Coeffs(0.021, 0.2496, (0.0, 0.05), (0.2, 0.3))
    w = design("yaw", wide, MODEL, (-4, 4), d_la=1.8)
    assert w.delta_range == pytest.approx((0.0197, 0.4265))
    assert w.delta_range_intervals == pytest.approx((-0.0013, (0.3 - 0.1479) * 4 + 0.05 - 0.0013))
    assert w.margin_percent > 23.7


@pytest.mark.parametrize("kwargs,match", [
    ({"speed_range": (4, -4), "d_la": 1.8}, "empty or reversed"),
    ({"speed_range": (1, 1), "d_la": 1.8}, "empty or reversed"),
    ({"speed_range": (-4, 4), "d_la": -1.0}, "must be positive"),
    ({"speed_range": (-4, 4), "d_la": 1.8, "target_margin": 20}, "exactly one"),
    ({"speed_range": (-4, 4)}, "exactly one"),
])
def test_bad_designs(kwargs, match):
    with pytest.raises(CompensatorError, match=match):
        design("yaw", NOMINAL, MODEL, **kwargs)


def test_cli_golden_and_refusal(tmp_path):
    res = CliRunner().invoke(cli, ["compensate", *PAPER, "--target-linear", "1.8", "-o", "-"])
    assert res.exit_code == 0, res.stderr
    block = yaml.safe_load(res.stdout)["compensator"]["yaw"]
    assert block["delta"]["range"] == pytest.approx([0.0197, 0.4265])
    assert block["margins"]["compensated"]["percent"] == pytest.approx(23.7, abs=5e-2)
    assert "23.7 %" in res.stderr and "10.1 %" in res.stderr
    out = tmp_path / "spec.yaml"
    refused = CliRunner().invoke(cli, ["compensate", *PAPER, "--target-linear", "1.8",
                                       "--limit", "6", "-o", str(out)])
    assert refused.exit_code == 1 and "cannot reach" in refused.stderr and not out.exists()
    kept = CliRunner().invoke(cli, ["compensate", *PAPER, "--target-linear", "1.8",
                                    "--limit", "6", "--warn-limits", "-o", str(out)])
    assert kept.exit_code == 0 and "warning:" in kept.stderr
    lim = yaml.safe_load(out.read_text())["compensator"]["yaw"]["limits"]
    assert lim["max_d_la"]["compensation_torque"] == pytest.approx(2.093, abs=5e-4)


def test_cli_with_a_spec_and_bad_input(tmp_path):
    from conftest import CISCREA
    spec = tmp_path / "s.yaml"
    CliRunner().invoke(cli, ["fit-damping", str(CISCREA / "starccm" / "yaw.yaml"),
                             str(CISCREA / "published" / "experiment_table9.yaml"),
                             "-o", str(spec), "-q"])
    before = spec.read_text()
    ok = CliRunner().invoke(cli, ["compensate", str(spec), "--dof", "yaw", "--range", "-4", "4",
                                  "--target-linear", "1.2", "--model", "starccm", "-o", "-"])
    assert ok.exit_code == 0 and spec.read_text() == before       # SPEC only read
    assert yaml.safe_load(ok.stdout)["compensator"]["yaw"]["source"]["model"] == "starccm"
    cases = [
        (["--dof", "pitch", "--model", "starccm"], "no damping nominal for pitch"),
        (["--dof", "yaw", "--model", "nope"], "no damping source named 'nope'"),
        (["--dof", "yaw"], "exactly one of --source"),
    ]
    for extra, match in cases:
        res = CliRunner().invoke(cli, ["compensate", str(spec), "--range", "-4", "4",
                                       "--target-linear", "1.2", *extra])
        assert res.exit_code == 1 and match in res.stderr, res.stderr
    both = CliRunner().invoke(cli, ["compensate", *PAPER, "--target-linear", "1",
                                    "--target-margin", "20"])
    assert both.exit_code == 1 and "exactly one" in both.stderr
    unmeetable = CliRunner().invoke(cli, ["compensate", *PAPER, "--target-linear", "0.5",
                                          "--limit", "3"])
    assert unmeetable.exit_code == 1 and "whatever D_LA is" in unmeetable.stderr
