"""The 6-DOF vehicle model assembled from a spec, its nonlinear dynamics and linearisation.

    M ν̇ + C(ν)ν + D(ν)ν + g(η) = τ,   η̇ = J(Θ)ν        (Fossen 2021 eq. 7.181)

M = M_RB + M_A, C = C_RB + C_A, D(ν) = diag(D_L + D_Q|ν|).  A DOF with a compensator is,
for the controller, the linear plant (M + M_A)ẋ + (D_LA + δ)x = τ_lin (seed 000 eq. 23).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace
from itertools import product

import numpy as np

from auvmodel.parsers.errors import AssumptionWarning, SpecError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.vehicle.rigid_body import RigidBody, added_coriolis, coriolis, mass_matrix, restoring
from auvmodel.pipeline.vehicle.kinematics import jacobian
from auvmodel.pipeline.vehicle.damping_law import DampingLaw


def body_from_spec(spec: dict) -> RigidBody:
    rb = spec.get("rigid_body")
    if not rb:
        raise SpecError("the spec has no rigid-body block",
                        hint="write it with `auvmodel rigid-body ... -o SPEC`")
    return RigidBody(rb["mass"], np.array(rb["r_g"]), np.array(rb["inertia_about_reference"]),
                     rb.get("volume"), None if rb.get("r_b") is None else np.array(rb["r_b"]))


@dataclass(frozen=True, eq=False)
class Vehicle:
    body: RigidBody
    added_mass: np.ndarray                    # M_A, 6×6, positive
    linear: np.ndarray                        # D_L per DOF
    quadratic: np.ndarray                     # D_Q per DOF
    weight: float = 0.0
    buoyancy: float = 0.0
    compensators: dict = field(default_factory=dict)    # dof → compensator block
    damping_intervals: dict = field(default_factory=dict)  # dof → ((lo, hi), (lo, hi))
    assumptions: tuple[str, ...] = ()
    added_mass_interval: tuple[np.ndarray, np.ndarray] | None = None   # M_A low, high
    # coupling terms of the spec's damping_matrix (off-diagonal; None: no coupling)
    linear_cross: np.ndarray | None = None
    quadratic_cross: np.ndarray | None = None

    @property
    def law(self) -> DampingLaw:
        """The full damping law: per-DOF diagonals plus the coupling terms."""
        return DampingLaw.diagonal(self.linear, self.quadratic, self.linear_cross,
                                   self.quadratic_cross)

    @property
    def mass(self) -> np.ndarray:
        return mass_matrix(self.body) + self.added_mass


def vehicle_from_spec(spec: dict, added_mass_diag: dict[str, float] | None = None) -> Vehicle:
    """The model of a spec: rigid body, added mass, damping nominals, restoring, compensators."""
    body = body_from_spec(spec)
    notes = []
    ma = np.zeros((6, 6))
    am = spec.get("added_mass") or {}
    if am.get("matrix") is not None:
        ma = np.array(am["matrix"], float)
        if ma.shape != (6, 6):
            raise SpecError("added_mass.matrix must be 6x6")
    elif not added_mass_diag:
        notes.append("no added mass in the spec: M_A taken as zero")
    for dof, value in (added_mass_diag or {}).items():
        ma[DOFS.index(dof), DOFS.index(dof)] = value
        notes.append(f"added mass {dof} = {value:g} given on the command line")
    lin, quad, intervals = np.zeros(6), np.zeros(6), {}
    for k, dof in enumerate(DOFS):
        entry = (spec.get("damping") or {}).get(dof)
        if entry and entry.get("nominal"):
            lin[k], quad[k] = entry["nominal"]["linear"], entry["nominal"]["quadratic"]
            m = entry.get("margin") or {}
            if m.get("linear") and m.get("quadratic"):
                intervals[dof] = (tuple(m["linear"]["interval"]),
                                  tuple(m["quadratic"]["interval"]))
        else:
            notes.append(f"no damping for {dof}: taken as zero")
    rb = spec.get("rigid_body") or {}
    weight, buoyancy = rb.get("weight"), rb.get("buoyancy")
    if weight is None or buoyancy is None:
        notes.append("weight or buoyancy unknown (needs g, rho and the volume): no restoring")
        weight = buoyancy = 0.0
    if body.r_b is None:
        body = replace(body, r_b=np.zeros(3))
    for n in notes:
        warnings.warn(n, AssumptionWarning, stacklevel=2)
    comps = {d: c for d, c in (spec.get("compensator") or {}).items()}
    margin = am.get("margin") or {}
    interval = None
    if margin.get("interval_low") is not None and margin.get("interval_high") is not None:
        interval = (np.array(margin["interval_low"], float),
                    np.array(margin["interval_high"], float))
    cross = spec.get("damping_matrix") or {}
    lin_x, quad_x = (None if cross.get(k) is None else np.array(cross[k], float)
                     for k in ("linear", "quadratic"))
    return Vehicle(body, ma, lin, quad, weight, buoyancy, comps, intervals, tuple(notes),
                   interval, lin_x, quad_x)


def damping_force(v: Vehicle, nu, compensated: bool = False) -> np.ndarray:
    """D(ν)ν; compensated DOFs give (D_LA + δ(ν))ν, what the vehicle plus compensator do."""
    return v.law.force(nu)


def damping_matrix(v: Vehicle, nu) -> np.ndarray:
    """D(ν) = D_L + D_Q diag(|ν|), 6×6 [N s/m | N m s/rad], the matrix of the spec's damping
    law τ_damp = −D(ν)ν (linear + quadratic viscous damping, Fossen 2021 ch. 6; diagonal
    from the merged DOFs, off-diagonal from ``damping_matrix``); D(ν)ν is
    :func:`damping_force`."""
    return v.law.matrix(nu)


def coriolis_matrix(v: Vehicle, nu) -> np.ndarray:
    """C(ν) = C_RB(ν) + C_A(ν), 6×6 (Fossen 2021 eqs. 3.60 and 6.43), the Coriolis and
    centripetal matrix used by :func:`derivatives`."""
    return coriolis(v.body, nu) + added_coriolis(v.added_mass, nu)


def restoring_force(v: Vehicle, eta) -> np.ndarray:
    """g(η) of the vehicle's weight and buoyancy [N | N m] (Fossen 2021 eq. 4.6);
    τ_restoring = −g(η).  Zero when the spec lacks W or B (recorded in ``v.assumptions``)."""
    return restoring(eta, v.weight, v.buoyancy, v.body.r_g, v.body.r_b)


def compensation(v: Vehicle, nu) -> np.ndarray:
    """τ_com per compensated DOF (seed 000 eq. 21); zero elsewhere."""
    nu = np.asarray(nu, float)
    out = np.zeros(6)
    for dof, c in v.compensators.items():
        k = DOFS.index(dof)
        out[k] = (c["d_la"] - c["model"]["linear"] - c["model"]["quadratic"] * abs(nu[k])) * nu[k]
    return out


def derivatives(v: Vehicle, eta, nu, tau, compensate: bool = False):
    """(η̇, ν̇) of the nonlinear model; with ``compensate`` the thrusters get τ − τ_com."""
    eta, nu = np.asarray(eta, float), np.asarray(nu, float)
    tau = np.asarray(tau, float) - (compensation(v, nu) if compensate else 0.0)
    c = coriolis(v.body, nu) + added_coriolis(v.added_mass, nu)
    g = restoring(eta, v.weight, v.buoyancy, v.body.r_g, v.body.r_b)
    rhs = tau - c @ nu - damping_force(v, nu) - g
    return jacobian(eta) @ nu, np.linalg.solve(v.mass, rhs)


def linear_damping(v: Vehicle, nu0, delta: dict[str, float] | None = None) -> np.ndarray:
    """The linear damping of each DOF seen by a linear controller at ν₀.

    Compensated DOFs: D_LA + δ (δ = 0 at the nominal); others: the tangent
    D_L + 2 D_Q |ν₀| (seed 000 eq. 19)."""
    nu0 = np.asarray(nu0, float)
    d = v.linear + 2.0 * v.quadratic * np.abs(nu0)
    for dof, c in v.compensators.items():
        d[DOFS.index(dof)] = c["d_la"] + (delta or {}).get(dof, 0.0)
    return d


def uncertain_damping(v: Vehicle, nu0) -> dict[str, tuple[float, float]]:
    """Per DOF the interval of the linear damping: D_LA + [min δ, max δ] where compensated,
    else the tangent over the nominal's intervals."""
    nu0 = np.asarray(nu0, float)
    out = {}
    for k, dof in enumerate(DOFS):
        if dof in v.compensators:
            lo, hi = v.compensators[dof]["delta"]["range_with_intervals"]
            d_la = v.compensators[dof]["d_la"]
            out[dof] = (d_la + lo, d_la + hi)
        elif dof in v.damping_intervals:
            (l0, l1), (q0, q1) = v.damping_intervals[dof]
            s = 2.0 * abs(nu0[k])
            out[dof] = (l0 + q0 * s, l1 + q1 * s)
    return out


