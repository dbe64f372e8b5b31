"""The ownership rule across commands: whatever B does, A's block survives byte for byte.

For every ordered pair (A, B) of the spec-writing commands, A runs on a base spec, then B
on A's result; every block A owns must come out of B unchanged in its ``to_block()`` form
(derived numbers — a DOF's nominal, the merged added-mass matrix — are the merge's, not A's).
The decay-then-added-mass case is the one that once lost ``added_mass.experiments``.
"""
from __future__ import annotations

import itertools
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.core.ownership import OwnershipError, get_block, put_block

F = Path(__file__).resolve().parents[1] / "fixtures"

# command → (argv with S for the spec and H for the PMM history, the blocks it owns)
COMMANDS = {
    "fit-damping": (["fit-damping", str(F / "ciscrea/starccm/surge.yaml"), "-o", "S", "-q"],
                    [("damping.surge", "starccm")]),
    "merge": (["merge", "S", "--weights", "pool-experiment=2", "-o", "S"],
              [("weights", "surge")]),
    "added-mass": (["added-mass", str(F / "wamit/ciscrea_ma1.1"), "--out",
                    str(F / "wamit/ciscrea_ma1.out"), "-o", "S"],
                   [("added_mass", "ciscrea_ma1")]),
    "experiment pool": (["experiment", "pool", str(F / "ciscrea/pool/ciscrea_pool_runs.csv"),
                         "--thrust-table", str(F / "ciscrea/pool/ciscrea_thrust.csv"),
                         "-o", "S"],
                        [("damping.surge", "pool"), ("damping.yaw", "pool")]),
    "experiment decay": (["experiment", "decay", "--setup", str(F / "decay/setup_surge.yaml"),
                          "--ratio", "3", "-o", "S"],
                         [("added_mass.experiments", "decay")]),
    "cfd pmm --into": (["cfd", "pmm", "H", "--motion", "heave", "--nondim", "none",
                        "--into", "S"],
                       [("damping.heave", "pmm-0.5Hz"),
                        ("added_mass", "pmm-heave-heave-0.5Hz")]),
    "rigid-body": (["rigid-body", "S", "--mass", "15.5", "--cg", "0", "0", "0.02",
                    "--inertia", "0.28", "0.34", "0.3578", "-o", "S"],
                   [("rigid_body", None)]),
    "compensate": (["compensate", "S", "--dof", "yaw", "--target-linear", "1.2", "--range",
                    "-4", "4", "--model-coeffs", "0.0013", "0.1479", "-o", "S"],
                   [("compensator", "yaw")]),
}


def _pmm_history(path: Path) -> None:
    """A heave PMM run: M_A 12 kg, D 30 N s/m, 5 cm at 0.5 Hz (force on the body)."""
    a, w = 0.05, 2 * np.pi * 0.5
    t = np.arange(0, 12.0, 0.01)
    fz = 12.0 * a * w * w * np.sin(w * t) - 30.0 * a * w * np.cos(w * t)
    rows = ["t (s),z (m),Fz (N)"] + [f"{x:.6f},{y:.9e},{g:.9e}"
                                     for x, y, g in zip(t, a * np.sin(w * t), fz)]
    path.write_text("\n".join(rows) + "\n")


def _run(name: str, spec: Path, history: Path) -> None:
    argv = [str(spec) if a == "S" else str(history) if a == "H" else a
            for a in COMMANDS[name][0]]
    res = CliRunner().invoke(cli, argv)
    assert res.exit_code == 0, f"{name}: {res.output}"


def _owned(spec: dict, section: str, name: str | None):
    if section == "weights":                   # merge owns a DOF's weights, nothing else
        return spec["damping"][name]["weights"]
    block = get_block(spec, section, name)
    assert block is not None, f"{section} {name} missing"
    return block.to_block()


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("ownership")
    _pmm_history(d / "heave.csv")
    base = d / "base.yaml"         # published pool fits: sources for merge and compensate
    res = CliRunner().invoke(cli, ["fit-damping",
                                   str(F / "ciscrea/published/experiment_table9.yaml"),
                                   "-o", str(base), "-q"])
    assert res.exit_code == 0, res.output
    return d


