"""Output-error refinement of a trajectory identification, with honest covariance.

The fit minimises Σ (ν_sim − ν_log)²/σ² over windows of the logs,
where ν_sim replays the logged τ (:mod:`replay`) and is compared with each velocity at its
own logged sample times.  Besides θ (:mod:`regressors`) the fit estimates two kinds of
nuisance parameters, because holding them at measured values makes the intervals lie:

* **each window's initial velocity** ν_0 (one per window and excited DOF).  Starting from
  the smoothed measurement instead puts its error (≈ σ/√(filter points), decaying over a
  time constant m/D) into every window, correlated with the inertia and damping, and the
  fit would attribute it to them;
* **one time offset per sensor clock** δ_c (channels with identical time stamps share a
  clock: a DVL's u v w, an IMU's p q r): the velocity logged at t is taken as ν(t − δ_c),
  τ's clock being the reference.  A DVL stamped 5 ms late otherwise biases every inertia
  by ≈ δ/T (0.4 % at T = 1.2 s), several standard errors for a 10-minute log.

The Jacobian is sparse (a window's ν_0 moves only that window's samples): θ columns by
forward differences (one extra model each), ν_0 columns by one perturbed model per DOF for
all windows at once (windows are independent), δ columns analytically (−ν̇_sim at the
sample).  The minimisation is Levenberg–Marquardt on the normal equations
(:func:`levenberg_marquardt`): JᵀJ is small and dense (parameters: hundreds) although J has
hundreds of thousands of rows; ``scipy.optimize.least_squares`` on the same problem needs a
sparse iterative solver (LSMR) whose inexact steps took 50 iterations and more to converge.

Weights: the fit runs twice, first with σ_i from the smoothed log, then with σ_i = the
residual RMS of DOF i from the first fit (a DVL interpolated onto the grid hides most of its
noise from the smoothing filter, so the first σ_i can be far off).

Covariance: the sandwich A⁻¹ B A⁻¹ over all parameters, A = JᵀJ of the weighted residuals,
B = Jᵀ diag(v) J with v the measured variance of each row's weighted residual times κ_i,
the integrated autocorrelation of DOF i's residuals (:func:`kappa`); the marginal block of
θ and δ accounts for the estimated ν_0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from auvmodel.pipeline.experiments.regressors import N_DYN, full_vector
from auvmodel.pipeline.experiments.replay import pad_windows, replay

MAX_OFFSET = 0.25          # [s] bound of a clock's time offset


@dataclass(frozen=True)
class OutputErrorResult:
    theta: np.ndarray
    covariance: np.ndarray                  # of θ (the nuisance parameters marginalised)
    offsets: tuple[tuple[tuple[int, ...], float, float], ...]   # (DOFs, δ [s], stderr [s])
    rms: np.ndarray                         # (6,) residual RMS per DOF
    kappa: np.ndarray                       # (6,)
    n_windows: int
    nfev: int


def kappa(residuals: np.ndarray, max_lag: int = 250) -> float:
    """Integrated autocorrelation 1 + 2 Σ w_k ρ_k of a residual series, Bartlett weights
    w_k = 1 − k/(L + 1) up to L = ``max_lag`` (Newey & West 1987)."""
    r = residuals - residuals.mean()
    n = r.size
    if n < 4 or not np.any(r):
        return 1.0
    f = np.fft.rfft(r, 2 * n)
    lag = min(max_lag, n // 10)
    acf = np.fft.irfft(f * np.conj(f))[:lag + 1]
    rho = acf[1:] / acf[0]
    w = 1.0 - np.arange(1, lag + 1) / (lag + 1.0)
    return float(max(1.0, 1.0 + 2.0 * np.sum(w * rho)))


def levenberg_marquardt(fun, jac, x0, lower, upper, max_iter=30, tol=1e-2, r0=None,
                        on_iteration=None):
    """Minimise ‖fun(x)‖² within [lower, upper] by Levenberg–Marquardt on the normal
    equations (Marquardt's diagonal scaling; steps projected onto the bounds).  The
    parameters are few (hundreds) and the residuals many, so JᵀJ is small and dense while J
    stays sparse; a nearly linear problem like this one converges in a handful of steps.
    Stops after a step that moved every parameter by less than ``tol`` × its standard error
    (√ of (JᵀJ)⁻¹'s diagonal, the residuals being in units of the noise): Gauss–Newton
    converges quadratically, so the next step would change nothing the intervals could
    show.  ``r0``: the residuals at ``x0`` if known; ``on_iteration(cost)`` is told after
    each accepted step (progress).  Returns x, its residuals, the last Jacobian (at most
    ``tol`` standard errors from x) and the number of evaluations."""
    x = np.clip(x0, lower, upper)
    r = fun(x) if r0 is None else r0
    cost, lam, n_eval = float(r @ r), 1e-4, int(r0 is None)
    jm = None
    for _ in range(max_iter):
        jm = jac(x)
        a = (jm.T @ jm).toarray()
        g = jm.T @ r
        d = np.maximum(np.diag(a), 1e-12 * max(np.max(np.diag(a)), 1e-300))
        for _ in range(12):
            try:
                step = np.linalg.solve(a + lam * np.diag(d), -g)
            except np.linalg.LinAlgError:
                step = np.linalg.lstsq(a + lam * np.diag(d), -g, rcond=None)[0]
            x_new = np.clip(x + step, lower, upper)
            r_new = fun(x_new)
            n_eval += 1
            c_new = float(r_new @ r_new)
            if c_new <= cost:
                break
            lam *= 10.0
        else:
            return x, r, jm, n_eval          # no step lowers the cost: a minimum
        se = np.sqrt(np.abs(np.diag(np.linalg.pinv(a))))
        small = np.all(np.abs(x_new - x) <= tol * se)
        x, r, cost, lam = x_new, r_new, c_new, max(lam / 10.0, 1e-12)
        if on_iteration is not None:
            on_iteration(cost)
        if small:
            break
    return x, r, jm, n_eval


def clocks(samples, active: list[int]) -> list[tuple[int, ...]]:
    """Active DOFs grouped by identical sample times (one sensor clock each)."""
    groups: list[list[int]] = []
    for j in active:
        for g in groups:
            a, b = samples[g[0]][0], samples[j][0]
            if a.size == b.size and np.array_equal(a, b):
                g.append(j)
                break
        else:
            groups.append([j])
    return [tuple(g) for g in groups]


def step_mean(values: np.ndarray) -> np.ndarray:
    """The mean of a sampled quantity over each grid step, (v_k + v_k+1)/2 (the last row
    kept): holding g(η_k) over the step instead would lag the restoring force by half a
    step — a negative damping of stiffness × dt/2."""
    out = values.copy()
    out[:-1] = 0.5 * (values[:-1] + values[1:])
    return out


def step_slope(values: np.ndarray) -> np.ndarray:
    """v_k+1 − v_k over each grid step (0 for the last row): with :func:`step_mean`, the
    sampled quantity as a line over the step (the replay's ``slope``)."""
    out = np.zeros_like(values)
    out[:-1] = values[1:] - values[:-1]
    return out


def _stack(wins_all, active):
    """Padded τ, restoring bases, initial states, and per DOF the samples' (window, time from
    the window's start, last usable fractional index, value)."""
    taus, slopes, bases, b_slopes, nu0s = [], [], [], [], []
    picks = {j: ([], [], [], []) for j in active}
    w_base = 0
    for s, wins, nu_s, basis in wins_all:
        taus.append(pad_windows(s.tau_step, wins)[0])
        slope = np.zeros_like(s.tau_step) if s.tau_slope is None else s.tau_slope
        slopes.append(pad_windows(slope, wins)[0])
        bases.append(pad_windows(step_mean(basis), wins)[0])
        b_slopes.append(pad_windows(step_slope(basis), wins)[0])
        nu0s.append(nu_s[[a for a, _ in wins]])
        for j in active:
            ts, ys = s.samples[j]
            for w, (a, b) in enumerate(wins):
                sel = (ts >= s.t[a]) & (ts <= s.t[b - 1])
                for lst, val in zip(picks[j], (np.full(sel.sum(), w_base + w), ts[sel] - s.t[a],
                                               np.full(sel.sum(), b - a - 1.0), ys[sel])):
                    lst.append(val)
        w_base += len(wins)
    n_l = max(t.shape[1] for t in taus)

    def pad(arrs):
        return np.concatenate([np.concatenate(
            [x, np.repeat(x[:, -1:], n_l - x.shape[1], 1)], 1) for x in arrs])

    return (pad(taus), pad(slopes), pad(bases), pad(b_slopes), np.concatenate(nu0s),
            {j: tuple(np.concatenate(x) for x in v) for j, v in picks.items()})


def output_error(wins_all, theta0, cols, active, noise, estimate_offsets=True,
                 max_iter=30, tick=None) -> OutputErrorResult:
    """Refine θ (module docstring).  ``wins_all``: per log (series, windows, smoothed ν,
    restoring basis (n, 6, 3)); ``cols``: the θ slots fitted; ``noise``: (6,) σ per DOF;
    ``tick(note)``: told after each iteration (progress)."""
    dt = wins_all[0][0].dt
    tau, tau_slope, basis, basis_slope, nu0_init, pk = _stack(wins_all, active)
    n_w, n_a, p = tau.shape[0], len(active), len(cols)
    clk = clocks(wins_all[0][0].samples, active) if estimate_offsets else []
    clock_of = {j: c for c, g in enumerate(clk) for j in g}
    n_c = len(clk)
    free = np.zeros(6)
    free[active] = 1.0
    rcols = [k - N_DYN for k in cols if k >= N_DYN]
    moving = bool(rcols) and bool(np.any(basis_slope[..., rcols]))   # attitude logged
    sizes = [pk[j][0].size for j in active]
    starts = np.r_[0, np.cumsum(sizes)]

    def unpack(x):
        nu0 = np.zeros((n_w, 6))
        nu0[:, active] = x[p + n_c:].reshape(n_w, n_a)
        return x[:p], x[p:p + n_c], nu0

    def sim(thetas, nu0s):
        full = full_vector(np.asarray(thetas), cols)
        tau_m, slope_m = tau, tau_slope
        if rcols:
            # τ_eff = τ − g(η) of each model's restoring coefficients
            coef = full[:, N_DYN:][:, rcols]
            tau_m = tau[None] - np.einsum("wlik,pk->pwli", basis[..., rcols], coef)
            if moving:
                slope_m = tau_slope[None] - np.einsum("wlik,pk->pwli",
                                                      basis_slope[..., rcols], coef)
        with np.errstate(over="ignore", invalid="ignore"):     # a diverging trial step
            return replay(full[:, :6], full[:, 6:12], full[:, 12:N_DYN], tau_m, nu0s, dt,
                          free=free, slope=slope_m)

    def sample(pred, delta):
        """Per active DOF: (P, n_j) prediction at the samples, and its time derivative."""
        vals, slopes = [], []
        for j in active:
            w, tr, lim, _ = pk[j]
            d = delta[clock_of[j]] if j in clock_of else 0.0
            f = np.clip((tr - d) / dt, 0.0, lim)
            i = np.minimum(np.floor(f).astype(int), (lim - 1).astype(int))
            fr = f - i
            a, b = pred[:, w, i, j], pred[:, w, i + 1, j]
            vals.append(a * (1 - fr) + b * fr)
            slopes.append((b - a) / dt)
        return vals, slopes

    sd = np.array(noise, float)            # the residuals' weights 1/σ_j (re-set below)

    def residuals(vals):
        return np.concatenate([(v - pk[j][3]) / sd[j] for v, j in zip(vals, active)],
                              axis=-1)

    def clean(r):
        # a trial step into a mass too small for the grid step diverges: a large finite
        # residual sends the trust region back instead of stopping the fit
        return np.nan_to_num(r, nan=1e6, posinf=1e6, neginf=-1e6)

    def fun(x):
        th, delta, nu0 = unpack(x)
        return clean(residuals(sample(sim([th], nu0[None]), delta)[0])[0])

    win_of_row = np.concatenate([pk[j][0] for j in active])
    n_rows = win_of_row.size

    def jac(x):
        th, delta, nu0 = unpack(x)
        h = 1e-6 * np.maximum(np.abs(th), 1e-3)
        h0 = 1e-6 * np.maximum(noise[active], 1e-3)
        thetas = [th] + [th + h[k] * np.eye(p)[k] for k in range(p)] + [th] * n_a
        nu0s = np.repeat(nu0[None], 1 + p + n_a, axis=0)
        for a_i, j in enumerate(active):
            nu0s[1 + p + a_i, :, j] += h0[a_i]
        vals, slopes = sample(sim(thetas, nu0s), delta)
        r = clean(residuals(vals))
        dense = ((r[1:1 + p] - r[0]) / h[:, None]).T                 # (rows, p)
        d0 = (r[1 + p:] - r[0]) / h0[:, None]                        # (n_a, rows)
        rows, cols_, data = [], [], []
        for c, g in enumerate(clk):
            for j in g:
                a_i = active.index(j)
                sl = slice(starts[a_i], starts[a_i + 1])
                rows.append(np.arange(sl.start, sl.stop))
                cols_.append(np.full(sizes[a_i], p + c))
                data.append(-clean(slopes[a_i][0]) / sd[j])
        for a_i in range(n_a):
            rows.append(np.arange(n_rows))
            cols_.append(p + n_c + win_of_row * n_a + a_i)
            data.append(d0[a_i])
        sp = sparse.coo_matrix((np.concatenate(data), (np.concatenate(rows),
                                                       np.concatenate(cols_))),
                               shape=(n_rows, p + n_c + n_w * n_a)).tocsr()
        return sparse.hstack([sparse.csr_matrix(dense), sp[:, p:]]).tocsr()

    is_mass = np.array([k < 6 for k in cols])
    th0 = np.asarray(theta0, float)
    # an unexcited inertia can come out of equation error ≤ 0; start it from 1 instead
    th0 = np.where(is_mass & (th0 <= 1e-6), 1.0, np.where(np.array(cols) < N_DYN,
                                                         np.maximum(th0, 1e-6), th0))
    x0 = np.r_[th0, np.zeros(n_c), nu0_init[:, active].ravel()]
    lower = np.r_[np.where(is_mass, 1e-9, np.where(np.array(cols) < N_DYN, 0.0, -np.inf)),
                  np.full(n_c, -MAX_OFFSET), np.full(n_w * n_a, -np.inf)]
    upper = np.r_[np.full(p, np.inf), np.full(n_c, MAX_OFFSET), np.full(n_w * n_a, np.inf)]
    def told(pass_name):
        if tick is None:
            return None
        return lambda cost: tick(f"output error, {pass_name}: cost {cost:.6g}")
    # a coarse first pass: its weights are rough anyway
    x, r, _, n_eval = levenberg_marquardt(fun, jac, x0, lower, upper, max_iter, tol=1.0,
                                          on_iteration=told("coarse pass"))
    # the σ_j estimated from the smoothed log weigh the DOFs only roughly (a DVL
    # interpolated onto the grid hides its noise from the filter): re-weigh with the
    # residual RMS of this fit and continue from it
    rows_of = [slice(starts[a_i], starts[a_i + 1]) for a_i in range(n_a)]
    e_all = [r[sl] * sd[j] for sl, j in zip(rows_of, active)]
    sd[active] = [max(float(np.std(e)), 1e-12) for e in e_all]
    r = np.concatenate([e / sd[j] for e, j in zip(e_all, active)])
    x, r, j_last, more = levenberg_marquardt(fun, jac, x, lower, upper, max_iter, r0=r,
                                             on_iteration=told("re-weighted pass"))
    n_eval += more
    th, delta, nu0 = unpack(x)
    rms, kap = np.zeros(6), np.ones(6)
    var = np.empty(n_rows)
    for sl, j in zip(rows_of, active):
        e = r[sl] * sd[j]
        ts = pk[j][1]
        step = float(np.median(np.diff(ts)[np.diff(ts) > 0])) if ts.size > 2 else dt
        rms[j], kap[j] = float(e.std()), kappa(e, int(round(5.0 / step)))
        var[sl] = (rms[j] / sd[j]) ** 2 * kap[j]
    # sandwich A⁻¹ B A⁻¹: A = JᵀJ of the weighted residuals, B = Jᵀ diag(var) J with each
    # row's variance as measured (and κ for its correlation); equal to (JᵀJ)⁻¹ when the
    # weights are right, still right when they are not
    a_inv = np.linalg.pinv((j_last.T @ j_last).toarray())
    b = (j_last.T @ (sparse.diags(var) @ j_last)).toarray()
    cov_all = a_inv @ b @ a_inv
    cov = cov_all[:p, :p]
    offs = tuple((g, float(delta[c]), float(np.sqrt(max(cov_all[p + c, p + c], 0.0))))
                 for c, g in enumerate(clk))
    return OutputErrorResult(th, cov, offs, rms, kap, n_w, n_eval)
