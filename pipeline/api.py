"""The Python API: a vehicle spec as a Fossen model to script against.

>>> from auvmodel.pipeline import load_vehicle
>>> v = load_vehicle("demo-out/CISCREA.yaml")          # doctest: +SKIP
>>> v.M, v.D([0.5, 0, 0, 0, 0, 0]), v.linearize([0.5, 0, 0, 0, 0, 0]).poles  # doctest: +SKIP

The model is Fossen's 6-DOF equations of motion of an underwater vehicle (Fossen 2021,
*Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., ch. 8; kinematics
§2.2)::

    M ν̇ + C(ν) ν + D(ν) ν + g(η) = τ,      η̇ = J(Θ) ν

with M = M_RB + M_A, C = C_RB + C_A, D(ν) = diag(D_L + D_Q|ν|) (the spec's convention
τ_damp = −D(ν)ν, positive D entries), η = [x, y, z, φ, θ, ψ] (NED position [m], Euler angles
[rad]) and ν = [u, v, w, p, q, r] (body velocities [m/s, rad/s]) in Fossen body axes (x
forward, y starboard, z down) at the spec's ``frame.reference_point``; SI throughout.

Nothing here computes physics of its own: every term comes from
:mod:`auvmodel.pipeline.vehicle.plant` and :mod:`auvmodel.pipeline.vehicle.rigid_body`, the
python-control conversion from :mod:`auvmodel.pipeline.control.linear_models`, so the API and
the commands (``auvmodel linearize``, ``auvmodel simulate``) give the same numbers.
"""
from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.vehicle import plant
from auvmodel.pipeline.vehicle.rigid_body import mass_matrix

__all__ = ["LinearModel", "VehicleModel", "load_vehicle"]

#: State names of x = [η, ν]: NED position [m], Euler angles [rad], body velocities.
STATES: tuple[str, ...] = plant.STATES
#: Input names of u = τ: body forces X, Y, Z [N] and moments K, M, N [N m] (SNAME).
INPUTS: tuple[str, ...] = plant.INPUTS
#: Output names of y = C x (the full state, C = I₁₂).
OUTPUTS: tuple[str, ...] = plant.STATES


def _frozen(a) -> np.ndarray:
    out = np.array(a, float, copy=True)
    out.setflags(write=False)
    return out


def _vector(a, n: int, name: str) -> np.ndarray:
    out = np.asarray(a, float)
    if out.shape != (n,):
        raise ValueError(f"{name} must be {n} numbers, not an array of shape {out.shape}")
    return out


