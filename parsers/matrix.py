"""Added-mass, radiation-damping and restoring matrices with their conventions.

A matrix record knows its DOF labels, quantity, frame, reference point, sign form, units,
source file and the file line of every entry.  Panel codes write nondimensional numbers;
the exponent k of the length scale and the SI unit of every entry come from the one table
:data:`SCALING`, keyed by (quantity, row translational?, column translational?), the way
capytaine keeps WAMIT's k = 3/4/5 in one ``K_LOOKUP``.

Frames and reference points are named constants, never prose: WAMIT's body axes have z up
(shared reference ``wamit.md`` §1); conversion to Fossen's body frame and moving the
reference point are pipeline work and use :data:`WAMIT_TO_FOSSEN`.  The per-frequency
coefficients of a WAMIT run, its ``.out`` summary and its panel geometry are
:mod:`.wamit_records`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, Mapping

import numpy as np

from .errors import ConventionError
from .records import DOFS, frozen_array

Quantity = Literal["added_mass", "radiation_damping", "hydrostatic_restoring"]
ADDED_MASS: Quantity = "added_mass"
RADIATION_DAMPING: Quantity = "radiation_damping"
HYDROSTATIC_RESTORING: Quantity = "hydrostatic_restoring"

#: WAMIT body axes: x as in the geometry file, z vertical positive up, right-handed (y to
#: port when x points forward); origin at the body-axis origin XBODY (WAMIT manual Ch. 3).
WAMIT_ZUP = "wamit-zup"
#: Fossen's body frame: x forward, y starboard, z down (Fossen 2021, Ch. 2).
FOSSEN_BODY = "fossen-body"
#: The file does not say which axes it uses (MCC): the pipeline must be told.
FRAME_UNSTATED = "unstated"
FRAMES = (WAMIT_ZUP, FOSSEN_BODY, FRAME_UNSTATED)

#: The point WAMIT's modes 4-6 and all its coefficients refer to (WAMIT manual Ch. 3).
WAMIT_ORIGIN = "WAMIT body-axis origin (XBODY)"
POINT_UNSTATED = "unstated"

#: diag(T) with A_fossen = T A_wamit T, T = T^-1 (MSS ``wamit2vessel.m``, ``Tscale``).
WAMIT_TO_FOSSEN = (1.0, -1.0, -1.0, 1.0, -1.0, -1.0)

#: Positive added mass, Fossen's M_A = -[X_udot ...]; every record stores this form.
SIGN_POSITIVE = "positive"
#: Hydrodynamic-derivative form (X_udot < 0), as seed 002 eq. 11 prints it.
SIGN_DERIVATIVE = "derivative"

SI = "SI"
NONDIMENSIONAL = "nondimensional"

#: PER codes of a WAMIT ``.1`` file (shared reference ``wamit.md`` §2.1): any negative
#: value is the zero-frequency limit, 0 the infinite-frequency limit, whatever IPEROUT is.
PER_ZERO_FREQUENCY = -1.0
PER_INFINITE_FREQUENCY = 0.0

#: (quantity, row translational?, column translational?) -> (k, SI unit).  Dimensional
#: value = rho L^k x nondimensional, times omega for damping and g for restoring
#: (WAMIT manual Ch. 3; HydroDyn ``RdtnDim``/``SttcDim``; MSS ``scaleA``).
SCALING: Mapping[tuple[str, bool, bool], tuple[int, str]] = {
    (ADDED_MASS, True, True): (3, "kg"),
    (ADDED_MASS, True, False): (4, "kg.m"),
    (ADDED_MASS, False, True): (4, "kg.m"),
    (ADDED_MASS, False, False): (5, "kg.m^2"),
    (RADIATION_DAMPING, True, True): (3, "kg/s"),
    (RADIATION_DAMPING, True, False): (4, "kg.m/s"),
    (RADIATION_DAMPING, False, True): (4, "kg.m/s"),
    (RADIATION_DAMPING, False, False): (5, "kg.m^2/s"),
    (HYDROSTATIC_RESTORING, True, True): (2, "N/m"),
    (HYDROSTATIC_RESTORING, True, False): (3, "N"),
    (HYDROSTATIC_RESTORING, False, True): (3, "N"),
    (HYDROSTATIC_RESTORING, False, False): (4, "N.m"),
}


def translational(mode: int) -> bool:
    """Whether 0-based mode ``mode`` is a translation (surge, sway, heave of its body)."""
    return mode % 6 < 3


def _table(quantity: str, n: int, what: int) -> list[list]:
    return [[SCALING[(quantity, translational(i), translational(j))][what] for j in range(n)]
            for i in range(n)]


def exponents(quantity: str, n: int) -> np.ndarray:
    """The exponent k of L for every entry of an n x n matrix (HydroDyn: mode mod 6)."""
    return np.array(_table(quantity, n, 0), dtype=int)


def si_units(quantity: str, n: int) -> tuple[tuple[str, ...], ...]:
    """The SI unit of every entry of an n x n matrix of ``quantity``."""
    return tuple(tuple(row) for row in _table(quantity, n, 1))


def scale(quantity: str, n: int, rho: float, length: float, omega: float | None = None,
          gravity: float | None = None) -> np.ndarray:
    """Factors F with dimensional = F x nondimensional (WAMIT manual Ch. 3).

    A = rho L^k Abar, B = rho omega L^k Bbar, C = rho g L^k Cbar; ``rho`` [kg/m^3],
    ``length`` = ULEN [m], ``omega`` [rad/s], ``gravity`` [m/s^2].
    """
    factor = rho * np.power(float(length), exponents(quantity, n))
    if quantity == RADIATION_DAMPING:
        factor = factor * omega
    elif quantity == HYDROSTATIC_RESTORING:
        factor = factor * gravity
    return factor


def dof_labels(n: int) -> tuple[str, ...]:
    """``surge … yaw`` for one body; ``surge1 … yaw2`` for several."""
    if n == 6:
        return DOFS
    return tuple(f"{DOFS[i % 6]}{i // 6 + 1}" for i in range(n))


def check_positive(value, name: str, path: str | None, hint: str) -> float:
    """A finite positive physical input (rho, L, g), or a ConventionError."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConventionError(f"{name} = {value!r} is not a number", path, hint=hint) from None
    if not math.isfinite(v) or v <= 0.0:
        raise ConventionError(f"{name} = {v!r} must be finite and positive", path, hint=hint)
    return v


