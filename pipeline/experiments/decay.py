"""Free-decay tests (seed 002 §IV): one marker track + rig file → added mass and damping of
the scale model.  Combining runs, similitude scale-up and seed 002 Table 9 are
:mod:`auvmodel.pipeline.experiments.decay_runs`.

Angle (cfd_exports.md §4.3): pendulum θ = atan2(x − x_p, ±(y_p − y)), + when the track's y
points up; torsion rig (camera above, looking down) ψ = ∓atan2(y − y_p, x − x_p), positive
clockwise seen from above (Fossen yaw, z down).  NaN frames are dropped, never
interpolated; t = frame / frame_rate (the measured rate of the setup, not the file's t).

Rig terms (the pendulum of seed 002 Fig. 14), g and ρ explicit::

    I = I_rod,pivot + I_model,G + m·l_G²
    K = m·g·l_G − ρ·g·∇·l_B + m_rod·g·l_rod,G − ρ·g·∇_rod·l_rod,G

and l = l_B, pivot → centre of buoyancy (the volume centroid, where added mass is taken).
The fit itself is :mod:`auvmodel.pipeline.experiments.decay_fit`.

Coupling: the model also rotates as it swings, so a pendulum identifies
A_ii·l² + 2·s·A_ij·l + A_jj (s = +1 surge–pitch, −1 sway–roll, +1 heave–pitch with the
model pitched 90° nose up), divided by l²: either that is reported as A_ii ("neglected") or
panel-code values of A_ij and A_jj at model scale are subtracted ("subtracted").

KC = U_max·T_d/D, U_max = l·max|θ̇| of the fitted motion (torsion: D/2·max|ψ̇|), D the
equivalent-sphere diameter (6∇/π)^(1/3) of the model unless a length is given.
"""
from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from typing import Literal, Mapping

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.decay_setup import DecaySetup
from auvmodel.parsers.errors import AssumptionWarning, FitError
from auvmodel.parsers.plausibility import check_not_negative
from auvmodel.parsers.records import DOFS
from auvmodel.parsers.tracks import Track

from auvmodel.pipeline.experiments.decay_fit import (MIN_POINTS, CrossCheck, Damping, DecayWarning,
                                                     OdeFit, RigTerms, cross_check, fit_ode)

G_STANDARD = 9.80665                        # [m/s²]
CLEARANCE_FACTOR = 2.0                      # warn below this many model sizes D
COUPLED = {"surge": ("A15", "A55", +1), "sway": ("A24", "A44", -1),
           "heave": ("A35", "A55", +1)}
Coupling = Literal["neglected", "subtracted"]


@dataclass(frozen=True, eq=False)
class DecayAngle:
    """θ(t) of one track: t [s], theta [rad], the frames and file lines used."""
    t: np.ndarray
    theta: np.ndarray
    frames: np.ndarray
    lines: np.ndarray
    pivot: tuple[float, float]               # [track units]
    radius: float                            # marker distance from the pivot [m]
    y_up: bool
    path: str
    assumptions: tuple[str, ...] = ()
    rejected: tuple[dict, ...] = ()          # samples dropped as outliers (reject_outliers)

    def __post_init__(self):
        for name in ("t", "theta", "frames", "lines"):
            arr = np.array(getattr(self, name), copy=True)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


def _fit_circle(x, y) -> tuple[float, float]:
    """Centre of the least-squares circle through the points (Kasa's algebraic fit)."""
    a = np.column_stack([x, y, np.ones_like(x)])
    c = np.linalg.lstsq(a, x * x + y * y, rcond=None)[0]
    return float(c[0] / 2), float(c[1] / 2)


OUTLIER_NEIGHBOURS = 2          # samples each side the local cubic passes through
OUTLIER_SIGMAS = 10.0           # robust standard deviations of the local residuals ...
OUTLIER_SPAN = 0.05             # ... and this share of the swing: both must be exceeded
OUTLIER_SHARE = 0.02            # more outliers than this share of the track: refused


