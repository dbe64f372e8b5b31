"""Identification of M_ii, D_L, D_Q and the restoring terms from free-running logs.

The model (diagonal M = M_RB + M_A, the coupling through C(ν)ν of that M, the restoring
terms the log excites; Fossen 2021 eq. 7.181; parameters in :mod:`regressors`)::

    m_i ν̇_i + [C(ν)ν]_i + D_L,i ν_i + D_Q,i |ν_i| ν_i + g_i(η) = τ_i

is linear in θ.  Two steps:

1. **equation error**: least squares of that equation on Savitzky–Golay-smoothed ν and
   its derivative (:mod:`log_series`, window stated there).  Fast, but the regressors carry
   the sensor noise, so the estimates are biased (errors in variables: a noisy ν̇ pulls m
   towards zero);
2. **output error** (:mod:`output_error`): from the equation-error estimate, replay the
   logged τ over windows of the log and fit θ, each window's initial velocity and one time
   offset per sensor clock to the velocities at their logged sample times.  Only the
   outputs carry noise, so the bias goes; estimating the initial states and offsets keeps
   their errors out of θ and its intervals.

95 % intervals are ±1.96 σ_θ of the output-error covariance (equation error only: of the
equation-error covariance, with the same residual-correlation factor κ).

A coefficient is *not identifiable* — reported with the reason, never as a number — when
its DOF is not excited (smoothed speed RMS below ``min_excitation`` × the noise), when the
speed range covered (5th to 95th percentile of |ν|) is narrower than ``min_speed_span`` × its
top (D_L and D_Q), or when its 95 % half-width exceeds ``max_relative`` × |value|; the
correlation of D_L and D_Q and the range covered are stated.  A restoring term is reported
with its interval (it may be near zero: no relative test), or stated as held.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from auvmodel.parsers.errors import FitError, FitWarning
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.experiments.log_series import DEFAULT_WINDOW, Series, smooth, windows
from auvmodel.pipeline.experiments.output_error import kappa, output_error
from auvmodel.pipeline.experiments.regressors import (N_DYN, RESTORING, TERMS, name,
                                                      regressors, restoring_basis,
                                                      restoring_columns)

Z95 = 1.959963984540054
ATTITUDE_MOVES = np.radians(1.0)        # φ or θ RMS above which the stiffness is fitted


@dataclass(frozen=True)
class IdentifyOptions:
    """Settings of the identification (none of them is a result)."""
    window: float = DEFAULT_WINDOW          # Savitzky–Golay window [s]
    oe_window: float = 10.0                 # output-error simulation windows [s]
    output_error: bool = True
    estimate_offsets: bool = True           # one time offset per sensor clock
    restoring: bool = True                  # fit the restoring terms the log excites
    min_excitation: float = 5.0             # speed RMS / noise below which a DOF is idle
    max_relative: float = 0.5               # 95 % half-width / |value| above which: refused
    min_speed_span: float = 0.5             # (high − low) / high of |ν| below which D_L and
                                            # D_Q are not told apart
    dofs: tuple[str, ...] | None = None     # restrict to these DOFs


@dataclass(frozen=True)
class Coefficient:
    """One identified coefficient: value and 95 % interval, or None and the reason."""
    value: float | None
    ci95: tuple[float, float] | None
    stderr: float | None
    status: str                             # identified | not-identifiable
    reason: str | None = None


@dataclass(frozen=True)
class DofResult:
    dof: str
    inertia: Coefficient                    # (M_RB + M_A)_ii [kg | kg m^2]
    linear: Coefficient                     # D_L [N s/m | N m s/rad]
    quadratic: Coefficient                  # D_Q [N s²/m² | N m s²]
    speed_range: tuple[float, float]        # |ν| covered (smoothed) [m/s | rad/s]
    rms: float                              # output-error residual RMS
    kappa: float                            # residual autocorrelation inflation
    correlation: float | None               # corr(D_L, D_Q) of the estimate

    @property
    def damping_identified(self) -> bool:
        return self.linear.status == self.quadratic.status == "identified"


@dataclass(frozen=True)
class TimeOffset:
    """A sensor clock's offset to τ's: the velocity logged at t is ν(t − offset)."""
    channels: tuple[str, ...]
    value: float                            # [s]
    stderr: float                           # [s]


@dataclass(frozen=True)
class Identification:
    """The result: per DOF coefficients, both steps' estimates, diagnostics."""
    dofs: dict[str, DofResult]
    idle: dict[str, str]                    # DOF → why it was not identified at all
    names: tuple[str, ...]                  # parameter names "surge.linear" …
    equation_error: np.ndarray
    output_error: np.ndarray | None
    covariance: np.ndarray
    ee_covariance: np.ndarray
    condition_number: float                 # of the scaled equation-error regressors
    n_samples: int
    duration: float                         # [s]
    window: float                           # Savitzky–Golay window [s]
    noise: dict[str, float] = field(default_factory=dict)   # estimated ν noise per DOF
    restoring: dict[str, Coefficient] = field(default_factory=dict)   # RESTORING names
    held: tuple[str, ...] = ()              # restoring terms not estimated, and why
    offsets: tuple[TimeOffset, ...] = ()    # estimated sensor-clock offsets
    n_windows: int = 0
    # per log: (path, ((t_start, t_stop) [s] of each segment used, in grid time))
    segments: tuple = ()


