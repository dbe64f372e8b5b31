"""Frequency responses, bandwidths, PID loop margins and closed-loop stability of many
linear plants at once (the sampled plants of an uncertainty study).

A plant is (A, B) of shape (12, 12, N) and (12, 6, N) (sample index last, as
:func:`auvmodel.pipeline.vehicle.ensemble.linearise` gives them); a SISO channel is an input
column and a state row.  H(jω) = c (jωI − A)⁻¹ b is solved directly (no eigen-decomposition:
the position integrators make A defective).

Loop margins follow python-control's ``stability_margins`` (same definitions, so the nominal
can be checked against it): the gain margin at the phase crossover (∠L = −180°, L real and
negative) whose |log GM| is smallest, the phase margin at the gain crossover (|L| = 1) whose
|PM| is smallest.  Crossovers are bracketed on a log-spaced grid and refined by bisection on
each sample's own response; a crossover outside the grid is not seen.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_GRID = np.logspace(-3, 3, 200)           # [rad/s]; crossovers are refined off-grid


def responses(a: np.ndarray, b: np.ndarray, pairs, w: np.ndarray,
              chunk: int = 16) -> dict:
    """H(jω) of each channel (out, inp) in ``pairs`` for every plant and frequency:
    ``{(out, inp): (N, F) complex}``.  One solve per plant and frequency serves every input
    (the right-hand side is all of B), so asking for more channels costs almost nothing."""
    pairs = list(pairs)
    n = a.shape[-1]
    at = np.moveaxis(a, -1, 0)                          # (N, 12, 12)
    bt = np.moveaxis(b, -1, 0)                          # (N, 12, 6)
    eye = np.eye(a.shape[0])
    outs = np.array([o for o, _ in pairs])
    ins = np.array([i for _, i in pairs])
    h = np.empty((len(pairs), n, len(w)), complex)
    for s in range(0, len(w), chunk):
        ws = w[s:s + chunk]
        m = 1j * ws[None, :, None, None] * eye - at[:, None]          # (N, F, 12, 12)
        x = np.linalg.solve(m, np.broadcast_to(bt[:, None], m.shape[:-1] + (bt.shape[-1],)))
        h[:, :, s:s + chunk] = np.moveaxis(x[..., outs, ins], -1, 0)
    return {pair: h[k] for k, pair in enumerate(pairs)}


def response(a: np.ndarray, b: np.ndarray, out: int, inp: int, w: np.ndarray) -> np.ndarray:
    """H(jω) of channel ``inp`` → ``out`` for every plant and frequency, (N, F) complex."""
    return responses(a, b, [(out, inp)], w)[(out, inp)]


def _at(a, b, out, inp, w_n):
    """H(jω_n) with one frequency per plant (N,)."""
    at = np.moveaxis(a, -1, 0)
    m = 1j * w_n[:, None, None] * np.eye(a.shape[0]) - at
    return np.linalg.solve(m, np.moveaxis(b[:, inp], -1, 0)[..., None])[:, out, 0]


def bandwidth(h: np.ndarray, w: np.ndarray) -> np.ndarray:
    """First frequency [rad/s] where |H| falls 3 dB below its value at the lowest grid
    frequency (the low-frequency gain); NaN when it never does on the grid, 0 when the
    response has no flat low-frequency gain (an integrator), (N,)."""
    mag = np.abs(h)
    # an integrator (no linear damping at the operating point) has no low-frequency gain to
    # fall from: its corner frequency d/m is 0, the limit of a first-order plant as d → 0
    flat = mag[:, 1] > 0.99 * mag[:, 0]
    below = mag < mag[:, :1] / np.sqrt(2.0)
    k = np.argmax(below, axis=1)
    ok = below[np.arange(len(k)), k]
    k = np.maximum(k, 1)
    lo, hi = mag[np.arange(len(k)), k - 1], mag[np.arange(len(k)), k]
    target = mag[:, 0] / np.sqrt(2.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        f = (np.log(lo) - np.log(target)) / (np.log(lo) - np.log(hi))
    out = np.exp(np.log(w[k - 1]) + f * (np.log(w[k]) - np.log(w[k - 1])))
    return np.where(flat, np.where(ok, out, np.nan), 0.0)


@dataclass(frozen=True)
class Pid:
    """C(s) = K_p + K_i/s + K_d s/(T_f s + 1), negative feedback of one DOF's position or
    angle η_k [N/m, N/(m s), N s/m or the rotational units]."""
    kp: float
    ki: float = 0.0
    kd: float = 0.0
    tf: float = 0.01                     # derivative filter time constant [s]

    def at(self, w: np.ndarray) -> np.ndarray:
        s = 1j * np.asarray(w, float)
        return self.kp + self.ki / s + self.kd * s / (self.tf * s + 1.0)


@dataclass(frozen=True, eq=False)
class Margins:
    """Per plant: gain margin (ratio), phase margin [deg], their crossover frequencies
    [rad/s] (inf / NaN when there is no crossover), and closed-loop stability."""
    gm: np.ndarray
    pm: np.ndarray
    w_pc: np.ndarray
    w_gc: np.ndarray
    stable: np.ndarray


def _refine(f, lo, hi, iters=60):
    """Bisection in log ω of a sign change of f between lo and hi (arrays)."""
    flo = f(lo)
    for _ in range(iters):
        mid = np.sqrt(lo * hi)
        fm = f(mid)
        left = np.sign(fm) == np.sign(flo)
        lo = np.where(left, mid, lo)
        flo = np.where(left, fm, flo)
        hi = np.where(left, hi, mid)
    return np.sqrt(lo * hi)


def loop_margins(a, b, dof: int, pid: Pid, w: np.ndarray = DEFAULT_GRID,
                 p: np.ndarray | None = None) -> Margins:
    """Margins of L = C·P, P the channel τ_dof → η_dof, for every plant (see module doc);
    ``p`` is that channel's response on ``w`` when already computed."""
    n = a.shape[-1]
    p = response(a, b, dof, dof, w) if p is None else p
    lw = pid.at(w)[None, :] * p
    gm, pm = np.full(n, np.inf), np.full(n, np.inf)
    w_pc, w_gc = np.full(n, np.nan), np.full(n, np.nan)

    def loop(idx):
        return lambda x: pid.at(x) * _at(a[..., idx], b[..., idx], dof, dof, x)

    # gain crossovers: log|L| changes sign
    g = np.log(np.abs(lw))
    si, fi = np.nonzero(np.diff(np.sign(g), axis=1) != 0)
    if len(si):
        f = loop(si)
        wc = _refine(lambda x: np.log(np.abs(f(x))), w[fi], w[fi + 1])
        pmk = np.remainder(np.angle(f(wc), deg=True), 360.0) - 180.0
        for s, val, wv in zip(si, pmk, wc):
            if abs(val) < abs(pm[s]):
                pm[s], w_gc[s] = val, wv
    # phase crossovers: Im L changes sign where Re L < 0
    im = lw.imag
    si, fi = np.nonzero((np.diff(np.sign(im), axis=1) != 0)
                        & (lw.real[:, :-1] < 0) & (lw.real[:, 1:] < 0))
    if len(si):
        f = loop(si)
        wp = _refine(lambda x: f(x).imag, w[fi], w[fi + 1])
        val = f(wp)
        with np.errstate(divide="ignore"):
            gmk = 1.0 / np.abs(val)
        for s, gv, wv, re in zip(si, gmk, wp, val.real):
            if re <= 0 and abs(np.log(gv)) < abs(np.log(gm[s])):
                gm[s], w_pc[s] = gv, wv
    return Margins(gm, pm, w_pc, w_gc, closed_loop_stable(a, b, dof, pid))


