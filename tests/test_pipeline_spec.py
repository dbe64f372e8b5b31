"""The YAML vehicle spec: round trip, exact-text goldens, malformed specs, ownership."""
from __future__ import annotations

import copy
import warnings

import pytest
from hypothesis import given, settings, strategies as st

from auvmodel.parsers.errors import AssumptionWarning, ConventionError, ParseError, SpecError
from auvmodel.parsers.plausibility import PlausibilityError, allowing
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.stages import damping_merge
from auvmodel.pipeline.stages.fit_damping import FitDampingOptions, fit_damping, merge_spec

from conftest import CISCREA, ROOT
from golden_text import assert_matches_golden

PUBLISHED = [str(CISCREA / "published" / "experiment_table9.yaml"),
             str(CISCREA / "published" / "cfx_table8.yaml")]


def _spec(files=PUBLISHED, **opts):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fit_damping(files, FitDampingOptions(**opts), None, "test")[0]


def test_table9_surge_nominal_in_the_spec():
    spec = _spec(dof="surge")
    nominal = spec["damping"]["surge"]["nominal"]
    assert nominal["linear"] == pytest.approx(5.379, abs=5e-4)
    assert nominal["quadratic"] == pytest.approx(25.0)
    margin = spec["damping"]["surge"]["margin"]
    assert margin["linear"]["percent"] == pytest.approx(99.8, abs=5e-2)
    assert margin["quadratic"]["percent"] == pytest.approx(14.4, abs=5e-2)


def test_round_trip_is_exact():
    spec = _spec()
    text = specs.dump(spec)
    assert specs.loads(text) == spec
    assert specs.dump(specs.loads(text)) == text


@pytest.mark.parametrize("name", ["table9_surge.yaml", "table8_starccm.yaml"])
def test_exact_text_goldens(name, monkeypatch):
    import importlib.util
    tool = importlib.util.spec_from_file_location("make_goldens", ROOT / "tools" / "make_goldens.py")
    mod = importlib.util.module_from_spec(tool)
    tool.loader.exec_module(mod)
    files, options = next((f, o) for n, f, o in mod.CASES if n == name)
    assert_matches_golden(mod.render(files, options), ROOT / "tests" / "goldens" / name)


def test_the_file_states_its_conventions():
    text = specs.dump(_spec())
    assert "X_u = -surge.linear" in text and "tau_damp = -(D_L + D_Q|nu|) nu" in text
    assert "x forward, y starboard, z down" in text


def test_malformed_specs_name_their_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("auvmodel_spec: 1\nframe: {reference_point: {position: [0, 0, 0]}}\n"
                   "fluid: {rho: 1023}\nprovenance: {}\ndamping:\n  surge:\n    sources:\n"
                   "      cfd: {owner: fit-damping, symmetric: {linear: -1.0, quadratic: 2}}\n")
    with pytest.raises(SpecError) as err:
        specs.load(bad)
    assert err.value.line == 8 and "non-negative" in str(err.value)
    bad.write_text("auvmodel_spec: 1\nfluid: {rho: [1023\n")
    with pytest.raises(ParseError) as err:
        specs.load(bad)
    assert err.value.line in (2, 3) and str(bad) in str(err.value)
    bad.write_text("auvmodel_spec: 2\n")
    with pytest.raises(SpecError, match="schema 2"):
        specs.load(bad)
    bad.write_text("damping: {}\n")
    with pytest.raises(SpecError, match="not an auvmodel spec"):
        specs.load(bad)


