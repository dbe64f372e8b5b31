"""Forced harmonic motion: synthetic histories with known added mass and damping."""
import pickle

import numpy as np
import pytest

from auvmodel.parsers.errors import AuvModelError, FitError, ParseError
from auvmodel.pipeline.cfd.harmonic import harmonic_fit
from auvmodel.pipeline.cfd.pmm import pmm_analysis

A, MA, D = 0.02, 12.0, 30.0          # seed 001 Table 8 amplitude; heave M_A [kg], D [N s/m]


def _write(path, t, cols):
    names = list(cols)
    with open(path, "w") as fh:
        fh.write(",".join(["t (s)"] + names) + "\n")
        for i in range(len(t)):
            fh.write(",".join(f"{v:.12g}" for v in [t[i]] + [cols[n][i] for n in names]) + "\n")
    return str(path)


def _heave(path, f_hz, periods=6.0, noise=0.05, phase=0.3, seed=0, motion=True, dt=0.01):
    rng = np.random.default_rng(seed)
    w = 2 * np.pi * f_hz
    t = np.arange(0.0, periods / f_hz, dt)
    th = w * t + phase
    zd, zdd = A * w * np.cos(th), -A * w * w * np.sin(th)
    transient = 3.0 * np.exp(-t / 0.3) * np.sin(17 * t)       # start-up, gone after a period
    fz = -MA * zdd - D * zd + 1.5 + transient + noise * rng.standard_normal(len(t))
    my = -0.4 * zdd - 0.8 * zd                                 # M_A 0.4 kg m, D 0.8 N s
    cols = {"Fz (N)": fz, "My (N.m)": my}
    if motion:
        cols = {"z (m)": A * np.sin(th), **cols}
    return _write(path, t, cols)


def test_recovers_known_added_mass_and_damping_within_uncertainty(tmp_path):
    paths = [_heave(tmp_path / f"h{i}.csv", f, seed=i) for i, f in enumerate((0.2, 0.6, 1.0))]
    r = pmm_analysis(paths, motion="heave", rho=1025.0, length=1.2, speed=0.5)
    assert [run.frequency_hz for run in r.runs] == pytest.approx([0.2, 0.6, 1.0], rel=1e-6)
    for run in r.runs:
        assert run.amplitude == pytest.approx(A, rel=1e-6)
        assert run.phase == pytest.approx(0.3, abs=1e-5)
        assert run.amplitude_source == run.frequency_source == "detected"
        z = r.coefficient(r.runs.index(run), "heave")
        assert abs(z.added_mass - MA) < 4 * z.added_mass_std
        assert abs(z.damping - D) < 4 * z.damping_std
        assert z.added_mass_std < 0.1 and z.damping_std < 0.1
        assert z.fit.periods >= 4 and z.fit.mean == pytest.approx(1.5, abs=0.02)
        assert z.sname == {"Z_wdot": -z.added_mass, "Z_w": -z.damping}
        # prime: Z_wdot' = Z_wdot / (1/2 rho L^3), Z_w' = Z_w / (1/2 rho L^2 U)
        assert z.nondimensional["Z_wdot"] == pytest.approx(-z.added_mass / (0.5 * 1025 * 1.2 ** 3))
        assert z.nondimensional["Z_w"] == pytest.approx(-z.damping / (0.5 * 1025 * 1.44 * 0.5))
        m = r.coefficient(r.runs.index(run), "pitch")
        assert m.added_mass == pytest.approx(0.4, rel=1e-6)
        assert m.damping == pytest.approx(0.8, rel=1e-6)
        # M_wdot over 1/2 rho L^4, M_w over 1/2 rho L^3 U
        assert m.nondimensional["M_wdot"] == pytest.approx(-0.4 / (0.5 * 1025 * 1.2 ** 4), rel=1e-6)
        assert m.nondimensional["M_w"] == pytest.approx(-0.8 / (0.5 * 1025 * 1.2 ** 3 * 0.5), rel=1e-6)


def test_given_amplitude_and_frequency_in_hz_or_rad_s(tmp_path):
    p = _heave(tmp_path / "h.csv", 0.5, phase=0.0, motion=False, noise=0.0)
    hz = pmm_analysis(p, motion="heave", amplitude=A, frequency=0.5, frequency_unit="Hz",
                      nondim="none")
    rad = pmm_analysis(p, motion="heave", amplitude=A, frequency=np.pi, frequency_unit="rad/s",
                       nondim="none")
    for r in (hz, rad):
        z = r.coefficient(0, "heave")
        assert z.added_mass == pytest.approx(MA, abs=0.05)   # the transient is trimmed
        assert z.damping == pytest.approx(D, abs=0.1)
        assert r.runs[0].frequency_source == "given" and r.runs[0].omega == pytest.approx(np.pi)
        assert z.nondimensional is None
    with pytest.raises(FitError, match="without its unit"):
        pmm_analysis(p, motion="heave", amplitude=A, frequency=0.5)


