"""Synthetic free-running logs from a known 6-DOF model, for tests, benchmarks and users.

The truth is the model of :mod:`identification` (diagonal M, C(ν)ν of that M, diagonal D_L
and D_Q, neutral trim; optionally roll and pitch stiffness, with φ and θ integrated and
logged), integrated by RK4 at 100 Hz under piecewise-constant τ steps of random level and
length in every excited DOF at once (optionally a joystick-like stretch).  It is then sampled as the sensors
would: IMU rates p q r at ``imu_rate`` (default 50 Hz), DVL velocities u v w at
``dvl_rate`` (default 10 Hz), τ at ``command_rate`` (default 20 Hz), each with Gaussian noise,
the DVL stamped ``dvl_offset`` (default 5 ms) late, and the log clock starting at ``t0``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvmodel.pipeline.experiments.replay import replay

TRUTH_DT = 0.01             # [s] integration step of the truth (RK4: errors ~1e-8)


@dataclass(frozen=True, eq=False)
class KnownModel:
    """Diagonal M [kg | kg m^2], D_L [N s/m | N m s/rad], D_Q [N s²/m² | N m s²], and the
    τ amplitude of each DOF's steps [N | N m] (0: the DOF is never excited)."""
    mass: np.ndarray
    linear: np.ndarray
    quadratic: np.ndarray
    amplitude: np.ndarray


# A small ROV of the 10–20 kg class, total (rigid-body + added) inertia
ROV = KnownModel(np.array([26.0, 33.0, 35.0, 0.50, 0.60, 0.60]),
                 np.array([4.0, 6.0, 8.0, 0.30, 0.40, 0.50]),
                 np.array([18.0, 22.0, 30.0, 0.60, 0.80, 0.70]),
                 np.array([30.0, 25.0, 30.0, 0.6, 0.8, 0.8]))


@dataclass(frozen=True, eq=False)
class SyntheticLog:
    """The sampled channels: name → (log times [s], values SI); and the truth ν at 100 Hz."""
    channels: dict
    truth_t: np.ndarray
    truth_nu: np.ndarray


def steps(duration: float, amplitude: np.ndarray, rng: np.random.Generator,
          hold=(2.0, 8.0), narrow: dict[int, tuple[float, float]] | None = None):
    """Piecewise-constant τ(t): per DOF, levels uniform in ±amplitude held 2–8 s.
    ``narrow`` gives DOF → (low, high) fractions of the amplitude for a one-sided, narrow
    speed range (the case where D_L and D_Q cannot be told apart)."""
    n = int(round(duration / TRUTH_DT)) + 1
    tau = np.zeros((n, 6))
    for j in range(6):
        if amplitude[j] == 0:
            continue
        t = 0.0
        while t < duration:
            d = rng.uniform(*hold)
            a, b = int(t / TRUTH_DT), min(int((t + d) / TRUTH_DT), n)
            if narrow and j in narrow:
                level = rng.uniform(*narrow[j]) * amplitude[j]
            else:
                level = rng.uniform(-1, 1) * amplitude[j]
            tau[a:b, j] = level
            t += d
    return tau


def synthesize(model: KnownModel = ROV, duration: float = 300.0, seed: int = 0,
               imu_rate: float = 50.0, dvl_rate: float = 10.0, command_rate: float = 20.0,
               imu_noise: float = 0.005, dvl_noise: float = 0.01, dvl_offset: float = 0.005,
               t0: float = 1000.0, narrow=None, manual=None, stiffness=None,
               attitude_noise: float = 0.002) -> SyntheticLog:
    """Simulate the known model and sample it like the sensors (module docstring).

    Noise: ``imu_noise`` [rad/s] and ``dvl_noise`` [m/s] standard deviations; τ exact.
    ``manual``: (t0, t1) [s] of a stretch driven like a joystick (τ changing at every command
    sample) instead of by steps.  ``stiffness``: (W·GM_T, W·GM_L) [N m] — the truth then has
    roll and pitch restoring, integrates φ and θ, and logs them at the IMU rate with
    ``attitude_noise`` [rad]."""
    rng = np.random.default_rng(seed)
    # τ changes only at command instants: build it on the command clock, hold at 100 Hz
    tau = steps(duration, model.amplitude, rng, narrow=narrow)
    if manual is not None:
        # a joystick stretch: τ a smooth random sweep, different at every command sample
        t_m = np.arange(tau.shape[0]) * TRUTH_DT
        sel = (t_m >= manual[0]) & (t_m < manual[1])
        phase = rng.uniform(0, 2 * np.pi, 6)
        tau[sel] = 0.6 * model.amplitude * np.sin(2 * np.pi * t_m[sel, None] / 7.0 + phase)
    per = int(round(1.0 / (command_rate * TRUTH_DT)))
    tau = np.repeat(tau[::per], per, axis=0)[:tau.shape[0]]
    free = (model.amplitude > 0).astype(float)
    if stiffness is None:
        mass = model.mass[None]
        nu = replay(mass, model.linear[None], model.quadratic[None], tau[None],
                    np.zeros((1, 6)), TRUTH_DT, free=free)[0, 0]
        att = None
    else:
        nu, att = _with_attitude(model, tau, stiffness, free)
    t = np.arange(tau.shape[0]) * TRUTH_DT
    ch = {}

    def sample(rate):
        return np.arange(0.0, duration, 1.0 / rate)

    for name, j, rate, sd, off in (*((n, k, dvl_rate, dvl_noise, dvl_offset)
                                     for k, n in enumerate("uvw")),
                                   *((n, k + 3, imu_rate, imu_noise, 0.0)
                                     for k, n in enumerate("pqr"))):
        ts = sample(rate)
        ch[name] = (ts + t0 + off, np.interp(ts, t, nu[:, j]) + rng.normal(0, sd, ts.size))
    if att is not None:
        for k, name in enumerate(("phi", "theta")):
            ts = sample(imu_rate)
            ch[name] = (ts + t0, np.interp(ts, t, att[:, k])
                        + rng.normal(0, attitude_noise, ts.size))
    tc = sample(command_rate)
    for j, name in enumerate("XYZKMN"):
        ch[name] = (tc + t0, tau[np.minimum((tc / TRUTH_DT).round().astype(int),
                                            tau.shape[0] - 1), j])
    return SyntheticLog(ch, t, nu)


