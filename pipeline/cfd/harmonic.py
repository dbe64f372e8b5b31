"""Harmonic least squares over whole periods: the fit behind the PMM reduction.

``y ≈ c₀ + c_s·sin(ωt + φ) + c_c·cos(ωt + φ)`` by linear least squares, the motion's
frequency from an FFT peak refined on the fit's residual, and the window of the last whole
periods after a start-up transient (seed 001, Li et al. 2024, §3.6.2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvmodel.parsers.errors import FitError


@dataclass(frozen=True)
class HarmonicFit:
    """F = F₀ + F_s sin θ + F_c cos θ over whole periods, with 1σ uncertainties."""
    mean: float
    in_phase: float               # F_s
    quadrature: float             # F_c
    std: tuple[float, float, float]
    residual_rms: float
    relative_residual: float      # residual RMS / √(F_s² + F_c²)
    n_points: int
    periods: int
    t_start: float
    t_end: float


def harmonic_fit(t: np.ndarray, y: np.ndarray, omega: float, phase: float = 0.0
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least squares y ≈ c₀ + c_s sin θ + c_c cos θ; returns (coef, 1σ, residual)."""
    th = omega * t + phase
    A = np.column_stack([np.ones_like(t), np.sin(th), np.cos(th)])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    dof = max(len(t) - 3, 1)
    # pinv: a degenerate history (every sample at one phase) must reach the caller's checks
    # of the amplitude and residual, not end in a singular-matrix error
    cov = float(resid @ resid) / dof * np.linalg.pinv(A.T @ A)
    return coef, np.sqrt(np.diag(cov)), resid


def detect_omega(t: np.ndarray, y: np.ndarray) -> float:
    """The motion's angular frequency: FFT peak, refined by minimising the fit's SSE."""
    from scipy.optimize import minimize_scalar
    dt = float(np.median(np.diff(t)))
    n = len(y)
    pad = 8 * n
    spec = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(n), pad))
    freqs = np.fft.rfftfreq(pad, dt)
    k = int(np.argmax(spec[1:]) + 1)
    w0 = 2 * np.pi * freqs[k]
    dw = 2 * np.pi / (n * dt)
    res = minimize_scalar(lambda w: float(np.sum(harmonic_fit(t, y, w)[2] ** 2)),
                          bounds=(max(w0 - dw, 1e-9), w0 + dw), method="bounded",
                          options={"xatol": 1e-10 * w0})
    return float(res.x)


def whole_periods(t: np.ndarray, omega: float, trim: float, path: str, line: int,
                  min_periods: int) -> tuple[np.ndarray, int]:
    """Rows of the last whole periods after ``trim`` seconds; refuses too few periods."""
    period = 2 * np.pi / omega
    start = t[0] + trim
    span = t[-1] - start
    periods = int(np.floor(span / period + 1e-9))
    if periods < min_periods:
        raise FitError(f"only {max(span, 0) / period:.2f} periods of motion after trimming "
                       f"{trim:g} s (period {period:.4g} s); at least {min_periods} whole "
                       "periods are needed", path, line,
                       hint="run the simulation longer, or trim less of the start-up")
    t0 = t[-1] - periods * period
    keep = np.flatnonzero(t >= t0 - 1e-9 * period)
    return keep, periods
