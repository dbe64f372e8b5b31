"""The free-running log reader: channels at their own rates, units, path:line errors."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitWarning, ParseError, UnitError
from auvmodel.parsers.trajectory_log import read_trajectory_log
from auvmodel.pipeline.experiments.log_series import resample, smooth

GOOD = ("t (s),u (m/s),r (deg/s),X (N),N (N m)\n"
        "# a comment\n"
        "10.0,0.1,,5,0\n"
        "10.1,,1.5,5,0\n"
        "10.2,0.2,3.0,,\n")


def test_channels_keep_their_own_samples_lines_and_si_units(tmp_path):
    p = tmp_path / "run.csv"
    p.write_text(GOOD)
    log = registry.read(p, families=("trajectory-log",))
    assert list(log.channels["u"].times) == [10.0, 10.2]
    assert list(log.channels["u"].lines) == [3, 5]
    assert log.channels["r"].values == pytest.approx(np.radians([1.5, 3.0]))
    assert log.channels["X"].times.size == 2 and log.units["r"] == "deg/s"


def test_tab_separated_log_reads_the_same(tmp_path):
    p = tmp_path / "run.tsv"
    p.write_text(GOOD.replace(",", "\t"))
    assert read_trajectory_log(p).isclose(registry.read(_write(tmp_path, GOOD)))


def _write(tmp_path, text, name="x.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("text, err, line", [
    ("t (s),u (N),X (N)\n0,1,1\n", UnitError, 1),                  # wrong dimension
    ("t (s),u,X (N)\n0,1,1\n", UnitError, 1),                       # no unit
    ("t (s),u (m/s),X (N),zz (m)\n0,1,1,1\n", ParseError, 1),       # unknown column
    ("t (s),u (m/s),X (N)\n0,1,1\n1,2\n", ParseError, 3),           # field count
    ("t (s),u (m/s),X (N)\n0,1,1\n1,x,1\n", ParseError, 3),         # not a number
    ("t (s),u (m/s),X (N)\n0,1,1\n2,1,1\n\n1,1,1\n", ParseError, 5),   # time backwards
])
def test_bad_logs_name_their_line(tmp_path, text, err, line):
    with pytest.raises(err) as e:
        read_trajectory_log(_write(tmp_path, text))
    assert e.value.line == line and f"x.csv:{line}:" in str(e.value)


def test_resampling_rules_gap_split_and_zero_order_hold(tmp_path):
    t = np.arange(0, 20, 0.1)
    keep = (t < 8) | (t > 12)                    # a 4-s DVL drop-out
    rows = ["t (s),u (m/s),X (N)"]
    rows += [f"{a:.1f},{0.01 * a if k else ''},{1.0 if a >= 5 else 0.0}"
             for a, k in zip(t, keep)]
    p = _write(tmp_path, "\n".join(rows) + "\n")
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        s = resample(read_trajectory_log(p))
    assert any(issubclass(x.category, FitWarning) and "gap" in str(x.message) for x in w)
    assert len(s.segments) == 2 and s.dt == pytest.approx(0.1)
    assert s.tau[np.searchsorted(s.t, 4.95), 0] == 0.0 and s.tau[52, 0] == 1.0
    nu_s, nu_d = smooth(s)
    ok = np.isfinite(nu_d[:, 0])
    assert nu_d[ok, 0] == pytest.approx(0.01, abs=1e-9)     # SG derivative of a ramp