def identify(series: list[Series], opts: IdentifyOptions = IdentifyOptions(),
             tick=None) -> Identification:
    """Identify the model of the module docstring from one or more resampled logs.
    ``tick(note)``, if given, is told as each step ends (progress: the output-error fit of
    a long log takes minutes).

    Raises
    ------
    FitError : no DOF of the logs is excited.
    """
    nus, nuds, taus, raws, bases, wins_all = [], [], [], [], [], []
    moves = {"roll": True, "pitch": True}
    for s in series:
        nu_s, nu_d = smooth(s, opts.window)
        basis = restoring_basis(s.attitude, s.t.size)
        ok = np.isfinite(nu_s[:, 0])
        nus.append(nu_s[ok]); nuds.append(nu_d[ok]); taus.append(s.tau[ok])
        raws.append(s.nu[ok]); bases.append(basis[ok])
        wins_all.append((s, windows(s, opts.oe_window), nu_s, basis))
        att_rms = (np.zeros(3) if s.attitude is None
                   else np.sqrt(np.mean(s.attitude[ok] ** 2, axis=0)))
        moves["roll"] &= bool(att_rms[0] > ATTITUDE_MOVES)
        moves["pitch"] &= bool(att_rms[1] > ATTITUDE_MOVES)
    nu, nu_d, tau, raw, basis = (np.concatenate(a) for a in (nus, nuds, taus, raws, bases))
    logged = np.logical_and.reduce([np.array(s.dofs_logged) for s in series])
    noise = np.std(raw - nu, axis=0) + 1e-12
    rms = np.sqrt(np.mean(nu ** 2, axis=0))
    idle, active = {}, []
    for j, dof in enumerate(DOFS):
        if opts.dofs is not None and dof not in opts.dofs:
            idle[dof] = "not asked for"
        elif not logged[j]:
            idle[dof] = "not in the log"
        elif rms[j] < opts.min_excitation * noise[j]:
            idle[dof] = (f"not excited: speed RMS {rms[j]:.3g} is below {opts.min_excitation:g}"
                         f" x the noise {noise[j]:.3g}")
        else:
            active.append(j)
    if not active:
        raise FitError(f"{series[0].path}: no DOF of the log is excited",
                       hint="log runs with thrust in the DOFs to identify")
    rcols, held = (restoring_columns(active, moves) if opts.restoring
                   else ([], ["restoring terms not estimated (asked): taken as 0"]))
    cols = sorted(k for j in active for k in (j, 6 + j, 12 + j)) + rcols
    names = tuple(name(k) for k in cols)
    a = regressors(nu, nu_d, active, basis)[:, active][:, :, cols]      # (n, eq, p)
    y = tau[:, active]
    with np.errstate(invalid="ignore", over="ignore"):
        usable = np.isfinite(a).all() and np.isfinite(y).all()
    if not usable:          # a damaged sample (1e308) overflows the smoothing and products
        raise FitError(f"{series[0].path}: a logged value is beyond any physical value: its "
                       "velocities, accelerations or thrusts overflow",
                       hint="repair or cut the damaged samples")
    # per-equation weights from an unweighted first pass (forces and moments differ in size)
    th0 = np.linalg.lstsq(a.reshape(-1, len(cols)), y.reshape(-1), rcond=None)[0]
    scale = 1.0 / (np.std(y - a @ th0, axis=0) + 1e-12)
    aw = (a * scale[None, :, None]).reshape(-1, len(cols))
    th_ee = np.linalg.lstsq(aw, (y * scale).reshape(-1), rcond=None)[0]
    res_ee = y - a @ th_ee
    lag = int(round(5.0 / series[0].dt))
    kap = np.array([kappa(res_ee[:, i], lag) for i in range(len(active))])
    sig = np.std(res_ee, axis=0)
    aj = (a / (sig * np.sqrt(kap))[None, :, None]).reshape(-1, len(cols))
    cov_ee = np.linalg.pinv(aj.T @ aj)
    colnorm = np.linalg.norm(aw, axis=0)
    cond = float(np.linalg.cond(aw / np.where(colnorm > 0, colnorm, 1.0)))
    theta, cov, fit_rms, fit_kappa = th_ee, cov_ee, np.zeros(6), np.ones(6)
    offsets, n_windows = (), 0
    if tick is not None:
        tick(f"equation error: {len(cols)} parameters from {nu.shape[0]} samples")
    if opts.output_error:
        oe = output_error(wins_all, th_ee, cols, active, noise, opts.estimate_offsets,
                          tick=tick)
        theta, cov, fit_rms, fit_kappa, n_windows = (oe.theta, oe.covariance, oe.rms,
                                                     oe.kappa, oe.n_windows)
        offsets = tuple(TimeOffset(tuple("uvwpqr"[j] for j in g), v, se)
                        for g, v, se in oe.offsets)
    else:
        fit_rms[active], fit_kappa[active] = sig, kap
    results = _dof_results(theta, cov, cols, active, np.abs(nu), fit_rms, fit_kappa, opts)
    restoring = {}
    for k in rcols:
        i = cols.index(k)
        se = float(np.sqrt(max(cov[i, i], 0.0)))
        restoring[RESTORING[k - N_DYN]] = Coefficient(
            float(theta[i]), (float(theta[i] - Z95 * se), float(theta[i] + Z95 * se)), se,
            "identified")
    for dof, why in idle.items():
        if why != "not asked for":
            warnings.warn(f"{dof}: not identifiable from the log ({why})", FitWarning,
                          stacklevel=2)
    dt = series[0].dt
    return Identification(results, idle, names, th_ee, theta if opts.output_error else None,
                          cov, cov_ee, cond, int(nu.shape[0]), float(nu.shape[0] * dt),
                          opts.window, {d: float(noise[j]) for j, d in enumerate(DOFS)},
                          restoring, tuple(held), offsets, n_windows,
                          tuple((s.path, tuple((float(s.t[a]), float(s.t[b - 1]))
                                               for a, b in s.segments)) for s in series))