def _local_residual(t, theta, keep, k, w=OUTLIER_NEIGHBOURS) -> tuple[float, float]:
    """θ_k minus the cubic through the 2·w nearest kept samples around k (``w`` each
    side, all on one side at the ends of the record), and the noise gain of that
    prediction, sqrt(1 + Σ weights²): how much larger the residual of a clean sample is
    than the noise of one sample (about 1.4 inside the record, 8 at its ends)."""
    idx = np.flatnonzero(keep)
    idx = idx[idx != k]
    pos = np.searchsorted(idx, k)
    lo, hi = max(pos - w, 0), min(pos + w, len(idx))
    lo, hi = max(min(lo, hi - 2 * w), 0), min(max(hi, lo + 2 * w), len(idx))
    near = idx[lo:hi]
    dt = (t[near] - t[k]) / max(float(np.ptp(t[near])), 1e-12)
    weights = np.linalg.pinv(np.vander(dt, 4, increasing=True))[0]
    return float(theta[k] - weights @ theta[near]), float(np.sqrt(1.0 + weights @ weights))


def reject_outliers(t, theta) -> tuple[np.ndarray, list[int], float]:
    """Isolated samples that jump away from their neighbours (a tracker glitch: the marker
    lost, a reflection clicked, the mirror point picked).

    Each sample is compared with the cubic through its nearest neighbours in time; it is
    an outlier when its residual exceeds both OUTLIER_SIGMAS robust standard deviations
    (1.4826·MAD of the residuals, each divided by its noise gain) and OUTLIER_SPAN of the
    5–95 % range of θ.  The second bound keeps the rule away from real motion: a sampled
    swing departs from such a cubic by under 2 % of its range down to ten samples per
    period, fewer than any decay fit could use.  The worst sample is removed first and
    its neighbours re-tested, so one glitch never condemns the samples next to it.
    Returns (kept mask, removed indices, the span bound [rad])."""
    t, theta = np.asarray(t, float), np.asarray(theta, float)
    n = len(theta)
    keep = np.ones(n, bool)
    if n < 6 * OUTLIER_NEIGHBOURS:
        return keep, [], float("inf")
    resid, gain = np.array([_local_residual(t, theta, keep, k) for k in range(n)]).T
    normal = resid / gain
    sigma = 1.4826 * float(np.median(np.abs(normal - np.median(normal))))
    lo, hi = np.percentile(theta, [5, 95])
    span_bound = OUTLIER_SPAN * float(hi - lo)
    removed: list[int] = []
    while True:
        score = np.where(keep & (np.abs(resid) > span_bound), np.abs(normal), -1.0)
        k = int(np.argmax(score))
        if score[k] <= OUTLIER_SIGMAS * sigma:
            break
        keep[k] = False
        removed.append(k)
        if len(removed) > max(1, int(OUTLIER_SHARE * n)):
            break
        near = np.flatnonzero(keep)
        pos = np.searchsorted(near, k)
        for j in near[max(pos - 2 * OUTLIER_NEIGHBOURS, 0):pos + 2 * OUTLIER_NEIGHBOURS]:
            resid[j], gain[j] = _local_residual(t, theta, keep, j)
            normal[j] = resid[j] / gain[j]
    return keep, sorted(removed), span_bound


