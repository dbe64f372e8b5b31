"""Forced harmonic motion (planar-motion-mechanism runs): added mass and damping per frequency.

Each run prescribes a motion ξ(t) = a·sin(ωt + φ) in one DOF (pure heave, sway, yaw, pitch,
roll or surge) and records force or moment histories.  After trimming the start-up
transient, every force column is fitted over whole periods by linear least squares

    F(t) = F₀ + F_s·sin(ωt + φ) + F_c·cos(ωt + φ)

(seed 001, Li et al. 2024, §3.6.2 and Table 8; the classical PMM reduction).  With
ξ̈ = −aω² sin, ξ̇ = aω cos, and the hydrodynamic force F = X_ξ̈·ξ̈ + X_ξ̇·ξ̇ (SNAME), the
derivatives are X_ξ̈ = −F_s/(aω²) and X_ξ̇ = F_c/(aω).

Sign convention of the output, as the rest of the tool: τ = −(M_A ν̇ + D ν) with positive
added-mass and positive damping entries, M_A = −X_ξ̈ = F_s/(aω²) and D = −X_ξ̇ = −F_c/(aω);
the SNAME derivatives (negative for a passive body) are reported as well, with their
nondimensional values in the SNAME prime system (forces over ½ρL²U², moments over ½ρL³U²)
or in the bis system.

Corrections: ``body_mass`` [kg | kg·m²] is subtracted from the apparent mass when the
measured force includes the body's own inertia; ``restoring_stiffness`` C [N·m/rad | N/m]
(hydrostatic restoring −C·ξ, for pitch and roll when gravity was modelled) is removed from
the in-phase part: M_A = (F_s + C·a)/(aω²) − m.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Sequence

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitError, ParseError
from auvmodel.parsers.records import DOFS, Column, Table

from auvmodel.pipeline.cfd.harmonic import HarmonicFit, detect_omega, harmonic_fit, whole_periods
from auvmodel.pipeline.cfd.sname import (FORCE_DIMENSIONS, FORCE_LETTER, VELOCITY_LETTER, Nondim,
                                         column_dof, nondim_factors)
from auvmodel.pipeline.core.provenance import file_sha256

Motion = Literal["surge", "sway", "heave", "roll", "pitch", "yaw"]
FrequencyUnit = Literal["Hz", "rad/s"]

_MOTION_DIMENSIONS = ("length", "angle", "dimensionless")
# the fit of the motion itself must leave less than this fraction of its amplitude (RMS)
HARMONIC_TOLERANCE = 0.02
TIME_TOLERANCE = 1e-6           # relative to the sampling step: equal time bases


@dataclass(frozen=True)
class Coefficient:
    """One entry per force column and run; dimensional values in SI."""
    force_dof: str
    added_mass: float             # positive entry M_A = −X_ξ̈
    added_mass_std: float
    damping: float                # positive entry D = −X_ξ̇
    damping_std: float
    sname: dict                   # {"Z_wdot": …, "Z_w": …} (negatives of the above)
    nondimensional: dict | None   # prime or bis values of the SNAME derivatives
    fit: HarmonicFit


@dataclass(frozen=True)
class PmmRun:
    path: str
    sha256: str
    motion_path: str | None
    amplitude: float              # [m | rad]
    omega: float                  # [rad/s]
    phase: float                  # [rad]
    amplitude_source: str         # "given" or "detected"
    frequency_source: str
    motion_residual: float | None  # relative RMS of the motion's own harmonic fit
    coefficients: tuple[Coefficient, ...]

    @property
    def frequency_hz(self) -> float:
        return self.omega / (2 * np.pi)


@dataclass(frozen=True, eq=False)
class PmmResult:
    """The result of :func:`pmm_analysis`: one :class:`PmmRun` per input history."""
    motion: str
    runs: tuple[PmmRun, ...]
    nondim: str
    nondim_note: str
    rho: float | None
    length: float | None
    speed: float | None
    body_mass: float
    restoring_stiffness: float

    def coefficient(self, run: int, force_dof: str) -> Coefficient:
        for c in self.runs[run].coefficients:
            if c.force_dof == force_dof:
                return c
        raise KeyError(force_dof)

    def as_block(self) -> dict:
        m = self.motion
        conv = {"frame": "Fossen body axes (x fwd, y stbd, z down)",
                "added_mass": "positive entries M_A = -(SNAME acceleration derivative)",
                "damping": "positive entries D, tau = -(M_A nu_dot + D nu); "
                           "SNAME derivatives are their negatives",
                "motion": "xi = a sin(omega t + phase)",
                "force_fit": "F = F0 + Fs sin(omega t + phase) + Fc cos(omega t + phase), "
                             "least squares over whole periods after the trimmed transient",
                "added_mass_formula": "(Fs + C a) / (a omega^2) - body_mass",
                "damping_formula": "-Fc / (a omega)",
                "units": "SI",
                "nondimensional": self.nondim_note}
        runs, am_sources, d_sources = [], [], []
        for r in self.runs:
            coefs = {}
            for c in r.coefficients:
                f = c.fit
                coefs[c.force_dof] = {
                    "added_mass": c.added_mass, "added_mass_std": c.added_mass_std,
                    "damping": c.damping, "damping_std": c.damping_std,
                    "sname": dict(c.sname),
                    "nondimensional": None if c.nondimensional is None else dict(c.nondimensional),
                    "fit": {"F0": f.mean, "Fs": f.in_phase, "Fc": f.quadrature,
                            "std": list(f.std), "residual_rms": f.residual_rms,
                            "relative_residual": f.relative_residual, "n_points": f.n_points,
                            "periods": f.periods, "time_window": [f.t_start, f.t_end]}}
                src = {"name": f"pmm:{Path(r.path).name}", "kind": "pmm", "file": r.path,
                       "frequency_rad_s": r.omega, "frequency_hz": r.frequency_hz,
                       "amplitude": r.amplitude}
                am_sources.append({**src, "row": c.force_dof, "column": m,
                                   "value": c.added_mass, "std": c.added_mass_std})
                d_sources.append({**src, "row": c.force_dof, "column": m, "linear": c.damping,
                                  "std": c.damping_std, "speed": self.speed})
            runs.append({"file": r.path, "sha256": r.sha256, "motion_file": r.motion_path,
                         "amplitude": r.amplitude, "amplitude_source": r.amplitude_source,
                         "frequency_rad_s": r.omega, "frequency_hz": r.frequency_hz,
                         "frequency_source": r.frequency_source, "phase_rad": r.phase,
                         "motion_relative_residual": r.motion_residual,
                         "coefficients": coefs})
        prov = []
        for r in self.runs:
            prov.append({"file": r.path, "sha256": r.sha256, "read_as": "history"})
        return {"conventions": conv, "motion": m,
                "inputs": {"rho": self.rho, "length": self.length, "speed": self.speed,
                           "body_mass": self.body_mass,
                           "restoring_stiffness": self.restoring_stiffness},
                "runs": runs,
                "added_mass": {"sources": am_sources},
                "damping": {"sources": d_sources},
                "provenance": prov}


# --------------------------------------------------------------------------- columns

MIN_SAMPLES = 16      # fewer time steps cannot show a period, let alone two


def _require_finite(values: np.ndarray, table: Table, path: str, what: str,
                    rows: np.ndarray | None = None) -> None:
    """Refuse a NaN or inf in a history the harmonic fits use, naming its file line."""
    bad = ~np.isfinite(values)
    if bad.any():
        k = int(np.argmax(bad))
        row = int(rows[k]) if rows is not None else k
        raise ParseError(f"{what} is {values[k]:g} here; the harmonic fit needs every "
                         "sample", path, table.line_of_row(row),
                         hint="repair the row, or cut the history before it")


def _time_column(table: Table, path: str) -> np.ndarray:
    if table.x_kind != "time":
        raise ParseError(f"the first column '{table.x.header}' is not a time", path,
                         table.header_line, hint="a forced-motion history needs 't (s)' first")
    t = table.x.si(path, "time")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise ParseError("time does not increase", path, table.line_of_row(i))
    return t


def _force_columns(table: Table, forces, path: str) -> list[tuple[str, Column]]:
    out = []
    if forces is None:
        for c in table.columns[1:]:
            if c.dimension in FORCE_DIMENSIONS:
                dof = column_dof(c)
                if dof is None:
                    raise ParseError(f"cannot tell which DOF force column '{c.name}' is", path,
                                     c.line, hint="name it Fx, Fy, Fz, Mx, My or Mz (or put "
                                                  "the DOF in its name: 'Heave Force: Force "
                                                  "(N)'), or choose it with --force-column "
                                                  f"DOF='{c.name}'")
                out.append((dof, c))
    else:
        for dof, sel in dict(forces).items():
            if dof not in DOFS:
                raise FitError(f"unknown DOF '{dof}'", path, hint=f"use one of {', '.join(DOFS)}")
            out.append((dof, table.column(sel)))
    if not out:
        raise ParseError("no force or moment column (a column with a unit such as N or N.m)",
                         path, table.header_line, hint="give units in the header, e.g. 'Fz (N)'")
    return out


def _motion_column(table: Table, motion: str, selector: str | None, path: str) -> Column | None:
    if selector is not None:
        return table.column(selector)
    names = {"surge": ("x", "surge"), "sway": ("y", "sway"), "heave": ("z", "heave"),
             "roll": ("phi", "roll"), "pitch": ("theta", "pitch"), "yaw": ("psi", "yaw")}[motion]
    hits = [c for c in table.columns[1:] if c.name.strip().lower() in names
            and c.dimension in _MOTION_DIMENSIONS]
    return hits[0] if len(hits) == 1 else None


# --------------------------------------------------------------------------- entry

def pmm_analysis(paths: Sequence[str | Path] | str | Path, *, motion: Motion,
                 motion_paths: Sequence[str | Path | None] | None = None,
                 motion_column: str | None = None, forces: dict | None = None,
                 amplitude: float | Sequence[float] | None = None,
                 frequency: float | Sequence[float] | None = None,
                 frequency_unit: FrequencyUnit | None = None,
                 trim: float | None = None, trim_periods: float = 1.0, min_periods: int = 2,
                 body_mass: float = 0.0, restoring_stiffness: float = 0.0,
                 rho: float | None = None, length: float | None = None,
                 speed: float | None = None, nondim: Nondim = "prime",
                 bis_mass: float | None = None, g: float = 9.81,
                 units=None) -> PmmResult:
    """Added mass and damping from forced harmonic motion histories, one run per file.

    Parameters
    ----------
    paths : force/moment histories (first column ``t (s)``), one per frequency.
    motion : the DOF that is forced.
    motion_paths : separate motion histories, one per run (``None`` entries: the motion is
        in the force file or given); they must share the force file's time base.
    motion_column : the motion column; default ``z`` for heave, ``theta`` for pitch, …
    forces : {dof: column}; default every force/moment column named Fx … Mz.
    amplitude : [m | rad], per run or one for all; detected from the motion when absent.
    frequency : per run or one for all, in ``frequency_unit`` ("Hz" or "rad/s", required
        with a frequency; seed 001 Table 8 uses Hz); detected when absent.
    trim : start-up transient to drop [s]; default ``trim_periods`` periods.
    min_periods : whole periods needed after trimming (at least 2).
    body_mass : subtracted from the apparent mass when the force includes body inertia.
    restoring_stiffness : C of the hydrostatic restoring −C·ξ, removed when gravity was
        modelled (pitch and roll).
    rho, length, speed : [kg/m³], [m], [m/s] for nondimensional values.
    nondim : "prime" (SNAME; undefined at U = 0, then dimensional only), "bis" (needs
        ``bis_mass``) or "none".

    Raises
    ------
    FitError : fewer than ``min_periods`` whole periods, a motion that is not harmonic,
        stated and detected frequencies that disagree.
    ParseError : force and motion histories of different lengths or time bases.
    """
    if motion not in DOFS:
        raise FitError(f"unknown motion '{motion}'", hint=f"use one of {', '.join(DOFS)}")
    if nondim not in ("prime", "bis", "none"):
        raise FitError(f"unknown nondimensional system '{nondim}'", hint="prime, bis or none")
    paths = [paths] if isinstance(paths, (str, Path)) else list(paths)
    n = len(paths)
    if n == 0:
        raise FitError("no force history given")
    min_periods = max(int(min_periods), 2)

    def per_run(v, what):
        if v is None or np.isscalar(v):
            return [v] * n
        v = list(v)
        if len(v) != n:
            raise FitError(f"{len(v)} {what} values for {n} runs")
        return v

    amps = per_run(amplitude, "amplitude")
    freqs = per_run(frequency, "frequency")
    mpaths = per_run(None, "") if motion_paths is None else per_run(list(motion_paths),
                                                                   "motion path")
    if frequency is not None and frequency_unit not in ("Hz", "rad/s"):
        raise FitError("a frequency was given without its unit",
                       hint="state frequency_unit='Hz' or 'rad/s' (seed 001 Table 8 uses Hz)")
    note = nondim_factors("heave", "heave", nondim, rho, length, speed, bis_mass, g)[1]
    runs = []
    for path, mpath, a_given, f_given in zip(paths, mpaths, amps, freqs):
        runs.append(_one_run(str(path), None if mpath is None else str(mpath), motion,
                             motion_column, forces, a_given, f_given, frequency_unit, trim,
                             trim_periods, min_periods, body_mass, restoring_stiffness, rho,
                             length, speed, nondim, bis_mass, g, units))
    return PmmResult(motion, tuple(runs), nondim, note, rho, length, speed, float(body_mass),
                     float(restoring_stiffness))


def _one_run(path, mpath, motion, motion_column, forces, a_given, f_given, f_unit, trim,
             trim_periods, min_periods, body_mass, stiffness, rho, length, speed, nondim,
             bis_mass, g, units) -> PmmRun:
    table = registry.read(path, units=units) if units is not None else registry.read(path)
    t = _time_column(table, path)
    mcol, mtable = None, table
    if mpath is not None:
        mtable = registry.read(mpath, units=units) if units is not None else registry.read(mpath)
        tm = _time_column(mtable, mpath)
        if len(tm) != len(t):
            raise ParseError(f"the motion history has {len(tm)} rows and the force history "
                             f"{len(t)}: different lengths", mpath, mtable.header_line,
                             hint=f"export both on the same time steps as {path}")
        step = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
        bad = np.flatnonzero(np.abs(tm - t) > TIME_TOLERANCE * step)
        if len(bad):
            i = int(bad[0])
            raise ParseError(f"time {tm[i]:g} s differs from the force history's {t[i]:g} s: "
                             "different time bases", mpath, mtable.line_of_row(i),
                             hint="resample both histories onto one time base")
    if len(t) < MIN_SAMPLES:
        raise FitError(f"{len(t)} time step(s); a forced-oscillation history needs at least "
                       f"{MIN_SAMPLES}", path, table.line_of_row(len(t) - 1) if len(t)
                       else table.header_line, hint="export the whole history")
    _require_finite(t, table, path, "time")
    mcol = _motion_column(mtable, motion, motion_column, mpath or path)
    xi = None
    if mcol is not None:
        xi = mcol.si(mpath or path, _MOTION_DIMENSIONS)
        _require_finite(xi, mtable, mpath or path, f"motion '{mcol.name}'")
    omega_given = None
    if f_given is not None:
        omega_given = float(f_given) * (2 * np.pi if f_unit == "Hz" else 1.0)
        if omega_given <= 0:
            raise FitError(f"frequency {f_given} {f_unit} is not positive", path)
    if xi is None and (a_given is None or omega_given is None):
        raise FitError("the history has no motion column and the amplitude and frequency "
                       "were not both given", path, table.header_line,
                       hint=f"add the {motion} motion column, or give amplitude and frequency")

    motion_resid = None
    phase = 0.0
    if xi is not None:
        omega_det = detect_omega(t, xi) if omega_given is None else omega_given
        if omega_given is not None:      # a stated frequency in the wrong unit, caught here
            seen = detect_omega(t, xi)
            if abs(seen - omega_given) > 0.02 * omega_given:
                raise FitError(f"the stated frequency {f_given:g} {f_unit} "
                               f"({omega_given:.4g} rad/s) and the motion's {seen:.4g} rad/s "
                               "disagree by more than 2 %", mpath or path, mtable.header_line,
                               hint="check the unit (Hz or rad/s) or leave the frequency "
                                    "to be detected")
        tr = trim if trim is not None else trim_periods * 2 * np.pi / omega_det
        keep, _ = whole_periods(t, omega_det, tr, path, table.line_of_row(0), min_periods)
        if omega_given is None:          # refine on the settled part only
            omega_det = detect_omega(t[keep], xi[keep])
        coef, _, resid = harmonic_fit(t[keep], xi[keep], omega_det)
        amp_det = float(np.hypot(coef[1], coef[2]))
        if amp_det <= 0:
            raise FitError("the motion has zero amplitude", mpath or path)
        motion_resid = float(np.sqrt(np.mean(resid ** 2)) / amp_det)
        if motion_resid > HARMONIC_TOLERANCE:
            raise FitError(f"the motion is not harmonic: a sine of {omega_det:.4g} rad/s leaves "
                           f"{100 * motion_resid:.1f} % of its amplitude (RMS) unexplained, "
                           f"more than {100 * HARMONIC_TOLERANCE:g} %", mpath or path,
                           mtable.line_of_row(int(keep[0])),
                           hint="check the motion column; only pure harmonic motion is reduced")
        phase = float(np.arctan2(coef[2], coef[1]))   # a sin(θ) + b cos(θ) = A sin(θ + φ)
        if omega_given is not None:
            omega = omega_given
        else:
            omega = omega_det
        amp = amp_det if a_given is None else float(a_given)
        if a_given is not None and abs(amp_det - amp) > 0.05 * abs(amp):
            raise FitError(f"the stated amplitude {amp:g} and the motion's {amp_det:.4g} "
                           "disagree by more than 5 %", mpath or path, mtable.header_line)
        a_src = "detected" if a_given is None else "given"
        f_src = "detected" if omega_given is None else "given"
    else:
        omega, amp, a_src, f_src = omega_given, float(a_given), "given", "given"
    if amp <= 0:
        raise FitError(f"amplitude {amp:g} is not positive", path)
    tr = trim if trim is not None else trim_periods * 2 * np.pi / omega
    keep, periods = whole_periods(t, omega, tr, path, table.line_of_row(0), min_periods)

    coefs = []
    for dof, col in _force_columns(table, forces, path):
        f = col.si(path, FORCE_DIMENSIONS)
        _require_finite(f[keep], table, path, f"force '{col.name}'", keep)
        c, s, resid = harmonic_fit(t[keep], f[keep], omega, phase)
        rms = float(np.sqrt(np.mean(resid ** 2)))
        hf = HarmonicFit(float(c[0]), float(c[1]), float(c[2]), tuple(float(v) for v in s),
                         rms, rms / max(float(np.hypot(c[1], c[2])), 1e-300), len(keep),
                         periods, float(t[keep[0]]), float(t[keep[-1]]))
        same = dof == motion
        inertia = body_mass if same else 0.0
        stiff = stiffness if same else 0.0
        ma = (c[1] + stiff * amp) / (amp * omega ** 2) - inertia
        ma_s = s[1] / (amp * omega ** 2)
        d = -c[2] / (amp * omega)
        d_s = s[2] / (amp * omega)
        F, v = FORCE_LETTER[dof], VELOCITY_LETTER[motion]
        sname = {f"{F}_{v}dot": float(-ma), f"{F}_{v}": float(-d)}
        factors, _ = nondim_factors(dof, motion, nondim, rho, length, speed, bis_mass, g)
        nd = None
        if factors is not None:
            nd = {f"{F}_{v}dot": float(-ma / factors["acceleration"]),
                  f"{F}_{v}": float(-d / factors["velocity"])}
        coefs.append(Coefficient(dof, float(ma), float(ma_s), float(d), float(d_s), sname, nd,
                                 hf))
    return PmmRun(path, file_sha256(path), mpath, float(amp), float(omega), phase, a_src, f_src,
                  motion_resid, tuple(coefs))
