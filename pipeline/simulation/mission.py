"""Waypoint missions: every vehicle model flies the same waypoints under the same controller
(seed 001 §7, Figs. 28–29), and the runs are compared by cross-track error, time and energy.

Motion is planar: surge, sway and yaw of the 6-DOF model, with heave, roll and pitch held at
zero (the rows and columns u, v, r of M = M_RB + M_A, C = C_RB + C_A and D).

Current (Fossen 2021 §10.3, eq. 10.18)
    A constant irrotational current V_c = (V_x, V_y) in NED.  The state is the velocity
    relative to the water ν_r = ν − ν_c, and the whole model sees it:
        M ν̇_r + C_RB(ν_r)ν_r + C_A(ν_r)ν_r + D(ν_r)ν_r = τ,
        ẋ, ẏ = R(ψ)[u_r, v_r] + V_c,   ψ̇ = r.
    (For a constant current M_RB ν̇ + C_RB(ν)ν = M_RB ν̇_r + C_RB(ν_r)ν_r, Fossen property
    10.1, so this is the full model, not the "damping only" simplification.)

Guidance (line of sight with lookahead Δ, Fossen §12.4)
    Leg k from waypoint p_k to p_{k+1}, path angle π_p = atan2(Δy, Δx);
    along-track s = (p − p_k)·(cos π_p, sin π_p), cross-track
    e = −(x − x_k) sin π_p + (y − y_k) cos π_p      (positive: starboard of the leg);
    χ_d = π_p + atan(−e/Δ), and the heading command is ψ_d = χ_d (no crab compensation).
    Switching: to the next leg when the vehicle is within the acceptance radius of p_{k+1}
    or has passed it (s ≥ leg length).  The mission is complete when the last waypoint is
    reached by the same rule.

Control (sampled every ``dt``, thrust held over the step; the same gains for every model)
    surge:  X = constant ``surge_thrust``, clipped to ±``surge_limit``;
    yaw:    N = −K_p ψ̃ − K_d r − K_i ∫ψ̃ dt, ψ̃ = wrap(ψ − ψ_d), clipped to ±``yaw_limit``;
            the integral is frozen while N is saturated (anti-windup);
    sway:   Y = 0 (unactuated).
    Integration: fixed-step classical Runge–Kutta (RK4), so a run is bit-reproducible.

Steady offset on a straight leg in a cross current V_⊥ (current component to starboard of
the leg): with ψ = χ_d and ν_r = (u_r, 0, 0), ė = u_r sin(ψ − π_p) + V_⊥ = 0 and
ψ − π_p = atan(−e/Δ) give  e_ss = Δ·tan(asin(V_⊥/u_r)),  u_r the steady surge speed at the
thrust (D_L u + D_Q u|u| = X).  Every leg reports this prediction beside the measurement.

Energy proxy: ∫|τ·ν_r| dt (thrust power through the water; ν_r = ν without current).
"""
from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import AuvModelError, ParseError
from auvmodel.parsers.waypoints import Waypoints

from auvmodel.pipeline.vehicle.plant import Vehicle
from auvmodel.pipeline.vehicle.rigid_body import added_coriolis, coriolis
from auvmodel.pipeline.simulation.simulate import steady_speed

PLANAR = (0, 1, 5)                      # u, v, r in the 6-DOF ordering
CSV_COLUMNS = ("vehicle", "t (s)", "x (m)", "y (m)", "psi (rad)", "u_r (m/s)", "v_r (m/s)",
               "r (rad/s)", "X (N)", "N (N m)", "leg", "e (m)")


class MissionError(AuvModelError, ValueError):
    """A waypoint file or a mission option cannot be used."""