@dataclass(frozen=True, eq=False)
class LinearModel:
    """A linear 6-DOF model ẋ = A x + B u, y = C x + D u about an operating point.

    x = [η, ν] (12 states, :data:`STATES`), u = τ (6 inputs, :data:`INPUTS`: X, Y, Z [N],
    K, M, N [N m]), y = x (12 outputs, :data:`OUTPUTS`).  A is the Jacobian of the nonlinear
    model at (η₀, ν₀) with the damping replaced by the linear damping of each DOF (the tangent
    D_L + 2 D_Q|ν₀|, or D_LA for a compensated DOF: Yang et al. 2015 eqs. 19 and 23);
    B = [0; M⁻¹].  Built by :meth:`VehicleModel.linearize`.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        12×12, 12×6, 12×12 and 12×6 matrices, SI, read-only.
    states, inputs, outputs : tuple of str
        Signal names, in the order of the rows and columns.
    nu0, eta0 : numpy.ndarray
        The operating point: ν₀ [m/s, rad/s] and η₀ [m, rad].
    damping : numpy.ndarray
        The linear damping used per DOF [N s/m | N m s/rad].
    """
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    nu0: np.ndarray
    eta0: np.ndarray
    damping: np.ndarray

    def __post_init__(self):
        for name in ("A", "B", "C", "D", "nu0", "eta0", "damping"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @classmethod
    def from_state_space(cls, ss: plant.StateSpace, nu0, eta0) -> LinearModel:
        """Wrap the state space of :func:`auvmodel.pipeline.vehicle.plant.linearise`."""
        return cls(ss.a, ss.b, ss.c, ss.d, tuple(ss.states), tuple(ss.inputs),
                   tuple(ss.outputs), nu0, eta0, ss.damping)

    @property
    def poles(self) -> np.ndarray:
        """The eigenvalues of A [1/s] (complex, unsorted): the poles of the model."""
        return np.linalg.eigvals(self.A)

    def to_control(self, name: str | None = None):
        """The model as a python-control ``StateSpace`` with named signals.

        Parameters
        ----------
        name : str, optional
            The system's name in python-control (interconnections use it).

        Returns
        -------
        control.StateSpace
            ``input_labels`` = :attr:`inputs`, ``state_labels`` = :attr:`states`,
            ``output_labels`` = :attr:`outputs`; ``sys.poles()`` equals :attr:`poles`.

        Raises
        ------
        auvmodel.parsers.errors.AuvModelError
            python-control is not installed (extra ``control``).
        """
        from auvmodel.pipeline.control.linear_models import to_control
        sys = to_control(plant.StateSpace(np.array(self.A), np.array(self.B),
                                          np.array(self.C), np.array(self.D), self.states,
                                          self.inputs, self.outputs, np.array(self.damping)))
        sys.set_states(list(self.states))
        sys.set_inputs(list(self.inputs))
        sys.set_outputs(list(self.outputs))
        if name is not None:
            sys.name = name
        return sys

    @property
    def ss(self):
        """``self.to_control()``: a new python-control ``StateSpace`` on each access."""
        return self.to_control()


class VehicleModel:
    """The Fossen model of one vehicle spec (use :func:`load_vehicle`).

    Parameters
    ----------
    spec : mapping
        A vehicle spec document (as :func:`auvmodel.pipeline.core.spec.load` returns it),
        taken as is.  It needs a ``rigid_body`` block; missing added mass, damping or
        restoring terms are taken as zero and listed in :attr:`assumptions` (each also
        issued as an ``AssumptionWarning``).
    added_mass : dict of str to float, optional
        Diagonal added mass per DOF name (``"surge"`` … ``"yaw"``) [kg | kg m²], as the
        commands' ``--added-mass DOF=VALUE``.
    path : path-like, optional
        Where the spec was read from (for messages only).
    stacklevel : int, default 2
        Of the assumption warnings, as in :func:`warnings.warn` (2: the constructor's caller).

    Attributes
    ----------
    spec : dict
        The raw spec document; editing it does not change the model.
    plant : auvmodel.pipeline.vehicle.plant.Vehicle
        The underlying model, for the functions of :mod:`auvmodel.pipeline.vehicle.plant`.
    M_RB, M_A, M : numpy.ndarray
        6×6 rigid-body, added and total mass matrices [kg, kg m, kg m²], read-only.
    D_L, D_Q : numpy.ndarray
        6×6 linear [N s/m | N m s/rad] and quadratic [N s²/m² | N m s²/rad²] damping: the
        spec's nominals on the diagonal, its ``damping_matrix`` coupling off it;
        D(ν) = D_L + D_Q·diag(|ν|).
    reference_point : numpy.ndarray
        The spec's reference point [m], where every matrix is taken.
    assumptions : tuple of str
        What was taken as zero or given on the side.
    """

    def __init__(self, spec: Mapping, added_mass: dict[str, float] | None = None,
                 path: str | PathLike | None = None, *, stacklevel: int = 2):
        self.spec = spec
        self.path = None if path is None else Path(path)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            self.plant = plant.vehicle_from_spec(spec, added_mass)
        for w in caught:                     # re-issued where the user's code made the model
            warnings.warn(w.message, w.category, stacklevel=stacklevel)
        self.M_RB = _frozen(mass_matrix(self.plant.body))
        self.M_A = _frozen(self.plant.added_mass)
        self.M = _frozen(self.plant.mass)
        self.D_L = _frozen(self.plant.law.linear)        # with the damping_matrix coupling
        self.D_Q = _frozen(self.plant.law.quadratic)
        ref = ((spec.get("frame") or {}).get("reference_point") or {}).get("position")
        self.reference_point = _frozen(ref if ref is not None else np.zeros(3))

    @property
    def name(self) -> str | None:
        """The spec's ``vehicle`` name."""
        return self.spec.get("vehicle")

    @property
    def assumptions(self) -> tuple[str, ...]:
        return self.plant.assumptions

    def __repr__(self) -> str:
        where = f" from {self.path}" if self.path else ""
        return f"<VehicleModel {self.name!r}{where}>"

    def D(self, nu) -> np.ndarray:
        """The damping matrix D(ν) = D_L + D_Q·diag(|ν|), 6×6 [N s/m | N m s/rad].

        Parameters
        ----------
        nu : array_like, shape (6,)
            Body velocities ν = [u, v, w, p, q, r] [m/s, rad/s].

        Returns
        -------
        numpy.ndarray
            D(ν), diagonal; the damping force on the vehicle is τ_damp = −D(ν)ν (the spec's
            convention; diagonal linear + quadratic viscous damping, Fossen 2021 ch. 6).
            Compensated DOFs keep the vehicle's own damping here (the compensator acts
            through τ, see :meth:`dynamics`).
        """
        return plant.damping_matrix(self.plant, _vector(nu, 6, "nu"))

    def C(self, nu) -> np.ndarray:
        """The Coriolis and centripetal matrix C(ν) = C_RB(ν) + C_A(ν), 6×6 [SI].

        C_RB is Fossen 2021 eq. 3.60 (independent of linear velocity), C_A eq. 6.43 from the
        symmetric part of M_A.

        Parameters
        ----------
        nu : array_like, shape (6,)
            Body velocities [m/s, rad/s].
        """
        return plant.coriolis_matrix(self.plant, _vector(nu, 6, "nu"))

    def g(self, eta) -> np.ndarray:
        """The restoring forces g(η) [N, N m] (Fossen 2021 eq. 4.6); τ_restoring = −g(η).

        Parameters
        ----------
        eta : array_like, shape (6,)
            η = [x, y, z, φ, θ, ψ] [m, rad]; only φ and θ matter.

        Returns
        -------
        numpy.ndarray
            Zero when the spec has no weight or buoyancy (see :attr:`assumptions`).
        """
        return plant.restoring_force(self.plant, _vector(eta, 6, "eta"))

    def dynamics(self, t: float, x, tau=None, compensate: bool = False) -> np.ndarray:
        """ẋ of the nonlinear model, x = [η, ν]: η̇ = J(Θ)ν, ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)).

        Fossen 2021 ch. 8, with J(Θ) of eq. 2.40.  The signature fits
        ``scipy.integrate.solve_ivp(lambda t, x: v.dynamics(t, x, tau), ...)``.

        Parameters
        ----------
        t : float
            Time [s]; used only when ``tau`` is callable.
        x : array_like, shape (12,)
            State [η, ν]: [x, y, z] [m], [φ, θ, ψ] [rad], [u, v, w] [m/s], [p, q, r] [rad/s].
        tau : array_like of shape (6,), or callable ``tau(t, x)``, optional
            Body forces and moments [X, Y, Z] [N], [K, M, N] [N m]; default zero.
        compensate : bool, default False
            Subtract the spec's nonlinear compensator τ_com from τ (Yang et al. 2015 eq. 21).

        Returns
        -------
        numpy.ndarray, shape (12,)
            [η̇, ν̇] [m/s, rad/s, m/s², rad/s²].
        """
        x = _vector(x, 12, "x")
        if callable(tau):
            tau = tau(t, x)
        tau = np.zeros(6) if tau is None else _vector(tau, 6, "tau")
        eta_dot, nu_dot = plant.derivatives(self.plant, x[:6], x[6:], tau, compensate)
        return np.concatenate([eta_dot, nu_dot])

    def linearize(self, nu0=None, eta0=None, damping=None) -> LinearModel:
        """The linear model about (η₀, ν₀) (as ``auvmodel linearize``).

        Parameters
        ----------
        nu0 : array_like, shape (6,), optional
            Operating velocities [m/s, rad/s]; default rest.
        eta0 : array_like, shape (6,), optional
            Operating position [m] and Euler angles [rad]; default level at the origin.
        damping : array_like, shape (6,), optional
            Linear damping per DOF [N s/m | N m s/rad] instead of the default: the tangent
            D_L + 2 D_Q|ν₀| (Yang et al. 2015 eq. 19), or D_LA for a DOF with a compensator
            (eq. 23).

        Returns
        -------
        LinearModel
            A, B, C, D with named signals; ``.poles``, ``.to_control()`` / ``.ss`` for
            python-control.  C(ν), J(Θ) and g(η) are differentiated numerically (central
            differences, :func:`auvmodel.pipeline.vehicle.plant.linearise`).
        """
        nu0 = np.zeros(6) if nu0 is None else _vector(nu0, 6, "nu0")
        eta0 = np.zeros(6) if eta0 is None else _vector(eta0, 6, "eta0")
        if damping is not None:
            damping = _vector(damping, 6, "damping")
        ss = plant.linearise(self.plant, nu0, eta0, damping)
        return LinearModel.from_state_space(ss, nu0, eta0)

    def corners(self, nu0=None, eta0=None, dofs: list[str] | None = None
                ) -> tuple[LinearModel, list[tuple[dict[str, float], LinearModel]]]:
        """The nominal linear model and the 2^k corners of its uncertain linear damping.

        Each DOF of ``dofs`` (default: every DOF whose damping has an interval in the spec)
        spans the interval of its linear damping at ν₀ (the tangent over the spec's margins,
        or D_LA + [min δ, max δ] with a compensator); see
        :func:`auvmodel.pipeline.vehicle.plant.corner_models`.

        Returns
        -------
        nominal : LinearModel
        corners : list of (dict, LinearModel)
            The damping of each chosen DOF at that corner [N s/m | N m s/rad], and the model.
        """
        nu0 = np.zeros(6) if nu0 is None else _vector(nu0, 6, "nu0")
        eta0 = np.zeros(6) if eta0 is None else _vector(eta0, 6, "eta0")
        nominal, _, out = plant.corner_models(self.plant, nu0, eta0, dofs)
        return (LinearModel.from_state_space(nominal, nu0, eta0),
                [(c, LinearModel.from_state_space(ss, nu0, eta0)) for c, ss in out])


def load_vehicle(path: str | PathLike, added_mass: dict[str, float] | None = None
                 ) -> VehicleModel:
    """Read a vehicle spec (YAML written by ``auvmodel``) and return its Fossen model.

    Parameters
    ----------
    path : str or path-like
        The spec, e.g. ``demo-out/CISCREA.yaml`` from ``make demo``.
    added_mass : dict of str to float, optional
        Diagonal added mass per DOF [kg | kg m²] when the spec has none.

    Returns
    -------
    VehicleModel
        ``v.M_RB``, ``v.M_A``, ``v.M``, ``v.D(nu)``, ``v.C(nu)``, ``v.g(eta)``,
        ``v.dynamics(t, x, tau)``, ``v.linearize(nu0, eta0)``, ``v.spec``.

    Raises
    ------
    auvmodel.parsers.errors.SpecError
        The file is not a valid spec (the message names ``path:line``) or has no rigid body.
    """
    return VehicleModel(specs.load(path), added_mass, path, stacklevel=3)