def test_hover_prime_undefined_uses_dimensional_and_bis_by_option(tmp_path):
    p = _heave(tmp_path / "h.csv", 0.5)
    r = pmm_analysis(p, motion="heave", rho=1025.0, length=1.2, speed=0.0)
    assert r.coefficient(0, "heave").nondimensional is None
    assert "undefined at U = 0" in r.as_block()["conventions"]["nondimensional"]
    m = 1025.0 * 0.1                                           # bis mass unit rho * volume
    b = pmm_analysis(p, motion="heave", rho=1025.0, length=1.2, speed=0.0, nondim="bis",
                     bis_mass=m)
    z = b.coefficient(0, "heave")
    assert z.nondimensional["Z_wdot"] == pytest.approx(-z.added_mass / m)
    assert z.nondimensional["Z_w"] == pytest.approx(-z.damping / (m * np.sqrt(9.81 / 1.2)))


def test_body_mass_and_restoring_moment_are_removed(tmp_path):
    w, a, I, C, ma, d = 2.0, np.radians(5), 3.0, 40.0, 1.5, 2.5
    t = np.arange(0, 10 * np.pi, 0.005)
    th = a * np.sin(w * t)
    thd, thdd = a * w * np.cos(w * t), -a * w * w * np.sin(w * t)
    my = -(ma + I) * thdd - d * thd - C * th                   # inertia and gravity included
    p = _write(tmp_path / "p.csv", t, {"theta (rad)": th, "My (N.m)": my})
    r = pmm_analysis(p, motion="pitch", body_mass=I, restoring_stiffness=C, nondim="none")
    c = r.coefficient(0, "pitch")
    assert c.added_mass == pytest.approx(ma, rel=1e-6)
    assert c.damping == pytest.approx(d, rel=1e-6)
    assert c.sname == pytest.approx({"M_qdot": -ma, "M_q": -d}, rel=1e-6)
    raw = pmm_analysis(p, motion="pitch", nondim="none").coefficient(0, "pitch")
    assert raw.added_mass == pytest.approx(ma + I - C / w ** 2, rel=1e-6)


def test_as_block_sources_carry_frequency_and_conventions(tmp_path):
    p = _heave(tmp_path / "h.csv", 0.4)
    b = pmm_analysis(p, motion="heave", rho=1025.0, length=1.2, speed=0.5).as_block()
    assert list(b) == ["conventions", "motion", "inputs", "runs", "added_mass", "damping",
                       "provenance"]
    assert "positive" in b["conventions"]["added_mass"]
    assert "tau = -(M_A nu_dot + D nu)" in b["conventions"]["damping"]
    am = [s for s in b["added_mass"]["sources"] if s["row"] == "heave"][0]
    assert am["kind"] == "pmm" and am["column"] == "heave"
    assert am["frequency_hz"] == pytest.approx(0.4, rel=1e-6)
    assert am["value"] == pytest.approx(MA, abs=0.2)
    dm = [s for s in b["damping"]["sources"] if s["row"] == "heave"][0]
    assert dm["linear"] == pytest.approx(D, abs=0.3)
    assert dm["frequency_rad_s"] == pytest.approx(0.8 * np.pi, rel=1e-6)
    assert len(b["provenance"][0]["sha256"]) == 64


def test_harmonic_fit_exact():
    t = np.linspace(0, 10, 1001)
    c, s, res = harmonic_fit(t, 2 + 3 * np.sin(1.5 * t) - 4 * np.cos(1.5 * t), 1.5)
    assert c == pytest.approx([2, 3, -4]) and np.max(np.abs(res)) < 1e-10


# ------------------------------------------------------------------ bad input

def test_fewer_than_two_whole_periods(tmp_path):
    p = _heave(tmp_path / "short.csv", 0.5, periods=2.5)
    with pytest.raises(FitError, match="at least 2 whole periods") as e:
        pmm_analysis(p, motion="heave")
    assert e.value.line == 2 and e.value.path == p
    assert "1.49 periods" in str(e.value)     # last sample 4.99 s, trim 2 s
    assert isinstance(pickle.loads(pickle.dumps(e.value)), AuvModelError)


def test_motion_not_harmonic(tmp_path):
    t = np.arange(0, 20, 0.01)
    tri = A * (2 / np.pi) * np.arcsin(np.sin(2 * np.pi * 0.5 * t))       # a triangle wave
    p = _write(tmp_path / "tri.csv", t, {"z (m)": tri, "Fz (N)": -D * np.gradient(tri, t)})
    with pytest.raises(FitError, match="not harmonic") as e:
        pmm_analysis(p, motion="heave")
    assert e.value.line >= 2 and str(e.value).startswith(p + ":")