@dataclass(frozen=True)
class MissionOptions:
    """The fixed guidance and control law's settings (shared by every vehicle)."""
    lookahead: float = 2.0              # Δ [m]
    acceptance_radius: float = 1.0      # [m]
    surge_thrust: float = 5.0           # X [N]
    surge_limit: float = 20.0           # |X| ≤ [N]
    kp: float = 2.0                     # [N m / rad]
    kd: float = 1.5                     # [N m s / rad]
    ki: float = 0.0                     # [N m / (rad s)]
    yaw_limit: float = 1.0              # |N| ≤ [N m]
    dt: float = 0.05                    # control and RK4 step [s]
    max_time: float = 2000.0            # [s], the run stops there if not complete
    settle_band: float = 0.05           # settling: |e − e_final| ≤ max(band·|e_final|, floor)
    settle_floor: float = 0.01          # [m]

    def __post_init__(self):
        for name in ("lookahead", "acceptance_radius", "surge_limit", "yaw_limit", "dt",
                     "max_time", "settle_band", "settle_floor"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise MissionError(f"mission option {name} must be positive, got {value!r}")
        for name in ("surge_thrust", "kp", "kd", "ki"):
            if not math.isfinite(getattr(self, name)):
                raise MissionError(f"mission option {name} must be finite")


def read_waypoints(path: str | Path) -> Waypoints:
    """Waypoints from a CSV with header ``x (m),y (m)`` (NED, metres), one per row
    (:mod:`auvmodel.parsers.waypoints`); a file that cannot be used is a MissionError
    naming ``path:line``."""
    try:
        return registry.read(path, format="waypoints")
    except ParseError as exc:
        raise MissionError(exc.message, exc.path, exc.line, exc.text, exc.hint) from None


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True, eq=False)
class Planar:
    """The u, v, r subset of a vehicle model (heave, roll, pitch held at zero)."""
    minv: np.ndarray
    body: object
    added_mass: np.ndarray
    linear: np.ndarray
    quadratic: np.ndarray

    @classmethod
    def of(cls, v: Vehicle) -> "Planar":
        m = v.mass[np.ix_(PLANAR, PLANAR)]
        return cls(np.linalg.inv(m), v.body, v.added_mass, v.linear[list(PLANAR)],
                   v.quadratic[list(PLANAR)])

    def accel(self, nu_r3: np.ndarray, tau3: np.ndarray) -> np.ndarray:
        nu = np.zeros(6)
        nu[list(PLANAR)] = nu_r3
        c = (coriolis(self.body, nu) + added_coriolis(self.added_mass, nu)) @ nu
        d = (self.linear + self.quadratic * np.abs(nu_r3)) * nu_r3
        return self.minv @ (tau3 - c[list(PLANAR)] - d)


def _rhs(plant: Planar, s: np.ndarray, tau3: np.ndarray, vc: np.ndarray) -> np.ndarray:
    # s = [x, y, psi, u_r, v_r, r]
    c, sn = math.cos(s[2]), math.sin(s[2])
    return np.array([c * s[3] - sn * s[4] + vc[0], sn * s[3] + c * s[4] + vc[1], s[5],
                     *plant.accel(s[3:], tau3)])


@dataclass(frozen=True, eq=False)
class VehicleRun:
    """One vehicle's time history (samples at the control instants) and its metrics."""
    name: str
    t: np.ndarray
    state: np.ndarray                   # n × 6: x, y, psi, u_r, v_r, r
    tau: np.ndarray                     # n × 2: X, N (held from t_k to t_k+1)
    leg: np.ndarray                     # active leg (0-based) at each sample
    e: np.ndarray                       # cross-track error to the active leg [m]
    s: np.ndarray                       # along-track distance on the active leg [m]
    completed: bool
    time_to_complete: float | None
    energy: float                       # ∫|τ·ν_r| dt [J]
    steady_surge: float                 # u_r at the surge thrust [m/s]
    legs: tuple[dict, ...]

    def __post_init__(self):
        for name in ("t", "state", "tau", "leg", "e", "s"):
            a = np.array(getattr(self, name))
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def rms_cross_track(self) -> float:
        return float(np.sqrt(np.mean(self.e ** 2)))

    @property
    def max_cross_track(self) -> float:
        return float(np.max(np.abs(self.e)))


def _leg_metrics(run_t, e, s, leg, k, wp, vc, delta, u_r, opts) -> dict:
    sel = leg == k
    a, b = wp[k], wp[k + 1]
    pi_p = math.atan2(b[1] - a[1], b[0] - a[0])
    v_perp = -vc[0] * math.sin(pi_p) + vc[1] * math.cos(pi_p)
    pred = (delta * math.tan(math.asin(v_perp / u_r)) if u_r > 0 and abs(v_perp) < u_r
            else None)
    out = {"leg": k, "from": list(map(float, a)), "to": list(map(float, b)),
           "path_angle": float(pi_p), "cross_current": float(v_perp), "predicted_offset": pred}
    if not np.any(sel):
        out.update(reached=False)
        return out
    ek, sk, tk = e[sel], s[sel], run_t[sel]
    final = float(ek[-1])
    band = max(opts.settle_band * abs(final), opts.settle_floor)
    outside = np.nonzero(np.abs(ek - final) > band)[0]
    settle = float(sk[outside[-1] + 1]) if len(outside) and outside[-1] + 1 < len(sk) else (
        None if len(outside) else float(sk[0]))
    sign = 1.0 if final >= 0 else -1.0
    overshoot = max(0.0, float(np.max(sign * ek)) - abs(final))
    out.update(reached=True, t_start=float(tk[0]), t_end=float(tk[-1]),
               rms_cross_track=float(np.sqrt(np.mean(ek ** 2))),
               max_cross_track=float(np.max(np.abs(ek))), final_offset=final,
               settling_distance=settle, overshoot=overshoot)
    return out


