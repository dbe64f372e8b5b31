"""The Python API (``pipeline/api.py``): the README example on CISCREA, and each term."""
from __future__ import annotations

import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from auvmodel.parsers.errors import AssumptionWarning, AuvModelError
from auvmodel.parsers.records import DOFS
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.vehicle import plant

from conftest import ROOT, decoupled_spec

NU = np.array([0.5, 0.0, 0.0, 0.0, 0.0, 0.0])


def readme_example() -> str:
    """The first ``python`` block of the README's ``## Python API`` section."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "\n## Python API\n" in text, "the README lost its Python API section"
    section = text.split("\n## Python API\n", 1)[1].split("\n## ", 1)[0]
    found = re.search(r"```python\n(.*?)```", section, re.S)
    assert found, "the Python API section has no python example"
    return found.group(1)


def model(spec: dict):
    from auvmodel.pipeline import VehicleModel
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AssumptionWarning)
        return VehicleModel(spec)


@pytest.fixture
def ciscrea_spec(ciscrea_build) -> Path:
    """``make demo``'s spec: the session's one build of the CISCREA manifest (read only)."""
    return ciscrea_build[0] / "CISCREA.yaml"


def test_readme_example_gives_ciscreas_mass_and_damping(ciscrea_spec, capsys):
    code = readme_example()
    assert '"demo-out/CISCREA.yaml"' in code
    code = code.replace('"demo-out/CISCREA.yaml"', repr(str(ciscrea_spec)))
    namespace = {"__name__": "__readme__"}
    saved = np.get_printoptions()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AssumptionWarning)
            exec(compile(code, "README.md (Python API)", "exec"), namespace)
    finally:
        np.set_printoptions(**saved)
    out = capsys.readouterr().out
    v, nu, lin = namespace["v"], namespace["nu"], namespace["lin"]
    raw = specs.load(ciscrea_spec)
    # M: the rigid body's mass matrix plus the added mass, as the spec writes them
    assert raw["rigid_body"]["mass"] == pytest.approx(15.643)
    rigid = np.array(raw["rigid_body"]["mass_matrix"])
    added = np.array(raw["added_mass"]["matrix"])
    np.testing.assert_allclose(v.M_RB, rigid, atol=1e-12)
    np.testing.assert_allclose(v.M_A, added, atol=1e-12)
    np.testing.assert_allclose(np.diag(v.M), np.diag(rigid) + np.diag(added), atol=1e-12)
    assert v.M[0, 0] == pytest.approx(27.5355, abs=1e-4)
    # D(ν): the spec's nominals, D_L + D_Q|ν| per DOF; surge 5.379 + 25.0 · 0.5
    nominal = [(raw["damping"].get(d) or {}).get("nominal") or {"linear": 0.0, "quadratic": 0.0}
               for d in DOFS]
    expected = np.diag([n["linear"] + n["quadratic"] * abs(x) for n, x in zip(nominal, nu)])
    np.testing.assert_allclose(v.D(nu), expected, atol=1e-12)
    assert v.D(nu)[0, 0] == pytest.approx(5.379 + 25.0 * 0.5, abs=2e-3)
    # what it printed: the matrices and the twelve poles of the linearisation
    assert "M =" in out and "27.5355" in out
    assert "D(nu) =" in out and "17.879" in out
    assert "poles =" in out
    np.testing.assert_allclose(np.sort_complex(lin.poles),
                               np.sort_complex(np.linalg.eigvals(lin.A)))
    assert lin.A.shape == (12, 12) and v.spec["vehicle"] == "CISCREA"


def test_damping_is_the_specs_law_for_a_diagonal_vehicle():
    spec = decoupled_spec()
    v = model(spec)
    lin = np.array([spec["damping"][d]["nominal"]["linear"] for d in DOFS])
    quad = np.array([spec["damping"][d]["nominal"]["quadratic"] for d in DOFS])
    rng = np.random.default_rng(7)
    for nu in (np.zeros(6), NU, -NU, rng.normal(size=6)):
        d = v.D(nu)
        np.testing.assert_allclose(d, np.diag(lin + quad * np.abs(nu)), rtol=1e-15)
        # τ_damp = −D(ν)ν = −(D_L + D_Q|ν|)ν
        np.testing.assert_allclose(-d @ nu, -(lin * nu + quad * nu * np.abs(nu)), rtol=1e-14)
    np.testing.assert_array_equal(v.D(np.zeros(6)), v.D_L)
    np.testing.assert_allclose(v.D(np.ones(6)), v.D_L + v.D_Q)
    assert not v.M.flags.writeable and not v.D_L.flags.writeable


def test_dynamics_at_rest_without_thrust_is_the_restoring_acceleration():
    spec = decoupled_spec()
    rb = spec["rigid_body"]
    weight = rb["mass"] * spec["fluid"]["g"]
    rb.update(weight=weight, buoyancy=1.05 * weight, r_b=[0.01, 0.0, -0.05])   # buoyant, CB up
    v = model(spec)
    eta = np.array([1.0, -2.0, 3.0, 0.2, -0.15, 0.7])
    x = np.r_[eta, np.zeros(6)]
    g = v.g(eta)
    # heave: −(W − B) cos θ cos φ (Fossen 2021 eq. 4.6)
    assert g[2] == pytest.approx(-(weight - 1.05 * weight) * np.cos(-0.15) * np.cos(0.2))
    assert np.abs(g[3:5]).min() > 0                        # righting moments in roll and pitch
    xdot = v.dynamics(0.0, x, np.zeros(6))
    np.testing.assert_array_equal(xdot[:6], np.zeros(6))
    np.testing.assert_allclose(xdot[6:], -np.linalg.solve(v.M, g), rtol=1e-12)
    np.testing.assert_array_equal(v.dynamics(0.0, x), xdot)          # τ defaults to zero
    np.testing.assert_array_equal(v.dynamics(0.0, x, lambda t, s: np.zeros(6)), xdot)
    np.testing.assert_array_equal(v.C(np.zeros(6)), np.zeros((6, 6)))
    with pytest.raises(ValueError, match="12 numbers"):
        v.dynamics(0.0, eta)


def test_linearize_wraps_the_plants_linearisation():
    v = model(decoupled_spec())
    lin = v.linearize(NU)
    ref = plant.linearise(v.plant, NU, np.zeros(6))
    np.testing.assert_array_equal(lin.A, ref.a)
    np.testing.assert_array_equal(lin.B, ref.b)
    assert lin.C.shape == (12, 12) and lin.D.shape == (12, 6)
    assert lin.states == ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
    assert lin.inputs == ("X", "Y", "Z", "K", "M", "N") and lin.outputs == lin.states
    # surge of a decoupled vehicle: the tangent D_L + 2 D_Q|u₀| over the surge inertia
    d_tangent = v.D_L[0, 0] + 2.0 * v.D_Q[0, 0] * 0.5
    assert lin.A[6, 6] == pytest.approx(-d_tangent / v.M[0, 0])
    np.testing.assert_allclose(lin.poles, np.linalg.eigvals(lin.A))
    nominal, corners = v.corners(NU, dofs=["surge", "yaw"])
    np.testing.assert_array_equal(nominal.A, lin.A)
    assert len(corners) == 4 and all(set(c) == {"surge", "yaw"} for c, _ in corners)


def test_linearize_gives_python_control_systems_with_named_signals():
    control = pytest.importorskip("control", reason="the control extra is not installed")
    v = model(decoupled_spec())
    lin = v.linearize(NU)
    sys_ = lin.to_control(name="plant")
    assert isinstance(sys_, control.StateSpace) and sys_.name == "plant"
    assert sys_.input_labels == ["X", "Y", "Z", "K", "M", "N"]
    assert sys_.state_labels == list(lin.states) and sys_.output_labels == list(lin.outputs)
    assert sys_.find_input("N") == 5 and sys_.find_state("r") == 11
    np.testing.assert_allclose(np.sort_complex(np.asarray(sys_.poles())),
                               np.sort_complex(np.linalg.eigvals(lin.A)), atol=1e-9)
    ss = lin.ss
    assert isinstance(ss, control.StateSpace) and ss.input_labels == sys_.input_labels
    np.testing.assert_array_equal(np.asarray(ss.A), lin.A)


def test_without_python_control_the_error_names_the_extra(monkeypatch):
    lin = model(decoupled_spec()).linearize()
    monkeypatch.setitem(sys.modules, "control", None)          # import control → ImportError
    with pytest.raises(AuvModelError, match="python-control is not installed"):
        lin.to_control()


def test_assumptions_are_warned_at_the_callers_line(tmp_path):
    from auvmodel.pipeline import load_vehicle
    spec = decoupled_spec()
    del spec["added_mass"]
    path = tmp_path / "bare.yaml"
    path.write_text(specs.dump(spec), encoding="utf-8")
    with pytest.warns(AssumptionWarning, match="no added mass") as record:
        v = load_vehicle(path)
    assert {Path(w.filename).name for w in record} == {Path(__file__).name}
    assert any("added mass" in a for a in v.assumptions)
    np.testing.assert_array_equal(v.M_A, np.zeros((6, 6)))


def test_importing_the_pipeline_does_not_import_numpy():
    code = ("import sys, auvmodel.pipeline\n"
            "assert 'numpy' not in sys.modules, 'import auvmodel.pipeline pulled numpy in'\n"
            "from auvmodel.pipeline import load_vehicle, VehicleModel, LinearModel\n"
            "from auvmodel.pipeline import core\n"
            "assert 'numpy' in sys.modules and callable(load_vehicle)\n"
            "assert 'load_vehicle' in dir(auvmodel.pipeline)\n"
            "try:\n    auvmodel.pipeline.no_such_name\n"
            "except AttributeError:\n    pass\n"
            "else:\n    raise SystemExit('no AttributeError')\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT)
    assert run.returncode == 0, run.stderr
