"""Many vehicles at once: the 6-DOF model of :mod:`~auvmodel.pipeline.vehicle.plant` for an
array of N parameter samples, integrated together by one fixed-step RK4.

    M_n ν̇ + C_n(ν)ν + D_n(ν)ν + g_n(η) = τ,   η̇ = J(Θ)ν            (Fossen 2021 eq. 7.181)

for n = 1 … N, with the same terms as the single-vehicle model (C_RB in the form independent
of the linear velocity, Fossen eq. 3.60; C_A from the symmetric part of M_A, eq. 6.43; g(η)
eq. 4.6; J(Θ) eq. 2.40).  The arrays are laid out component-first, shape (component, N), so
every operation is one numpy call over all N vehicles: the cost of a step is that of a few
hundred vector operations however many vehicles there are, where a Python loop over
``solve_ivp`` pays the interpreter for every vehicle and every step.

The integrator is the classical Runge–Kutta scheme with a fixed step (the same as the
mission simulator), so a sampled study is reproducible bit for bit and every vehicle shares
one time grid for the percentiles.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _frozen(a) -> np.ndarray:
    out = np.array(a, float, copy=True, order="C")      # contiguous: einsum is 3x faster
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class Ensemble:
    """N vehicles: every array has the sample index last.

    Attributes
    ----------
    mass : (N,) [kg];  r_g, r_b : (3, N) [m];  inertia_o : (3, 3, N) [kg m²] about the
    reference point;  added_mass : (6, 6, N) positive M_A;  linear, quadratic : (6, N)
    positive D entries;  weight, buoyancy : (N,) [N];  compensators : DOF index →
    (D_LA, model linear, model quadratic), the same for every vehicle (the controller's
    model is known, the vehicle is not).
    """
    mass: np.ndarray
    r_g: np.ndarray
    inertia_o: np.ndarray
    added_mass: np.ndarray
    linear: np.ndarray
    quadratic: np.ndarray
    weight: np.ndarray
    buoyancy: np.ndarray
    r_b: np.ndarray
    compensators: dict = field(default_factory=dict)
    free: tuple[bool, ...] = (True,) * 6

    def __post_init__(self):
        for name in ("mass", "r_g", "inertia_o", "added_mass", "linear", "quadratic",
                     "weight", "buoyancy", "r_b"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        # a held DOF (no damping and no restoring: free to drift for ever) keeps ν = 0: the
        # free DOFs move with the inverse of their own block of M, the held rows are zero
        f = np.flatnonzero(self.free)
        m = np.moveaxis(self.total_mass, -1, 0)[:, f[:, None], f]
        minv = np.zeros((self.n, 6, 6))
        minv[:, f[:, None], f] = np.linalg.inv(m)
        object.__setattr__(self, "_minv", _frozen(np.moveaxis(minv, 0, -1)))
        sym = 0.5 * (self.added_mass + np.swapaxes(self.added_mass, 0, 1))
        object.__setattr__(self, "_a_sym", _frozen(sym))
        # no weight and no buoyancy (a spec without them): g(η) = 0, skip its trigonometry
        object.__setattr__(self, "_restoring", bool(np.any(self.weight) or
                                                    np.any(self.buoyancy)))

    @property
    def n(self) -> int:
        return self.mass.shape[0]

    @property
    def total_mass(self) -> np.ndarray:
        """M = M_RB + M_A, (6, 6, N) (Fossen eq. 3.44)."""
        m = np.zeros((6, 6, self.n))
        eye = np.eye(3)[:, :, None]
        s = _skew_n(self.r_g)
        m[:3, :3] = eye * self.mass
        m[:3, 3:] = -s * self.mass
        m[3:, :3] = s * self.mass
        m[3:, 3:] = self.inertia_o
        return m + self.added_mass

    @property
    def minv(self) -> np.ndarray:
        return self._minv

    def isclose(self, other: "Ensemble") -> bool:
        return all(np.allclose(getattr(self, k), getattr(other, k)) for k in
                   ("mass", "r_g", "inertia_o", "added_mass", "linear", "quadratic",
                    "weight", "buoyancy", "r_b"))


def free_dofs(vehicle) -> tuple[bool, ...]:
    """The DOFs a simulation lets move: those with damping, a compensator or restoring
    stiffness.  A DOF with none of them (CISCREA's roll and pitch: no damping in the spec,
    no buoyancy) would drift without bound under the smallest coupling, so it is held at
    zero, as the planar mission simulator holds heave, roll and pitch."""
    from auvmodel.parsers.records import DOFS
    w, b = vehicle.weight, vehicle.buoyancy
    zg, zb = vehicle.body.r_g[2], (vehicle.body.r_b if vehicle.body.r_b is not None
                                   else np.zeros(3))[2]
    stiff = abs(zg * w - zb * b) > 0
    return tuple(bool(vehicle.linear[k] > 0 or vehicle.quadratic[k] > 0
                      or dof in vehicle.compensators or (k in (3, 4) and stiff))
                 for k, dof in enumerate(DOFS))


def ensemble_of(vehicle, n: int = 1, hold: bool = False) -> Ensemble:
    """N copies of one :class:`~auvmodel.pipeline.vehicle.plant.Vehicle` (for tests and as
    the start of a sampled ensemble); ``hold`` holds the DOFs :func:`free_dofs` excludes."""
    b = vehicle.body
    rep = lambda a: np.repeat(np.asarray(a, float)[..., None], n, axis=-1)  # noqa: E731
    comps = {}
    from auvmodel.parsers.records import DOFS
    for dof, c in vehicle.compensators.items():
        comps[DOFS.index(dof)] = (float(c["d_la"]), float(c["model"]["linear"]),
                                  float(c["model"]["quadratic"]))
    return Ensemble(rep(b.mass), rep(b.r_g), rep(b.inertia_o), rep(vehicle.added_mass),
                    rep(vehicle.linear), rep(vehicle.quadratic), rep(vehicle.weight),
                    rep(vehicle.buoyancy), rep(b.r_b if b.r_b is not None else np.zeros(3)),
                    comps, free_dofs(vehicle) if hold else (True,) * 6)


def _skew_n(a: np.ndarray) -> np.ndarray:
    """S(a) for (3, N) vectors: (3, 3, N)."""
    x, y, z = a
    o = np.zeros_like(x)
    return np.array([[o, -z, y], [z, o, -x], [-y, x, o]])


def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _matvec(m: np.ndarray, x: np.ndarray) -> np.ndarray:
    """(k, j, N) @ (j, N) → (k, N)."""
    return np.einsum("kjn,jn->kn", m, x)


def _trig(eta: np.ndarray):
    """cos φ, sin φ, cos θ, sin θ, cos ψ, sin ψ of (6, N) η, computed once per evaluation."""
    return (np.cos(eta[3]), np.sin(eta[3]), np.cos(eta[4]), np.sin(eta[4]), np.cos(eta[5]),
            np.sin(eta[5]))


def kinematics(eta: np.ndarray, nu: np.ndarray, trig=None) -> np.ndarray:
    """η̇ = J(Θ)ν for (6, N) arrays (Fossen eqs. 2.18, 2.28)."""
    cf, sf, ct, st, cp, sp = _trig(eta) if trig is None else trig
    u, v, w, p, q, r = nu
    sq_cr = sf * q + cf * r
    return np.array([
        cp * ct * u + (-sp * cf + cp * st * sf) * v + (sp * sf + cp * cf * st) * w,
        sp * ct * u + (cp * cf + sf * st * sp) * v + (-cp * sf + st * sp * cf) * w,
        -st * u + ct * sf * v + ct * cf * w,
        p + sq_cr * st / ct,
        cf * q - sf * r,
        sq_cr / ct])


def coriolis_force(e: Ensemble, nu: np.ndarray) -> np.ndarray:
    """C(ν)ν = C_RB(ν)ν + C_A(ν)ν, (6, N) (Fossen eqs. 3.60 and 6.43)."""
    v, w = nu[:3], nu[3:]
    wxv = _cross(w, v)
    top = e.mass * (wxv + _cross(w, _cross(w, e.r_g)))
    bottom = e.mass * _cross(e.r_g, wxv) + _cross(w, _matvec(e.inertia_o, w))
    a = e._a_sym
    f1 = _matvec(a[:3, :3], v) + _matvec(a[:3, 3:], w)
    f2 = _matvec(a[3:, :3], v) + _matvec(a[3:, 3:], w)
    return np.concatenate([top + _cross(w, f1), bottom + _cross(v, f1) + _cross(w, f2)])


def restoring_force(e: Ensemble, eta: np.ndarray, trig=None) -> np.ndarray:
    """g(η), (6, N) (Fossen eq. 4.6; τ_restoring = −g(η))."""
    cf, sf, ct, st = (_trig(eta) if trig is None else trig)[:4]
    w, b = e.weight, e.buoyancy
    xg, yg, zg = e.r_g
    xb, yb, zb = e.r_b
    return np.array([
        (w - b) * st, -(w - b) * ct * sf, -(w - b) * ct * cf,
        -(yg * w - yb * b) * ct * cf + (zg * w - zb * b) * ct * sf,
        (zg * w - zb * b) * st + (xg * w - xb * b) * ct * cf,
        -(xg * w - xb * b) * ct * sf - (yg * w - yb * b) * st])


def compensation_force(e: Ensemble, nu: np.ndarray) -> np.ndarray:
    """τ_com per compensated DOF (seed 000 eq. 21), zero elsewhere, (6, N)."""
    out = np.zeros_like(nu)
    for k, (d_la, lin, quad) in e.compensators.items():
        out[k] = (d_la - lin - quad * np.abs(nu[k])) * nu[k]
    return out


def derivatives(e: Ensemble, x: np.ndarray, tau: np.ndarray,
                compensate: bool = False) -> np.ndarray:
    """ẋ of x = [η; ν], shape (12, N), under thrust τ (6, N) or (6, 1)."""
    eta, nu = x[:6], x[6:]
    if compensate and e.compensators:
        tau = tau - compensation_force(e, nu)
    trig = _trig(eta)
    rhs = tau - coriolis_force(e, nu) - (e.linear + e.quadratic * np.abs(nu)) * nu
    if e._restoring:
        rhs = rhs - restoring_force(e, eta, trig)
    return np.concatenate([kinematics(eta, nu, trig), _matvec(e.minv, rhs)])


#: cos θ below which a vehicle counts as pitched through ±90° (|θ| > 89.4°): the Euler-angle
#: rates (1/cos θ) are singular there and the fixed step no longer resolves them
PITCH_SINGULAR_COS = 1e-2


@dataclass(frozen=True, eq=False)
class StepRecord:
    """Recorded channels of an ensemble run: t (T,), x (channels, N, T), and per vehicle
    whether it stayed finite and whether it pitched through ±90°.  A vehicle that pitched
    over has its channels set to NaN (and is not ``finite``): past θ = ±90° Euler angles
    give a wrong answer, not a slightly inaccurate one, so its run is dropped, as a
    diverged one is, and counted."""
    t: np.ndarray
    channels: tuple[int, ...]
    x: np.ndarray
    finite: np.ndarray
    final: np.ndarray                   # (12, N) the last state
    pitched_over: np.ndarray            # (N,) bool


def rk4(e: Ensemble, tau, duration: float, dt: float, record=(6, 7, 8, 9, 10, 11),
        compensate: bool = False, x0=None) -> StepRecord:
    """Integrate every vehicle from x0 (default rest) under constant thrust by fixed-step RK4.

    Parameters
    ----------
    e : the ensemble.
    tau : (6,) or (6, N) thrust [N, N m], held from t = 0 (a step).
    duration, dt : [s]; ``round(duration/dt)`` steps of ``dt``.
    record : state indices kept at every step (x = [η, ν]: 6 … 11 are u … r).
    compensate : apply each compensated DOF's τ_com (seed 000 eq. 21).
    """
    n_steps = int(round(duration / dt))
    tau = np.asarray(tau, float)
    tau = tau[:, None] if tau.ndim == 1 else tau
    x = np.zeros((12, e.n)) if x0 is None else np.array(x0, float)
    rec = np.empty((len(record), e.n, n_steps + 1))
    idx = list(record)
    rec[:, :, 0] = x[idx]
    h2, h6 = dt / 2.0, dt / 6.0
    # a step can jump over the singular band, so "over" is also cos θ changing sign
    side = np.where(np.cos(x[4]) < 0, -1.0, 1.0)
    over = np.zeros(e.n, bool)
    with np.errstate(all="ignore"):      # a diverging vehicle is reported, not an error
        for k in range(1, n_steps + 1):
            k1 = derivatives(e, x, tau, compensate)
            k2 = derivatives(e, x + h2 * k1, tau, compensate)
            k3 = derivatives(e, x + h2 * k2, tau, compensate)
            k4 = derivatives(e, x + dt * k3, tau, compensate)
            x = x + h6 * (k1 + 2.0 * (k2 + k3) + k4)
            over |= side * np.cos(x[4]) < PITCH_SINGULAR_COS
            rec[:, :, k] = x[idx]
    rec[:, over, :] = np.nan
    x[:, over] = np.nan
    finite = np.all(np.isfinite(rec), axis=(0, 2))
    return StepRecord(np.arange(n_steps + 1) * dt, tuple(record), rec, finite, x, over)


def linearise(e: Ensemble, nu0, eta0, damping: np.ndarray, step: float = 1e-6):
    """(A, B) of every vehicle, (12, 12, N) and (12, 6, N), about (η₀, ν₀).

    The damping is the given linear damping per DOF and vehicle (6, N); C(ν), J(Θ) and g(η)
    are differentiated by central differences, as
    :func:`auvmodel.pipeline.vehicle.plant.linearise` does for one vehicle.
    """
    nu0 = np.asarray(nu0, float)[:, None] * np.ones(e.n)
    eta0 = np.asarray(eta0, float)[:, None] * np.ones(e.n)

    def f(x):
        eta, nu = x[:6], x[6:]
        rhs = -coriolis_force(e, nu) - damping * (nu - nu0) - restoring_force(e, eta)
        return np.concatenate([kinematics(eta, nu), _matvec(e.minv, rhs)])

    x0 = np.concatenate([eta0, nu0])
    a = np.zeros((12, 12, e.n))
    for k in range(12):
        dx = np.zeros((12, 1))
        dx[k] = step
        a[:, k] = (f(x0 + dx) - f(x0 - dx)) / (2 * step)
    b = np.concatenate([np.zeros((6, 6, e.n)), e.minv])
    return a, b


__all__ = ["Ensemble", "ensemble_of", "derivatives", "rk4", "linearise", "StepRecord"]
