"""A free-running log on one time base: resampling rules, gaps, segments and derivatives.

Rules (stated once, used by identification and validation alike):

* the grid is uniform at ``rate`` [Hz] (default: the fastest velocity channel's median
  rate), from the latest channel start (moved to the fastest velocity channel's next
  sample, so that its samples fall on grid points) to the earliest channel end; time
  starts at 0;
* velocities and attitude are interpolated linearly between their own samples (a DVL at
  10 Hz is not held as a staircase: that would delay it by half a sample);
* τ is held from each sample on (zero-order hold), as a thruster command is applied; the
  replay takes over each grid step the line with that held τ's impulse and first moment
  (:func:`step_moments`), so a command switching between grid points acts when it did;
* a gap — a channel step longer than ``gap_factor`` (default 5) times its median step —
  splits the log into segments; samples inside a gap are not used.

Derivatives are Savitzky–Golay (Savitzky & Golay 1964; ``scipy.signal.savgol_filter``),
polynomial order 3 over a window of ``window`` seconds (default 0.5 s, odd number of grid
points), which smooths the DVL/IMU noise before differentiation.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.signal import savgol_filter

from auvmodel.parsers.errors import FitError, FitWarning
from auvmodel.parsers.trajectory_log import (ATTITUDE, COMMAND, FORCES, VELOCITIES, Channel,
                                             TrajectoryLog)

SG_ORDER = 3
DEFAULT_WINDOW = 0.5         # [s] Savitzky–Golay window
GAP_FACTOR = 5.0


@dataclass(frozen=True, eq=False)
class Series:
    """One run on a uniform grid: t [s] (from 0), ν (n×6), τ (n×6), attitude or None."""
    path: str
    t: np.ndarray
    nu: np.ndarray
    tau: np.ndarray
    tau_step: np.ndarray                     # mean τ over [t_k, t_k+1) (the replay's input)
    attitude: np.ndarray | None
    segments: tuple[tuple[int, int], ...]    # [start, stop) grid indices without gaps
    dofs_logged: tuple[bool, ...]            # which ν components the log holds
    gaps: tuple[tuple[float, float, str], ...]   # (t0, t1, channel) in log time [s]
    t0: float                                # log time of grid time 0 [s]
    # the velocity samples as logged, per DOF (grid time [s], value) or None: output error
    # compares the prediction with these, not with their interpolation onto the grid
    samples: tuple = ()
    # thruster commands ``cmd:KEY`` held on the grid (as logged; unit in command_units)
    commands: dict = field(default_factory=dict)
    command_units: dict = field(default_factory=dict)
    tau_from: str = "logged"                 # or "commands" (through the spec's thrusters)
    tau_slope: np.ndarray | None = None      # β of τ over each step (:func:`step_moments`)

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])


def _median_step(times: np.ndarray) -> float:
    d = np.diff(times)
    d = d[d > 0]
    return float(np.median(d)) if d.size else np.inf


def resample(log: TrajectoryLog, rate: float | None = None,
             gap_factor: float = GAP_FACTOR) -> Series:
    """The log on a uniform grid (module docstring); gaps reported as :class:`FitWarning`.

    Raises
    ------
    FitError : no velocity or no τ column, or channels that do not overlap in time.
    """
    ch = log.channels
    vel = [k for k in VELOCITIES if k in ch and ch[k].times.size > 1]
    if not vel:
        raise FitError("the log has no body-velocity column (u v w p q r)", log.path,
                       log.header_line)
    if not any(k in ch for k in FORCES):
        raise FitError("the log has no tau column (X Y Z K M N)", log.path, log.header_line,
                       hint="log the applied thrust, or tau after the allocation, or thruster "
                            "commands cmd:KEY with a spec that has the thrusters")
    used = [ch[k] for k in (*vel, *(k for k in FORCES if k in ch))]
    if rate is None:
        rate = 1.0 / min(_median_step(ch[k].times) for k in vel)
    start = max(c.times[0] for c in used)
    # the grid in phase with the fastest velocity channel: its samples fall on grid points,
    # where the prediction needs no interpolation (a quarter-step phase error of linear
    # interpolation biases a fast DOF's inertia by a few standard errors on a long log)
    fastest = ch[min(vel, key=lambda k: _median_step(ch[k].times))].times
    later = fastest[fastest >= start]
    if later.size and later[0] - start < 1.0 / rate:
        start = float(later[0])
    stop = min(c.times[-1] for c in used)
    if stop - start < 10.0 / rate:
        raise FitError("the channels of the log do not overlap in time", log.path,
                       log.header_line, hint="check the clocks of the sensors")
    n = int(np.floor((stop - start) * rate + 1e-9)) + 1
    grid = start + np.arange(n) / rate
    nu = np.zeros((n, 6))
    bad = np.zeros(n, bool)
    gaps = []
    for k, name in enumerate(VELOCITIES):
        if name in vel:
            c = ch[name]
            nu[:, k] = np.interp(grid, c.times, c.values)
            step = _median_step(c.times)
            for i in np.flatnonzero(np.diff(c.times) > gap_factor * step):
                t0, t1 = float(c.times[i]), float(c.times[i + 1])
                gaps.append((t0, t1, name))
                bad |= (grid > t0) & (grid < t1)
    tau, tau_step, tau_slope = np.zeros((n, 6)), np.zeros((n, 6)), np.zeros((n, 6))
    for k, name in enumerate(FORCES):
        if name in ch:
            c = ch[name]
            idx = np.searchsorted(c.times, grid, side="right") - 1
            tau[:, k] = c.values[np.clip(idx, 0, None)]
            tau_step[:, k], tau_slope[:, k] = step_moments(c.times - start, c.values,
                                                           grid - start, 1.0 / rate)
    att = None
    if all(a in ch for a in ("phi", "theta")):
        att = np.zeros((n, 3))
        for k, name in enumerate(("phi", "theta", "psi")):
            if name in ch:
                att[:, k] = np.interp(grid, ch[name].times, ch[name].values)
    for t0, t1, name in gaps:
        warnings.warn(f"{log.path}: {name} has a gap from t = {t0:g} s to {t1:g} s: the "
                      "log is split there", FitWarning, stacklevel=2)
    segs, i = [], 0
    while i < n:
        while i < n and bad[i]:
            i += 1
        j = i
        while j < n and not bad[j]:
            j += 1
        if j - i >= 10:
            segs.append((i, j))
        i = j
    samples = []
    for name in VELOCITIES:
        if name not in vel:
            samples.append(None)
            continue
        c = ch[name]
        tg = c.times - start
        keep = (tg >= 0) & (tg <= grid[-1] - start)
        for t0, t1, _ in gaps:
            keep &= ~((c.times > t0) & (c.times < t1))
        samples.append((tg[keep], c.values[keep]))
    commands = {}
    for name, c in ch.items():
        if name.startswith(COMMAND) and c.times.size:
            idx = np.searchsorted(c.times, grid, side="right") - 1
            commands[name[len(COMMAND):]] = np.where(idx >= 0, c.values[np.clip(idx, 0, None)],
                                                     np.nan)
    return Series(log.path, grid - start, nu, tau, tau_step, att, tuple(segs),
                  tuple(name in vel for name in VELOCITIES), tuple(gaps), float(start),
                  tuple(samples), commands,
                  {k: log.units.get(COMMAND + k, "1") for k in commands}, "logged", tau_slope)


def step_moments(times: np.ndarray, values: np.ndarray, grid: np.ndarray, dt: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Mean μ and slope β of the held τ over each grid step [t_k, t_k + dt): the line
    μ + β (s/dt − 1/2) with the same impulse and first moment as the held τ.

    Commands switch between grid points.  Holding τ(t_k) would shift every switch by up to
    a step; its mean alone (the impulse) still starts the response up to half a step early
    — for a roll time constant of 0.5 s at 50 Hz that biases the inertia by a few standard
    errors of a 10-minute log.  The matched line (β = 12 (m₁ − μ/2), m₁ the first moment
    / dt²) puts the switch where it was to second order in dt."""
    knots = np.r_[times, max(times[-1], grid[-1]) + 2 * dt]
    seg = np.diff(knots)
    impulse = np.r_[0.0, np.cumsum(values * seg)]
    moment = np.r_[0.0, np.cumsum(values * (knots[1:] ** 2 - knots[:-1] ** 2) / 2)]
    ends = np.r_[grid, grid[-1] + dt]
    i = np.clip(np.searchsorted(knots, ends, side="right") - 1, 0, values.size - 1)
    before = ends < knots[0]
    part = np.where(before, 0.0, ends - knots[i])
    cum_i = np.where(before, 0.0, impulse[i] + values[i] * part)
    cum_m = np.where(before, 0.0, moment[i] + values[i] * (ends ** 2 - knots[i] ** 2) / 2)
    d_i, d_m = np.diff(cum_i), np.diff(cum_m)
    mean = d_i / dt
    m1 = (d_m - grid * d_i) / dt ** 2
    return mean, 12.0 * (m1 - mean / 2)