def test_force_and_motion_of_different_lengths_or_time_bases(tmp_path):
    t = np.arange(0, 12, 0.01)
    f = _write(tmp_path / "f.csv", t, {"Fz (N)": np.sin(t)})
    m_short = _write(tmp_path / "m1.csv", t[:-10], {"z (m)": A * np.sin(t[:-10])})
    with pytest.raises(ParseError, match="different lengths") as e:
        pmm_analysis(f, motion="heave", motion_paths=[m_short])
    assert e.value.path == m_short and e.value.line == 1
    t2 = t.copy()
    t2[300:] += 0.005
    m_shift = _write(tmp_path / "m2.csv", t2, {"z (m)": A * np.sin(t2)})
    with pytest.raises(ParseError, match="different time bases") as e:
        pmm_analysis(f, motion="heave", motion_paths=[m_shift])
    assert e.value.line == 302


def test_separate_motion_file_on_same_time_base(tmp_path):
    w = 2.0
    t = np.arange(0, 8 * np.pi, 0.01)
    z = A * np.sin(w * t + 1.0)
    fz = MA * A * w * w * np.sin(w * t + 1.0) - D * A * w * np.cos(w * t + 1.0)
    f = _write(tmp_path / "f.csv", t, {"Fz (N)": fz})
    m = _write(tmp_path / "m.csv", t, {"z (m)": z})
    c = pmm_analysis(f, motion="heave", motion_paths=[m], nondim="none").coefficient(0, "heave")
    assert c.added_mass == pytest.approx(MA, rel=1e-6) and c.damping == pytest.approx(D, rel=1e-6)


def test_no_motion_and_no_stated_motion(tmp_path):
    p = _heave(tmp_path / "h.csv", 0.5, motion=False)
    with pytest.raises(FitError, match="no motion column"):
        pmm_analysis(p, motion="heave")


# ------------------------------------------------------------------ steady runs

def test_steady_straight_line_and_drift_regression(tmp_path):
    from auvmodel.pipeline.cfd.steady import steady_coefficients
    # seed 001 Table 7 style: w = ±0.1 … ±1.0 m/s, plus drift runs with u = 0.5 m/s
    w = np.concatenate([np.arange(1, 11) * 0.1, -np.arange(1, 11) * 0.1, [0.2, -0.3, 0.4]])
    u = np.concatenate([np.zeros(20), [0.5, 0.5, 0.5]])
    zww, zw, zuw = -82.4, -3.0, -20.0
    fz = zww * w * np.abs(w) + zw * w + zuw * u * w
    fz = fz + 0.01 * np.random.default_rng(3).standard_normal(len(w))
    p = _write(tmp_path / "steady.csv", u, {"w (m/s)": w, "Fz (N)": fz})
    # the first column must be a speed: rename the time header written by _write
    text = open(p).read().replace("t (s)", "u (m/s)", 1)
    open(p, "w").write(text)
    r = steady_coefficients(p, force="Fz", terms=["w|w|", "w", "uw"], rho=1025.0,
                            length=1.2, speed=0.5)
    assert r.force_dof == "heave" and r.n_points == 23
    for term, true in (("w|w|", zww), ("w", zw), ("uw", zuw)):
        i = r.terms.index(term)
        assert abs(r.values[i] - true) < 4 * r.std[i] + 1e-9
    assert r.nondimensional[0] == pytest.approx(r.values[0] / (0.5 * 1025 * 1.44))
    assert r.nondimensional[1] == pytest.approx(r.values[1] / (0.5 * 1025 * 1.44 * 0.5))
    b = r.as_block()
    assert list(b["coefficients"]) == ["Z_w|w|", "Z_w", "Z_uw"]
    hover = steady_coefficients(p, force="Fz", terms=["w|w|", "w", "uw"], rho=1025.0,
                                length=1.2, speed=0.0)
    assert hover.nondimensional[1] is None and hover.nondimensional[0] is not None
    with pytest.raises(FitError, match="cannot read regression term"):
        steady_coefficients(p, force="Fz", terms=["w^2"])
    with pytest.raises(FitError, match="not independent"):
        steady_coefficients(p, force="Fz", terms=["w", "w"])


def test_stated_frequency_in_wrong_unit_is_caught(tmp_path):
    p = _heave(tmp_path / "h.csv", 0.5)
    ok = pmm_analysis(p, motion="heave", frequency=0.5, frequency_unit="Hz", nondim="none")
    assert ok.coefficient(0, "heave").added_mass == pytest.approx(MA, abs=0.2)
    with pytest.raises(FitError, match="disagree by more than 2 %") as e:
        pmm_analysis(p, motion="heave", frequency=0.5, frequency_unit="rad/s")
    assert e.value.line == 1 and "3.142 rad/s" in str(e.value)
