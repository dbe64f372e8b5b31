"""Spec drift: coefficients compared with a tolerance, provenance ignored."""
from __future__ import annotations

import copy
import math

import pytest

from auvmodel.parsers.errors import SpecError
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.core.diff import IGNORED_KEYS, diff_specs


def _spec() -> dict:
    spec = specs.new_spec("ciscrea", rho=1025.0, g=9.81)
    spec["damping"]["surge"] = {
        "nominal": {"linear": 5.379, "quadratic": 25.0},
        "margin": {"linear": {"interval": [0.01, 10.75], "percent": 99.8, "ci95": None},
                   "quadratic": {"interval": [21.4, 28.6], "percent": 14.4, "ci95": None}},
        "sources": {"pool": {
            "owner": "fit-damping",
            "symmetric": {"linear": 5.379, "quadratic": 25.0, "residual": [0.1, 0.2, math.nan]},
            "inputs": [{"path": "/home/a/pool.csv", "sha256": "ab" * 32}],
            "at": "2024-01-01T00:00:00Z",
            "command": "auvmodel fit-damping pool.csv"}},
    }
    spec["provenance"] = {"assumptions": ["rho assumed"], "commands": ["auvmodel fit ..."]}
    spec["tool"] = {"name": "auvmodel", "version": "0.1.0"}
    return spec


def test_identical_specs_agree_and_nan_equals_nan():
    a = _spec()
    d = diff_specs(a, copy.deepcopy(a))
    assert not d.drift and d.differences == ()
    assert "specs agree" in d.as_block()


def test_changed_coefficient_beyond_tolerance_is_drift():
    a, b = _spec(), _spec()
    b["damping"]["surge"]["nominal"]["quadratic"] = 25.0 * (1 + 1e-6)
    d = diff_specs(a, b, rtol=1e-9)
    assert d.drift
    (diff,) = d.differences
    assert diff.path == "damping.surge.nominal.quadratic"
    assert diff.a == 25.0 and diff.b == b["damping"]["surge"]["nominal"]["quadratic"]
    assert diff.beyond_tolerance and diff.kind == "number"
    block = d.as_block()
    assert "drift" in block and "damping.surge.nominal.quadratic" in block


def test_changed_coefficient_within_tolerance_passes_but_is_reported():
    a, b = _spec(), _spec()
    b["damping"]["surge"]["nominal"]["quadratic"] = 25.0 * (1 + 1e-12)
    d = diff_specs(a, b, rtol=1e-9)
    assert not d.drift
    assert [x.path for x in d.differences] == ["damping.surge.nominal.quadratic"]
    assert not d.differences[0].beyond_tolerance
    # an absolute tolerance covers a change near zero
    a["damping"]["surge"]["margin"]["linear"]["interval"][0] = 0.0
    b["damping"]["surge"]["margin"]["linear"]["interval"][0] = 1e-15
    assert diff_specs(a, b, rtol=1e-9).drift
    assert not diff_specs(a, b, rtol=1e-9, atol=1e-12).drift


def test_provenance_changes_are_ignored():
    a, b = _spec(), _spec()
    b["provenance"] = {"assumptions": [], "commands": ["something else"]}
    b["tool"]["version"] = "9.9.9"
    src = b["damping"]["surge"]["sources"]["pool"]
    src["inputs"] = [{"path": "C:/other/pool.csv", "sha256": "cd" * 32}, {"path": "x"}]
    src["at"] = "2031-05-05T12:00:00Z"
    src["command"] = "auvmodel fit-damping /elsewhere/pool.csv"
    del a["damping"]["surge"]["sources"]["pool"]["at"]        # present in one only: ignored
    d = diff_specs(a, b)
    assert not d.drift and d.differences == ()
    assert {"provenance", "tool", "inputs", "at", "path", "file", "sha256",
            "command"} <= IGNORED_KEYS


def test_lists_compared_elementwise_with_nan():
    a, b = _spec(), _spec()
    b["damping"]["surge"]["margin"]["quadratic"]["interval"][1] = 30.0
    b["damping"]["surge"]["sources"]["pool"]["symmetric"]["residual"][2] = 0.3
    d = diff_specs(a, b)
    assert d.drift
    paths = {x.path: x for x in d.differences}
    assert set(paths) == {"damping.surge.margin.quadratic.interval[1]",
                          "damping.surge.sources.pool.symmetric.residual[2]"}
    nan_diff = paths["damping.surge.sources.pool.symmetric.residual[2]"]
    assert math.isnan(nan_diff.a) and nan_diff.b == 0.3 and nan_diff.beyond_tolerance


def test_structural_differences_are_drift():
    a, b = _spec(), _spec()
    b["damping"]["heave"] = {"nominal": {"linear": 1.0, "quadratic": 2.0}}
    del b["damping"]["surge"]["margin"]["linear"]["ci95"]
    b["damping"]["surge"]["margin"]["quadratic"]["interval"].append(1.0)
    b["damping"]["surge"]["nominal"]["linear"] = "5.379"
    b["vehicle"] = "other"
    d = diff_specs(a, b, rtol=1.0)      # no tolerance excuses a structural difference
    assert d.drift and all(x.beyond_tolerance for x in d.differences)
    kinds = {x.path: x.kind for x in d.differences}
    assert kinds == {"damping.heave": "only-in-b",
                     "damping.surge.margin.linear.ci95": "only-in-a",
                     "damping.surge.margin.quadratic.interval": "length",
                     "damping.surge.nominal.linear": "type",
                     "vehicle": "value"}
    assert "only in b" in d.as_block() and "only in a" in d.as_block()


def test_round_trip_through_yaml_has_no_drift():
    a = _spec()
    a["damping"]["surge"]["sources"]["pool"]["symmetric"]["residual"][2] = 0.3
    b = specs.loads(specs.dump(a))
    assert not diff_specs(a, b).drift
    assert diff_specs(a, b).as_dict()["drift"] is False
    # the NaN _spec holds is refused both ways: by dump, and by load naming its line
    nan = _spec()
    with pytest.raises(SpecError, match=r"with nan at damping.surge.sources.pool.symmetric"):
        specs.dump(nan)
    with pytest.raises(SpecError, match=r"residual\[2\]: nan is not a finite number") as e:
        specs.loads(specs.dump_plain(nan))
    assert e.value.line is not None