def decay_angle(track: Track, setup: DecaySetup) -> DecayAngle:
    """θ(t) [rad] of ``track`` with the pivot, scale and y convention of ``setup``."""
    ok = track.finite
    if int(ok.sum()) < MIN_POINTS:
        n = int(ok.sum())
        what = "no finite point (every x, y is NaN or empty)" if n == 0 else \
            f"only {n} finite point{'s' if n != 1 else ''}"
        raise FitError(f"track '{track.name}' has {what}; a free-decay fit needs at least "
                       f"{MIN_POINTS}", track.path, track.header_line,
                       hint="digitise the marker in more frames (two periods or more)")
    x, y = track.x[ok], track.y[ok]
    notes = []
    y_up = setup.y_up if setup.y_up is not None else track.y_up
    pivot = setup.pivot
    if pivot is None:
        pivot = _fit_circle(x, y)
        notes.append(f"no pivot in the setup: the centre of the circle fitted to the marker "
                     f"path, ({pivot[0]:.6g}, {pivot[1]:.6g}) track units")
    if y_up is None:
        if setup.rig == "pendulum":
            y_up = bool(np.median(pivot[1] - y) > 0)
            notes.append(f"y axis {'up' if y_up else 'down'}: inferred from the marker "
                         "hanging below the pivot")
        else:
            y_up = False
            notes.append("y axis assumed down (image rows); only the sign of yaw depends "
                         "on it")
    sy = 1.0 if y_up else -1.0
    if setup.rig == "pendulum":
        theta = np.arctan2(x - pivot[0], sy * (pivot[1] - y))
    else:
        theta = np.unwrap(-sy * np.arctan2(y - pivot[1], x - pivot[0]))
    mpu = setup.scale.metres_per_unit if setup.scale is not None else track.unit_factor
    if mpu is None:
        mpu = 1.0
        notes.append("no scale in the setup and no unit in the track: metres assumed "
                     "(the angle does not depend on it)")
    radius = float(np.median(np.hypot(x - pivot[0], y - pivot[1])) * mpu)
    t, frames, lines = track.frames[ok] / setup.frame_rate, track.frames[ok], track.lines[ok]
    keep, removed, threshold = reject_outliers(t, theta)
    if len(removed) > max(1, int(OUTLIER_SHARE * len(theta))):
        at = ", ".join(f"{track.path}:{int(lines[k])}" for k in removed[:5])
        raise FitError(f"track '{track.name}' has more than {len(removed) - 1} samples that "
                       f"jump away from their neighbours by more than {threshold:.3g} rad "
                       f"({at}{', ...' if len(removed) > 5 else ''}); a free-decay fit of it "
                       "would not be sound", track.path, int(lines[removed[0]]),
                       hint="re-track the marker in those frames or delete them (empty "
                            "cells are dropped)")
    rejected = tuple({"at": f"{_display(track.path)}:{int(lines[k])}",
                      "frame": float(frames[k]), "theta": float(theta[k])} for k in removed)
    for k in removed:
        notes.append(f"line {int(lines[k])} (frame {frames[k]:g}) dropped as an outlier: "
                     f"θ = {theta[k]:.4g} rad jumps away from its neighbours (more than "
                     f"{threshold:.3g} rad from the local fit)")
    for n in notes:
        warnings.warn(f"{track.path}: {n}", AssumptionWarning, stacklevel=2)
    return DecayAngle(t[keep], theta[keep], frames[keep], lines[keep],
                      (float(pivot[0]), float(pivot[1])), radius, bool(y_up), track.path,
                      tuple(notes), rejected)