def _with_attitude(model: KnownModel, tau: np.ndarray, stiffness, free):
    """ν and (φ, θ) of the truth with roll and pitch restoring g4 = W·GM_T cos θ sin φ,
    g5 = W·GM_L sin θ (Fossen 2021 eq. 4.6, neutral buoyancy), Euler kinematics
    φ̇ = p + (q sin φ + r cos φ) tan θ, θ̇ = q cos φ − r sin φ; RK4 at TRUTH_DT."""
    from auvmodel.pipeline.experiments.replay import coriolis_force

    m, lin, quad = model.mass, model.linear, model.quadratic
    k_roll, k_pitch = stiffness

    def f(x, force):
        nu, phi, theta = x[:6], x[6], x[7]
        g = np.zeros(6)
        g[3] = k_roll * np.cos(theta) * np.sin(phi)
        g[4] = k_pitch * np.sin(theta)
        c = coriolis_force(m[None], nu[None, None])[0, 0]
        acc = (force - c - lin * nu - quad * np.abs(nu) * nu - g) / m * free
        p, q, r = nu[3:]
        return np.r_[acc, p + (q * np.sin(phi) + r * np.cos(phi)) * np.tan(theta),
                     q * np.cos(phi) - r * np.sin(phi)]

    n = tau.shape[0]
    out = np.zeros((n, 8))
    x = np.zeros(8)
    h = TRUTH_DT
    for k in range(n - 1):
        k1 = f(x, tau[k])
        k2 = f(x + 0.5 * h * k1, tau[k])
        k3 = f(x + 0.5 * h * k2, tau[k])
        k4 = f(x + h * k3, tau[k])
        x = x + h / 6.0 * (k1 + 2 * (k2 + k3) + k4)
        out[k + 1] = x
    return out[:, :6], out[:, 6:]


UNITS = {**dict.fromkeys("uvw", "m/s"), **dict.fromkeys("pqr", "rad/s"),
         **dict.fromkeys("XYZ", "N"), **dict.fromkeys("KMN", "N m"),
         **dict.fromkeys(("phi", "theta", "psi"), "rad")}


def write_csv(log: SyntheticLog, path, sep: str = ",", units: dict | None = None) -> None:
    """Write the log as a trajectory-log CSV/TSV: one row per distinct time stamp, empty
    fields where a sensor did not sample.  ``units``: the unit of each channel not in
    :data:`UNITS` (commands ``cmd:KEY``: "N", "us", ...)."""
    units = {**UNITS, **(units or {})}
    names = list(log.channels)
    stamps = np.unique(np.concatenate([log.channels[n][0].round(6) for n in names]))
    table = np.full((stamps.size, len(names)), np.nan)
    for k, n in enumerate(names):
        ts, vs = log.channels[n]
        table[np.searchsorted(stamps, ts.round(6)), k] = vs
    header = sep.join(["t (s)"] + [f"{n} ({units[n]})" for n in names])
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(header + "\n")
        for t, row in zip(stamps, table):
            fh.write(f"{t:.6f}" + sep + sep.join("" if np.isnan(v) else f"{v:.6g}"
                                                  for v in row) + "\n")