def _fly(name: str, v: Vehicle, wp: np.ndarray, vc: np.ndarray, opts: MissionOptions,
         start, chain=None) -> VehicleRun:
    plant = Planar.of(v)
    x_thrust = float(np.clip(opts.surge_thrust, -opts.surge_limit, opts.surge_limit))
    x_steady = x_thrust if chain is None else float(      # what the thrusters make of it
        chain.wrench(chain.desired_commands(np.r_[x_thrust, np.zeros(5)]))[0])
    u_ss = float(steady_speed(plant.linear[0], plant.quadratic[0], x_steady)) \
        if plant.linear[0] > 0 or plant.quadratic[0] > 0 else float("inf")
    first = math.atan2(wp[1][1] - wp[0][1], wp[1][0] - wp[0][0])
    s = np.array([wp[0][0], wp[0][1], first, 0.0, 0.0, 0.0] if start is None
                 else np.asarray(start, float).reshape(6))
    dt, n_max = opts.dt, int(math.ceil(opts.max_time / opts.dt))
    leg, integral, energy = 0, 0.0, 0.0
    ts, states, taus, legs, es, ss = [], [], [], [], [], []
    completed, t_done = False, None
    r2 = opts.acceptance_radius ** 2
    lag = None if chain is None else np.zeros(len(chain.thrusters.names))   # commands
    for i in range(n_max + 1):
        t = i * dt
        # guidance: switch legs while the next waypoint is reached or passed
        while True:
            a, b = wp[leg], wp[leg + 1]
            dx, dy = b[0] - a[0], b[1] - a[1]
            length = math.hypot(dx, dy)
            cp, sp = dx / length, dy / length
            along = (s[0] - a[0]) * cp + (s[1] - a[1]) * sp
            reached = (s[0] - b[0]) ** 2 + (s[1] - b[1]) ** 2 <= r2 or along >= length
            if reached and leg + 2 < len(wp):
                leg += 1
                continue
            break
        e = -(s[0] - a[0]) * sp + (s[1] - a[1]) * cp
        if reached:
            completed, t_done = True, t
        psi_d = math.atan2(sp, cp) + math.atan(-e / opts.lookahead)
        err = _wrap(s[2] - psi_d)
        n_raw = -opts.kp * err - opts.kd * s[5] - opts.ki * integral
        n_cmd = min(max(n_raw, -opts.yaw_limit), opts.yaw_limit)
        tau3 = np.array([x_thrust, 0.0, n_cmd])
        if chain is not None:           # through the thrusters (simulation/actuated.py)
            tau6, lag = chain.step(np.array([x_thrust, 0, 0, 0, 0, n_cmd], float), lag, dt)
            tau3 = tau6[list(PLANAR)]
        ts.append(t), states.append(s.copy()), taus.append((tau3[0], tau3[2]))
        legs.append(leg), es.append(e), ss.append(along)
        if completed or i == n_max:
            break
        if n_cmd == n_raw:
            integral += err * dt
        energy += abs(tau3[0] * s[3] + tau3[1] * s[4] + tau3[2] * s[5]) * dt
        k1 = _rhs(plant, s, tau3, vc)
        k2 = _rhs(plant, s + 0.5 * dt * k1, tau3, vc)
        k3 = _rhs(plant, s + 0.5 * dt * k2, tau3, vc)
        k4 = _rhs(plant, s + dt * k3, tau3, vc)
        s = s + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if not np.all(np.isfinite(s)):
            raise MissionError(f"vehicle {name}: the simulation diverged at t = {t:.3f} s",
                               hint="check the model (damping, mass) or reduce dt")
    t_arr, e_arr, s_arr, leg_arr = map(np.array, (ts, es, ss, legs))
    metrics = tuple(_leg_metrics(t_arr, e_arr, s_arr, leg_arr, k, wp, vc, opts.lookahead,
                                 u_ss, opts) for k in range(len(wp) - 1))
    return VehicleRun(name, t_arr, np.array(states), np.array(taus), leg_arr, e_arr, s_arr,
                      completed, t_done, float(energy), u_ss, metrics)