def rig_terms(setup: DecaySetup, g: float = G_STANDARD) -> tuple[RigTerms, tuple[str, ...]]:
    """I, K and l of the decay equation from the setup (module docstring), and the
    assumptions made for values the setup does not give."""
    m, notes = setup.model, []
    where = f"{setup.path}:{setup.lines.get('model', '')}"
    if setup.rig == "torsion":
        inertia = m.inertia
        if inertia is None:
            raise FitError("a torsion rig needs model.inertia about the spin axis [kg m²]",
                           setup.path, setup.lines.get("model"))
        if setup.rod is not None and setup.rod.inertia is not None:
            inertia += setup.rod.inertia
        return RigTerms(inertia, setup.spring_constant, 1.0, "torsion"), ()
    rod = setup.rod
    if m.displaced_volume is None:
        raise FitError("model.displaced_volume is needed for the buoyancy moment",
                       setup.path, setup.lines.get("model"),
                       hint="give model.displaced_volume [m^3] and model.cb_from_pivot [m]")
    l_g = m.cg_from_pivot
    if l_g is None:
        l_g = rod.length
        notes.append(f"model CG taken at the rod end, {l_g:g} m from the pivot")
    l_b = m.cb_from_pivot
    if l_b is None:
        l_b = l_g
        notes.append("model CB taken at its CG")
    i_model = m.inertia
    if i_model is None:
        i_model = 0.0
        notes.append("model inertia about its CG not given: a point mass")
    i_rod = rod.inertia
    if i_rod is None:
        i_rod = rod.mass * rod.length ** 2 / 3
        notes.append("rod inertia about the pivot taken as m·L²/3 (uniform rod)")
    l_rod = rod.cg_from_pivot
    if l_rod is None:
        l_rod = rod.length / 2
        notes.append("rod CG taken at mid-length")
    v_rod = rod.displaced_volume or 0.0
    if rod.displaced_volume is None:
        notes.append("rod buoyancy neglected (rod.displaced_volume not given)")
    inertia = i_rod + i_model + m.mass * l_g ** 2
    restoring = (m.mass * g * l_g - setup.rho * g * m.displaced_volume * l_b
                 + rod.mass * g * l_rod - setup.rho * g * v_rod * l_rod)
    if restoring <= 0:
        raise FitError(f"the rig has no restoring moment (K = {restoring:.4g} N m/rad): the "
                       "buoyancy moment exceeds the weight moment", setup.path,
                       setup.lines.get("model"), hint="check masses, volume and distances")
    for n in notes:
        warnings.warn(f"{where}: {n}", AssumptionWarning, stacklevel=2)
    return RigTerms(inertia, restoring, l_b, "pendulum"), tuple(notes)


def characteristic_length(setup: DecaySetup) -> float | None:
    """D: the equivalent-sphere diameter (6∇/π)^(1/3) of the model [m], None without ∇."""
    v = setup.model.displaced_volume
    return None if v is None else (6 * v / math.pi) ** (1 / 3)


def tank_check(setup: DecaySetup, size: float | None,
               factor: float = CLEARANCE_FACTOR) -> tuple[str, ...]:
    """Warn (DecayWarning) when a tank clearance is below ``factor``·D: walls and the free
    surface raise the added mass (seed 002's tank is 0.3 × 0.2 × 0.3 m)."""
    tank, notes = setup.tank, []
    if tank is None:
        return ("tank not described: wall and free-surface effects not checked",)
    if size is None:
        return ("model size unknown: tank clearances not checked",)
    where = f"{setup.path}:{setup.lines.get('tank', '')}"
    doubts = [f"{name} clearance {c:g} m" for name, c in tank.clearances.items()
              if c < factor * size]
    dims = [d for d in (tank.length, tank.width, tank.depth) if d is not None]
    if not tank.clearances and dims and min(dims) < (2 * factor + 1) * size:
        doubts.append(f"smallest tank dimension {min(dims):g} m")
    if not any(k in tank.clearances for k in ("surface", "free_surface", "top")):
        notes.append("free-surface clearance not given")
    if doubts:
        msg = (f"{', '.join(doubts)} below {factor:g}·D = {factor * size:.3g} m (D = "
               f"{size:.3g} m): walls and the free surface raise the identified added mass")
        warnings.warn(f"{where}: {msg}", DecayWarning, stacklevel=3)
        notes.append(msg)
    return tuple(notes)


@dataclass(frozen=True)
class Estimate:
    """A value with its standard error and 95 % interval; state fitted|dropped|excluded."""
    value: float
    unit: str
    stderr: float | None = None
    ci95: tuple[float, float] | None = None
    state: str = "fitted"

    def block(self) -> dict:
        out = {"value": float(self.value), "unit": self.unit, "state": self.state}
        if self.stderr is not None and np.isfinite(self.stderr):
            out["stderr"] = float(self.stderr)
            out["ci95"] = [float(v) for v in self.ci95]
        return out