def shift_motion(log: TrajectoryLog, offset: float) -> TrajectoryLog:
    """The log with its velocity and attitude stamps moved back by ``offset`` [s]: a sensor
    whose sample stamped t measured the vehicle at t − offset (τ's clock is the reference)."""
    if offset == 0:
        return log
    moved = {n: Channel(n, c.times - offset, c.values, c.lines) if n in VELOCITIES + ATTITUDE
             else c for n, c in log.channels.items()}
    return TrajectoryLog(log.path, moved, log.units, log.header_line, log.format)


def window_points(window: float, dt: float) -> int:
    """Grid points of a Savitzky–Golay window of ``window`` [s]: odd, at least order + 2."""
    n = int(round(window / dt)) | 1
    return max(n, SG_ORDER + 2 | 1)


def smooth(series: Series, window: float = DEFAULT_WINDOW) -> tuple[np.ndarray, np.ndarray]:
    """(ν smoothed, ν̇) per segment by Savitzky–Golay (order 3, ``window`` [s]); rows
    outside every segment are NaN."""
    n = series.nu.shape[0]
    nu_s, nu_d = np.full((n, 6), np.nan), np.full((n, 6), np.nan)
    for a, b in series.segments:
        w = min(window_points(window, series.dt), (b - a) - (1 - (b - a) % 2))
        nu_s[a:b] = savgol_filter(series.nu[a:b], w, SG_ORDER, axis=0)
        nu_d[a:b] = savgol_filter(series.nu[a:b], w, SG_ORDER, deriv=1, delta=series.dt,
                                  axis=0)
    return nu_s, nu_d