@dataclass(frozen=True, eq=False)
class Matrix6:
    """A 6N x 6N matrix of one quantity, e.g. the added mass M_A of N bodies.

    ``values`` [SI units of :func:`si_units`, or nondimensional]; ``lines`` holds the file
    line of every entry (0 = not written, e.g. omitted by a symmetry plane) and ``present``
    says which entries the file wrote.  ``omega`` [rad/s] is 0 or inf for the zero- and
    infinite-frequency limits and None for a frequency-independent matrix.
    """
    values: np.ndarray
    quantity: Quantity
    frame: str
    reference_point: str
    units: str
    source: str
    format: str
    lines: np.ndarray
    present: np.ndarray
    omega: float | None = None
    sign: str = SIGN_POSITIVE
    sign_in_file: str = SIGN_POSITIVE
    provenance: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self):
        values = frozen_array(self.values)
        n = values.shape[0] if values.ndim == 2 else 0
        if values.ndim != 2 or values.shape != (n, n) or n == 0 or n % 6:
            raise ValueError(f"a Matrix6 is 6N x 6N, not {values.shape}")
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "lines", frozen_array(self.lines, np.int64))
        object.__setattr__(self, "present", frozen_array(self.present, bool))
        object.__setattr__(self, "provenance", dict(self.provenance))

    @property
    def n(self) -> int:
        return self.values.shape[0]

    @property
    def n_bodies(self) -> int:
        return self.n // 6

    @property
    def dofs(self) -> tuple[str, ...]:
        return dof_labels(self.n)

    def unit(self, i: int, j: int) -> str:
        """The unit of entry (i, j), 0-based."""
        if self.units != SI:
            return "-"
        return SCALING[(self.quantity, translational(i), translational(j))][1]

    def line(self, i: int, j: int) -> int | None:
        """The file line of entry (i, j), 0-based; None when the file did not write it."""
        return int(self.lines[i, j]) or None

    def isclose(self, other: "Matrix6", rtol: float = 1e-9, atol: float = 0.0) -> bool:
        """Same conventions and numerically equal values (numpy ``isclose`` rules)."""
        same = (self.quantity, self.frame, self.reference_point, self.units, self.sign) == (
            other.quantity, other.frame, other.reference_point, other.units, other.sign)
        return bool(same and self.values.shape == other.values.shape
                    and np.allclose(self.values, other.values, rtol=rtol, atol=atol))