def rig_units(rig: str) -> tuple[str, str, str]:
    """Units of added mass, linear and quadratic damping for a pendulum or torsion rig."""
    return (("kg", "N s/m", "N s^2/m^2") if rig == "pendulum" else
            ("kg m^2", "N m s/rad", "N m s^2/rad^2"))


@dataclass(frozen=True, eq=False)
class DecayRun:
    """One decay record analysed: the fit, the cross-checks and the statements."""
    dof: str
    rig: str
    added_mass: Estimate                     # A_ii (or the coupled sum / l², see coupling)
    damping_linear: Estimate                 # model scale
    damping_quadratic: Estimate
    offset: float                            # θ_eq [rad]
    rms: float                               # [rad]
    period: float                            # T_d from the zero crossings [s]
    period_stderr: float | None
    log_decrement: float | None
    zeta: float | None                       # from δ
    zeta_fit: float                          # b₁l²/(2·√(K·J)), linear part only
    amplitude: float                         # start amplitude [rad]
    u_max: float                             # [m/s] or [rad·m/s] (torsion: at D/2)
    kc: float | None
    size: float | None                       # D [m]
    rho: float                               # the tank water [kg/m^3]
    coupling: dict
    rig_terms: RigTerms
    angle: DecayAngle
    fit: OdeFit
    check: CrossCheck
    assumptions: tuple[str, ...]
    inputs: tuple[dict, ...]

    def isclose(self, other: "DecayRun", rtol: float = 1e-9) -> bool:
        return (self.dof == other.dof and np.allclose(self.fit.values, other.fit.values,
                                                      rtol=rtol, atol=0.0))

    def summary(self) -> dict:
        return {"file": _display(self.angle.path), "added_mass": float(self.added_mass.value),
                "stderr": finite_or_none(self.added_mass.stderr), "damping_linear":
                float(self.damping_linear.value), "damping_quadratic":
                float(self.damping_quadratic.value), "rms": self.rms,
                "period": self.period, "zeta": self.zeta, "amplitude": self.amplitude,
                "u_max": self.u_max, "kc": self.kc, "n_points": self.fit.n_points,
                **({"rejected_samples": list(self.angle.rejected)} if self.angle.rejected
                   else {})}


def finite_or_none(v):
    """A finite value as float, else None (for YAML blocks)."""
    return None if v is None or not np.isfinite(v) else float(v)


def _display(path: str) -> str:
    from auvmodel.pipeline.core.provenance import display_path
    return display_path(path)


def _inputs(*items) -> tuple[dict, ...]:
    """Provenance; a record built in memory (no file behind it) has sha256 None."""
    from auvmodel.pipeline.core.provenance import InputFile
    return tuple({"path": _display(p), "sha256": InputFile.of(p, r).sha256 if
                  os.path.isfile(p) else None, "read_as": r} for p, r in items)