def _dof_results(theta, cov, cols, active, speed, fit_rms, fit_kappa, opts):
    results = {}
    for j in active:
        i_m, i_l, i_q = (cols.index(k) for k in (j, 6 + j, 12 + j))
        coefs = [_coef(theta[i], cov[i, i], opts.max_relative) for i in (i_m, i_l, i_q)]
        corr = float(cov[i_l, i_q] / np.sqrt(cov[i_l, i_l] * cov[i_q, i_q])) \
            if cov[i_l, i_l] > 0 and cov[i_q, i_q] > 0 else None
        lo, hi = (float(np.percentile(speed[:, j], 5)), float(np.percentile(speed[:, j], 95)))
        if hi <= 0 or hi - lo < opts.min_speed_span * hi:
            # over a narrow speed band D_L ν and D_Q |ν|ν are nearly the same regressor:
            # the fit returns a split between them that the data do not determine
            for k in (1, 2):
                coefs[k] = Coefficient(None, None, coefs[k].stderr, "not-identifiable",
                                       f"speed range too narrow to separate D_L from D_Q "
                                       f"((high - low) / high < {opts.min_speed_span:g})")
        for k in range(3):
            # the equation-error step is unbounded: damaged or unexciting data can give a
            # negative inertia or damping, which no physical vehicle has (the output-error
            # step bounds them at zero); it is not identified, and says why
            c = coefs[k]
            if c.status == "identified" and c.value < 0:
                coefs[k] = Coefficient(None, None, c.stderr, "not-identifiable",
                                       f"the estimate {c.value:.3g} (95 % interval "
                                       f"{c.ci95[0]:.3g} to {c.ci95[1]:.3g}) is negative, "
                                       "which is not physical")
        rho = float("nan") if corr is None else corr
        for k in (1, 2):
            if coefs[k].status != "identified":
                coefs[k] = Coefficient(None, None, coefs[k].stderr, coefs[k].status,
                                       f"{coefs[k].reason}; corr(D_L, D_Q) = {rho:.3f} over "
                                       f"|speed| {lo:.3g} to {hi:.3g}")
        results[DOFS[j]] = DofResult(DOFS[j], *coefs, (lo, hi), float(fit_rms[j]),
                                     float(fit_kappa[j]), corr)
        for term, c in zip(TERMS, coefs):
            if c.status != "identified":
                warnings.warn(f"{DOFS[j]} {term}: not identifiable from the log ({c.reason})",
                              FitWarning, stacklevel=3)
    return results


def _coef(value: float, var: float, max_relative: float) -> Coefficient:
    se = float(np.sqrt(max(var, 0.0)))
    half = Z95 * se
    if not np.isfinite(half) or half > max_relative * abs(value):
        return Coefficient(None, None, se, "not-identifiable",
                           f"95 % half-width {half:.3g} exceeds {max_relative:g} x |{value:.3g}|")
    return Coefficient(float(value), (float(value - half), float(value + half)), se,
                       "identified")


__all__ = ["TERMS", "RESTORING", "IdentifyOptions", "Coefficient", "DofResult", "TimeOffset",
           "Identification", "identify", "kappa"]