def closed_loop_matrix(a, b, dof: int, pid: Pid) -> np.ndarray:
    """A of the closed loop, (14, 14, N): plant, integrator z (ż = y) and the derivative
    filter f (ḟ = (y − f)/T_f); u = −(K_p y + K_i z + K_d (y − f)/T_f), y = η_dof."""
    n = a.shape[-1]
    nx = a.shape[0]
    bk = b[:, dof]                                            # (12, N)
    c = np.zeros(nx)
    c[dof] = 1.0
    kd = pid.kd / pid.tf
    acl = np.zeros((nx + 2, nx + 2, n))
    acl[:nx, :nx] = a - bk[:, None, :] * ((pid.kp + kd) * c)[None, :, None]
    acl[:nx, nx] = -pid.ki * bk
    acl[:nx, nx + 1] = kd * bk
    acl[nx, :nx] = c[:, None]
    acl[nx + 1, :nx] = c[:, None] / pid.tf
    acl[nx + 1, nx + 1] = -1.0 / pid.tf
    return acl


def closed_loop_stable(a, b, dof: int, pid: Pid, tol: float = 1e-7) -> np.ndarray:
    """Whether every closed-loop pole the loop can see lies in the open left half-plane.

    Poles of modes the loop neither drives nor sees (the other DOFs' position integrators,
    an undamped roll the yaw loop does not excite) stay where they are whatever the
    controller; they are recognised by the PBH test (a mode at λ is uncontrollable if
    [A − λI, b] loses rank, unobservable if [A − λI; c] does) and left out, so that the
    answer is about this loop."""
    acl = np.moveaxis(closed_loop_matrix(a, b, dof, pid), -1, 0)
    lam = np.linalg.eigvals(acl)                               # (N, 14)
    at = np.moveaxis(a, -1, 0)
    bt = np.moveaxis(b[:, dof], -1, 0)
    nx = a.shape[0]
    scale = 1.0 + np.abs(at).max(axis=(1, 2))
    stable = np.ones(len(lam), bool)
    bad_s, bad_k = np.nonzero(lam.real >= -tol * scale[:, None])
    if len(bad_s) == 0:
        return stable
    m = at[bad_s] - lam[bad_s, bad_k][:, None, None] * np.eye(nx)      # (P, 12, 12)
    ctrb = np.linalg.svd(np.concatenate([m, bt[bad_s][:, :, None]], axis=2),
                         compute_uv=False)[:, -1]
    row = np.broadcast_to(np.eye(nx)[dof], (len(bad_s), 1, nx))
    obs = np.linalg.svd(np.concatenate([m, row], axis=1), compute_uv=False)[:, -1]
    seen = (ctrb > 1e-6 * scale[bad_s]) & (obs > 1e-6 * scale[bad_s])
    stable[bad_s[seen]] = False
    return stable