def analyse_decay(setup: DecaySetup, track: Track | None = None, *,
                  damping: Damping = "both", coupling: Coupling = "neglected",
                  coupling_values: Mapping[str, float] | None = None,
                  size: float | None = None, g: float = G_STANDARD,
                  clearance_factor: float = CLEARANCE_FACTOR) -> DecayRun:
    """Fit one decay record.

    Parameters
    ----------
    setup : the rig file (parsers/decay_setup.py).
    track : the marker track; by default the setup's ``track`` file and name.
    damping : ``both`` | ``linear`` | ``quadratic`` terms of the decay equation.
    coupling : ``neglected`` (report (A_ii·l² + 2·s·A_ij·l + A_jj)/l² as A_ii) or
        ``subtracted``, with ``coupling_values`` {A_ij name: value, A_jj name: value} at
        model scale [kg·m, kg·m²], e.g. {"A15": ..., "A55": ...} for surge.
    size : D for KC and the tank check [m]; default the equivalent-sphere diameter.
    g : gravity [m/s²], recorded in the block.
    """
    if track is None:
        if setup.track_file is None:
            raise FitError("the setup names no track file and none was given", setup.path,
                           hint="add 'track: {file: ...}' to the setup")
        track = registry.read(setup.track_file, format=setup.track_format,
                              families=("track",)).track(setup.track_name)
    rig, notes = rig_terms(setup, g)
    angle = decay_angle(track, setup)
    check = cross_check(angle.t - angle.t[0], angle.theta)
    fit = fit_ode(angle.t, angle.theta, rig, damping, check, track.path, track.header_line)
    size = characteristic_length(setup) if size is None else size
    notes = notes + angle.assumptions + tank_check(setup, size, clearance_factor)
    v, se, ci = fit.values, fit.stderr, fit.ci95
    units = rig_units(setup.rig)
    coupling_block, shift = _coupling(setup, rig, coupling, coupling_values)
    est = [Estimate(float(v[k]) - (shift if k == 0 else 0.0), units[k], finite_or_none(se[k]),
                    None if not np.isfinite(se[k]) else
                    (float(ci[k, 0]) - (shift if k == 0 else 0.0),
                     float(ci[k, 1]) - (shift if k == 0 else 0.0)), fit.state[k])
           for k in range(3)]
    j = rig.inertia + v[0] * rig.length ** 2
    if j <= rig.inertia:
        what = "mass" if rig.kind == "pendulum" else "inertia"
        why = (f"the observed period {check.period:.4g} s needs J = {j:.4g} kg m², less than "
               f"the dry inertia {rig.inertia:.4g} kg m²")
        check_not_negative(v[0], f"{setup.dof} added {what} of the free decay [{units[0]}]",
                           track.path, hint=f"{why}: check the setup's inertia, masses and "
                                            "distances, the frame rate and the track")
        notes += (f"negative added {what} {v[0]:.4g} {units[0]}: {why}; kept "
                  "(--allow-negative)",)
    zeta_fit = float(v[1] * rig.length ** 2 / (2 * math.sqrt(rig.restoring * j))) if j > 0 \
        else float("nan")
    u_max = fit.u_max if rig.kind == "pendulum" else fit.u_max * (size or 0.0) / 2
    kc = u_max * check.period / size if size else None
    inputs = _inputs((setup.path, setup.format), (track.path, track.format))
    return DecayRun(setup.dof, setup.rig, *est, float(v[5]), fit.rms, float(check.period),
                    finite_or_none(check.period_stderr), check.log_decrement, check.zeta,
                    zeta_fit, fit.amplitude, float(u_max), kc, size, setup.rho, coupling_block,
                    rig, angle, fit, check, tuple(notes), inputs)


def _coupling(setup, rig, coupling, values) -> tuple[dict, float]:
    if rig.kind == "torsion":
        return {"assumption": "pure rotation about the spring axis",
                "identified": f"A{DOFS.index(setup.dof) + 1}{DOFS.index(setup.dof) + 1} "
                              "about the spin axis"}, 0.0
    i = DOFS.index(setup.dof) + 1
    cross, rot, s = COUPLED[setup.dof]
    l = rig.length
    sign = "+" if s > 0 else "-"
    block = {"assumption": coupling, "length": l,
             "identified": f"(A{i}{i}·l² {sign} 2·{cross}·l + {rot}) / l², l = {l:g} m "
                           "(pivot → centre of buoyancy)"}
    if setup.dof == "heave":
        block["orientation"] = "model pitched 90° nose up (its z axis along the swing)"
    if coupling == "neglected":
        block["note"] = f"{cross} and {rot} neglected: the value is an upper estimate of " \
                        f"A{i}{i} when they are positive"
        return block, 0.0
    if not values or cross not in values or rot not in values:
        raise FitError(f"coupling 'subtracted' needs {cross} and {rot} at model scale",
                       setup.path, hint=f"give coupling_values={{'{cross}': ..., '{rot}': ...}}")
    shift = (2 * s * values[cross] * l + values[rot]) / l ** 2
    block["subtracted"] = {cross: float(values[cross]), rot: float(values[rot]),
                           "shift": float(shift)}
    return block, float(shift)