@dataclass(frozen=True, eq=False)
class StateSpace:
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    damping: np.ndarray                          # the linear damping used per DOF


STATES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
INPUTS = ("X", "Y", "Z", "K", "M", "N")


def linearise(v: Vehicle, nu0=None, eta0=None, damping=None, step: float = 1e-6) -> StateSpace:
    """State space ẋ = Ax + Bu about (η₀, ν₀), x = [η, ν], u = τ (linear controller's input).

    The damping is the linear damping per DOF (default :func:`linear_damping`); C(ν), J(Θ)
    and g(η) are differentiated numerically (central differences)."""
    nu0 = np.zeros(6) if nu0 is None else np.asarray(nu0, float)
    eta0 = np.zeros(6) if eta0 is None else np.asarray(eta0, float)
    dlin = linear_damping(v, nu0) if damping is None else np.asarray(damping, float)
    # the coupling terms enter through their tangent; the diagonal is ``dlin`` (per DOF)
    tangent = v.law.tangent(nu0)
    cross = tangent - np.diag(np.diag(tangent))
    minv = np.linalg.inv(v.mass)

    def f(x):
        eta, nu = x[:6], x[6:]
        c = coriolis(v.body, nu) + added_coriolis(v.added_mass, nu)
        g = restoring(eta, v.weight, v.buoyancy, v.body.r_g, v.body.r_b)
        return np.r_[jacobian(eta) @ nu,
                     minv @ (-c @ nu - dlin * (nu - nu0) - cross @ (nu - nu0) - g)]

    x0 = np.r_[eta0, nu0]
    a = np.zeros((12, 12))
    for k in range(12):
        dx = np.zeros(12)
        dx[k] = step
        a[:, k] = (f(x0 + dx) - f(x0 - dx)) / (2 * step)
    b = np.vstack([np.zeros((6, 6)), minv])
    return StateSpace(a, b, np.eye(12), np.zeros((12, 6)), STATES, INPUTS, STATES, dlin)


def corner_models(v: Vehicle, nu0=None, eta0=None, dofs: list[str] | None = None):
    """The nominal and the 2^k corners of the box of uncertain linear damping (k DOFs)."""
    nu0 = np.zeros(6) if nu0 is None else np.asarray(nu0, float)
    box = uncertain_damping(v, nu0)
    # an interval of zero width is no uncertainty (a term every source drops)
    chosen = [d for d in (dofs or DOFS) if d in box and box[d][1] > box[d][0]]
    base = linear_damping(v, nu0)
    out = []
    for corner in product(*[box[d] for d in chosen]):
        damp = base.copy()
        for dof, value in zip(chosen, corner):
            damp[DOFS.index(dof)] = value
        out.append((dict(zip(chosen, corner)), linearise(v, nu0, eta0, damp)))
    return linearise(v, nu0, eta0, base), chosen, out