@pytest.fixture(scope="module")
def after_a(workdir):
    """A's spec for every command A, computed once."""
    out = {}
    for a in COMMANDS:
        spec = workdir / f"after-{a.replace(' ', '_')}.yaml"
        shutil.copy(workdir / "base.yaml", spec)
        _run(a, spec, workdir / "heave.csv")
        out[a] = spec
    return out


PAIRS = [(a, b) for a, b in itertools.product(COMMANDS, COMMANDS) if a != b]


@pytest.mark.slow
@pytest.mark.parametrize("a, b", PAIRS, ids=[f"{a}-then-{b}" for a, b in PAIRS])
def test_b_never_changes_the_blocks_a_owns(workdir, after_a, a, b):
    spec = workdir / f"{a}-then-{b}.yaml".replace(" ", "_")
    shutil.copy(after_a[a], spec)
    before = specs.load(spec)
    _run(b, spec, workdir / "heave.csv")
    after = specs.load(spec)
    for section, name in COMMANDS[a][1]:
        assert _owned(after, section, name) == _owned(before, section, name), \
            f"`auvmodel {b}` changed {section} {name} written by `auvmodel {a}`"


def test_decay_then_added_mass_keeps_the_experiment(workdir, after_a):
    # the case that lost data: added-mass rebuilt the section keeping only its sources
    spec = workdir / "decay-am.yaml"
    shutil.copy(after_a["experiment decay"], spec)
    _run("added-mass", spec, workdir / "heave.csv")
    loaded = yaml.safe_load(spec.read_text())
    assert set(loaded["added_mass"]["experiments"]) == {"decay"}
    assert set(loaded["added_mass"]["sources"]) == {"ciscrea_ma1"}


def test_compensate_refuses_a_block_another_command_owns(workdir, after_a):
    spec = workdir / "foreign-comp.yaml"
    doc = specs.load(after_a["compensate"])
    doc["compensator"]["yaw"]["owner"] = "build"
    spec.write_text(specs.dump(doc))
    res = CliRunner().invoke(cli, [a if a != "S" else str(spec)
                                   for a in COMMANDS["compensate"][0]])
    assert res.exit_code == 1
    assert "compensator DOF 'yaw' belongs to `auvmodel build`" in res.output


def test_put_block_returns_a_new_spec_and_keeps_unowned_keys():
    spec = specs.new_spec("V")
    spec["added_mass"] = {"sources": {}, "experiments": {"e": {"owner": "experiment"}},
                          "future_key": [1, 2]}
    m = np.eye(6).tolist()
    out = put_block(spec, "added_mass", "a", {"matrix": m}, "added-mass")
    assert "a" not in spec["added_mass"]["sources"]                 # input unchanged
    assert out["added_mass"]["future_key"] == [1, 2]
    assert out["added_mass"]["experiments"] == {"e": {"owner": "experiment"}}
    assert out["added_mass"]["sources"]["a"]["owner"] == "added-mass"
    with pytest.raises(OwnershipError, match="belongs to `auvmodel added-mass`"):
        put_block(out, "added_mass", "a", {"matrix": m}, "cfd pmm")


def test_put_block_validates_what_it_writes():
    spec = specs.new_spec("V")
    with pytest.raises(Exception, match=r"added_mass\.sources\.a\.matrix: must be a 6x6"):
        put_block(spec, "added_mass", "a", {"matrix": [[1.0]]}, "added-mass")
    with pytest.raises(Exception, match="non-negative"):
        put_block(spec, "damping.surge", "x", {"symmetric": {"linear": -1.0,
                                                              "quadratic": 2.0}}, "merge")