def test_update_replaces_only_its_blocks():
    spec = _spec(dof="surge")
    spec["damping"]["surge"]["sources"]["towing-tank"] = {
        "owner": "experiment", "kind": "experiment",
        "symmetric": {"linear": 4.0, "quadratic": 24.0}}
    spec["added_mass"] = {"owner": "added-mass", "matrix": [[1.0]]}
    keep = copy.deepcopy(spec["added_mass"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        updated, _ = fit_damping([str(CISCREA / "tables" / "table7_starccm.csv")],
                                 FitDampingOptions(dof="surge", source="starccm"), spec, "t2")
    sources = updated["damping"]["surge"]["sources"]
    assert list(sources) == ["pool-experiment", "cfx-published", "towing-tank", "starccm"]
    assert updated["added_mass"] == keep
    assert updated["damping"]["surge"]["margin"]["n_sources"] == 4
    assert updated["provenance"]["commands"] == ["test", "t2"]


def test_a_block_owned_by_another_command_is_refused():
    spec = _spec(dof="surge")
    spec["damping"]["surge"]["sources"]["cfx-published"]["owner"] = "experiment"
    with pytest.raises(SpecError, match="belongs to `auvmodel experiment`"):
        specs.put_damping_source(spec, "surge", "cfx-published", {"symmetric": {}},
                                 "fit-damping")


def test_merge_with_weights_and_a_different_density(tmp_path):
    spec = _spec(dof="surge")
    merged = merge_spec(spec, ["surge"], {"pool-experiment": 3.0}, "merge")
    assert merged["damping"]["surge"]["nominal"]["quadratic"] == pytest.approx(
        (3 * 21.4 + 28.6) / 4)
    assert merged["damping"]["surge"]["weights"] == {"pool-experiment": 3.0}
    with pytest.raises(SpecError, match="no source named"):
        merge_spec(spec, ["surge"], {"nope": 1.0}, "merge")
    spec["damping"]["surge"]["sources"]["pool-experiment"]["rho"] = 998.0
    spec["fluid"]["rho"] = None
    with pytest.raises(ConventionError, match="different densities"):
        merge_spec(spec, ["surge"], None, "merge")


def test_reference_point_from_the_moment_point_and_its_check():
    spec = _spec([str(CISCREA / "starccm" / "yaw.yaml")])
    ref = spec["frame"]["reference_point"]
    assert ref["assumed"] and ref["position"] == [0.0, 0.0, 0.0]
    assert "moment point" in ref["note"]
    spec["frame"]["reference_point"]["position"] = [0.1, 0.0, 0.0]
    with pytest.raises(ConventionError, match="reference point"):
        fit_damping([str(CISCREA / "starccm" / "yaw.yaml")], FitDampingOptions(source="again"),
                    spec, "t")


_names = st.text(alphabet="abcdefghij-", min_size=1, max_size=8)
_coef = st.floats(min_value=0, max_value=1e4, allow_nan=False, allow_infinity=False)


@settings(max_examples=40, deadline=None)
@given(st.dictionaries(st.sampled_from(["surge", "sway", "heave", "yaw"]),
                       st.dictionaries(_names, st.tuples(_coef, _coef), min_size=1, max_size=3),
                       min_size=1, max_size=4),
       st.one_of(st.none(), st.floats(min_value=900, max_value=1100)))
def test_load_dump_property(dofs, rho):
    spec = specs.new_spec("V", rho)
    for dof, sources in dofs.items():
        for name, (lin, quad) in sources.items():
            spec = specs.put_damping_source(spec, dof, name, {
                "symmetric": {"linear": lin, "quadratic": quad, "half_difference": [0.0, 0.0],
                              "speed_range": [0.0, 1.0], "ci95": {"linear": None,
                                                                   "quadratic": None}},
                "rho": None}, "fit-damping")
        damping_merge.remerge(spec, dof)
    if rho is None or 990 <= rho <= 1050:
        assert specs.loads(specs.dump(spec)) == specs.plain(spec)
        return
    # another fluid: refused unless allowed; written under --allow-density it says so
    with pytest.raises(PlausibilityError, match="outside the density of water"):
        specs.loads(specs.dump(spec))
    with allowing(density=True):
        text = specs.dump(spec)
    with pytest.warns(AssumptionWarning, match="fluid.allow_density"):
        back = specs.loads(text)
    assert back == specs.plain({**spec, "fluid": {**spec["fluid"], "allow_density": True}})