def select(series: Series, start: float | None = None, stop: float | None = None) -> Series:
    """The series restricted to grid time [start, stop] [s] (segments clipped)."""
    lo = 0 if start is None else int(np.searchsorted(series.t, start))
    hi = series.t.size if stop is None else int(np.searchsorted(series.t, stop, "right"))
    segs = tuple((max(a, lo) - lo, min(b, hi) - lo) for a, b in series.segments
                 if min(b, hi) - max(a, lo) >= 10)
    if not segs:
        raise FitError(f"{series.path}: nothing left between t = {start} and {stop} s")
    att = None if series.attitude is None else series.attitude[lo:hi]
    t_lo, t_hi = float(series.t[lo]), float(series.t[hi - 1])
    samples = tuple(None if x is None else
                    (x[0][(x[0] >= t_lo) & (x[0] <= t_hi)] - t_lo,
                     x[1][(x[0] >= t_lo) & (x[0] <= t_hi)]) for x in series.samples)
    return Series(series.path, series.t[lo:hi] - t_lo, series.nu[lo:hi],
                  series.tau[lo:hi], series.tau_step[lo:hi], att, segs, series.dofs_logged,
                  series.gaps, series.t0 + t_lo, samples,
                  {k: v[lo:hi] for k, v in series.commands.items()}, series.command_units,
                  series.tau_from, None if series.tau_slope is None
                  else series.tau_slope[lo:hi])


def with_segments(series: Series, segments: list[tuple[int, int]]) -> Series:
    """The series with only the parts of its segments inside ``segments`` (grid indices
    [start, stop)) kept: gaps stay split, pieces under 10 points are dropped."""
    out = []
    for a, b in series.segments:
        for c, d in segments:
            lo, hi = max(a, c), min(b, d)
            if hi - lo >= 10:
                out.append((lo, hi))
    if not out:
        raise FitError(f"{series.path}: no segment left", hint="check --segments")
    return replace(series, segments=tuple(out))


def windows(series: Series, length: float) -> list[tuple[int, int]]:
    """Segments cut into windows of about ``length`` [s] (the last one of a segment takes
    the remainder), each simulated from its own initial state."""
    step = max(int(round(length / series.dt)), 10)
    out = []
    for a, b in series.segments:
        cuts = list(range(a, b, step))
        if len(cuts) > 1 and b - cuts[-1] < step // 2:
            cuts.pop()
        out += [(c, d) for c, d in zip(cuts, cuts[1:] + [b])]
    return out