@dataclass(frozen=True, eq=False)
class MissionResult:
    waypoints: Waypoints
    current: tuple[float, float]
    options: MissionOptions
    runs: dict[str, VehicleRun] = field(default_factory=dict)

    def as_block(self) -> dict:
        """Plain dict (YAML-ready) of the law, its gains and every vehicle's metrics."""
        o = self.options
        return {
            "waypoints": {"file": self.waypoints.path,
                          "points": [list(p) for p in self.waypoints.points]},
            "current": {"ned": list(self.current), "model": "constant irrotational; "
                        "M, C and D act on nu_r = nu - nu_c (Fossen eq. 10.18)"},
            "conventions": {"frame": "NED x north, y east; body x fwd, y stbd",
                            "dofs": "surge, sway, yaw (heave, roll, pitch held at zero)",
                            "cross_track": "positive to starboard of the leg",
                            "energy_proxy": "integral of |tau . nu_r| dt", "units": "SI"},
            "controller": {
                "guidance": "LOS: chi_d = pi_p + atan(-e/lookahead), psi_d = chi_d",
                "surge": "constant thrust X, saturated", "heading":
                "N = -kp*wrap(psi - psi_d) - kd*r - ki*int(wrap(psi - psi_d)), saturated, "
                "integral frozen while saturated",
                "integration": "RK4, fixed step, thrust held over the step",
                "switching": "next leg inside the acceptance radius or past the waypoint",
                "lookahead": o.lookahead, "acceptance_radius": o.acceptance_radius,
                "surge_thrust": o.surge_thrust, "surge_limit": o.surge_limit, "kp": o.kp,
                "kd": o.kd, "ki": o.ki, "yaw_limit": o.yaw_limit, "dt": o.dt,
                "max_time": o.max_time,
                "settling": {"band": o.settle_band, "floor": o.settle_floor}},
            "vehicles": {name: {
                "completed": r.completed, "time_to_complete": r.time_to_complete,
                "steady_surge_speed": r.steady_surge,
                "cross_track": {"rms": r.rms_cross_track, "max": r.max_cross_track},
                "energy_proxy": r.energy, "legs": [dict(m) for m in r.legs]}
                for name, r in self.runs.items()},
        }

    def csv_text(self) -> str:
        """Every run's samples in one long table (header with units)."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(CSV_COLUMNS)
        for name, r in self.runs.items():
            for t, st, tau, leg, e in zip(r.t, r.state, r.tau, r.leg, r.e):
                w.writerow([name, repr(float(t)), *(repr(float(x)) for x in st),
                            repr(float(tau[0])), repr(float(tau[1])), int(leg),
                            repr(float(e))])
        return buf.getvalue()


def run_mission(vehicles: dict[str, Vehicle], waypoints_path: str | Path, *,
                current: tuple[float, float] = (0.0, 0.0),
                options: MissionOptions | None = None, start=None,
                actuators: dict | None = None) -> MissionResult:
    """Fly every vehicle through the waypoints of ``waypoints_path`` with the same law.

    ``current`` is (V_x, V_y) in NED [m/s]; ``start`` is the initial
    [x, y, ψ, u_r, v_r, r] (default: at rest on the first waypoint, heading down the
    first leg).  ``actuators`` maps a vehicle name to its ``ActuatorChain``
    (:mod:`auvmodel.pipeline.simulation.actuated`): that vehicle's X and N are then
    allocated to its thrusters, saturated and lagged each step."""
    if not vehicles:
        raise MissionError("no vehicle to fly the mission")
    opts = options or MissionOptions()
    wp = read_waypoints(waypoints_path)
    vc = np.asarray(current, float).reshape(2)
    if not np.all(np.isfinite(vc)):
        raise MissionError("the current must be finite")
    runs = {name: _fly(name, v, wp.array, vc, opts, start, (actuators or {}).get(name))
            for name, v in vehicles.items()}
    return MissionResult(wp, (float(vc[0]), float(vc[1])), opts, runs)


def plot_mission(result: MissionResult, path: str | Path) -> None:
    """Paths (left) and cross-track errors (right) of every model, as seed 001 Figs. 28–29."""
    from auvmodel.pipeline.damping.plot import pyplot, save
    plt = pyplot()
    fig, (ax_p, ax_e) = plt.subplots(1, 2, figsize=(11, 4.5))
    wp = result.waypoints.array
    ax_p.plot(wp[:, 1], wp[:, 0], "k--o", label="waypoints")
    for name, r in result.runs.items():
        ax_p.plot(r.state[:, 1], r.state[:, 0], label=name)
        ax_e.plot(r.t, r.e, label=name)
    ax_p.set_xlabel("y east (m)"), ax_p.set_ylabel("x north (m)"), ax_p.axis("equal")
    ax_e.set_xlabel("t (s)"), ax_e.set_ylabel("cross-track error (m)")
    for ax in (ax_p, ax_e):
        ax.grid(True), ax.legend()
    save(fig, path)
