"""The parameters of trajectory identification and the equation's regressors.

θ has 21 slots (a fit uses the ones its log excites)::

    0–5    (M_RB + M_A)_ii             [kg | kg m^2]
    6–11   D_L,i                       [N s/m | N m s/rad]
    12–17  D_Q,i                       [N s²/m² | N m s²]
    18     W − B, net weight           [N]    (heave; also surge and sway through the attitude)
    19     z_g W − z_b B = W·GM_T      [N m]  (roll stiffness)
    20     z_g W − z_b B = W·GM_L      [N m]  (pitch stiffness)

The restoring slots are those of Fossen (2021) eq. 4.6 with the centres of gravity and
buoyancy on one vertical (x_g = x_b, y_g = y_b): per unit of each, g(η) is

    W − B:      [sin θ, −cos θ sin φ, −cos θ cos φ, 0, 0, 0]
    W·GM_T:     [0, 0, 0, cos θ sin φ, 0, 0]
    W·GM_L:     [0, 0, 0, 0, sin θ, 0]

and the model is  M ν̇ + C(ν)ν + D_L ν + D_Q |ν|ν + g(η) = τ, linear in θ.  Without a logged
attitude the vehicle is taken as level (W − B acts in heave alone).
"""
from __future__ import annotations

import numpy as np

from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.experiments.replay import coriolis_force

TERMS = ("inertia", "linear", "quadratic")
RESTORING = ("heave.net_weight", "roll.stiffness", "pitch.stiffness")
N_DYN, N_PAR = 18, 21


def name(k: int) -> str:
    return f"{DOFS[k % 6]}.{TERMS[k // 6]}" if k < N_DYN else RESTORING[k - N_DYN]


def restoring_basis(attitude: np.ndarray | None, n: int) -> np.ndarray:
    """(n, 6, 3) g(η) per unit of W − B, W·GM_T, W·GM_L (module docstring)."""
    out = np.zeros((n, 6, 3))
    if attitude is None:
        out[:, 2, 0] = -1.0
        return out
    sf, cf = np.sin(attitude[:, 0]), np.cos(attitude[:, 0])
    st, ct = np.sin(attitude[:, 1]), np.cos(attitude[:, 1])
    out[:, 0, 0], out[:, 1, 0], out[:, 2, 0] = st, -ct * sf, -ct * cf
    out[:, 3, 1] = ct * sf
    out[:, 4, 2] = st
    return out


def regressors(nu: np.ndarray, nu_d: np.ndarray, active: list[int],
               basis: np.ndarray) -> np.ndarray:
    """(n, 6, 21) ∂τ_i/∂θ_k of the model (module docstring)."""
    n = nu.shape[0]
    phi = np.zeros((n, 6, N_PAR))
    for j in active:
        unit = np.zeros((1, 6))
        unit[0, j] = 1.0
        phi[:, :, j] = coriolis_force(unit, nu[None])[0]
        phi[:, j, j] += nu_d[:, j]
        phi[:, j, 6 + j] = nu[:, j]
        phi[:, j, 12 + j] = np.abs(nu[:, j]) * nu[:, j]
    phi[:, :, N_DYN:] = basis
    return phi


def full_vector(theta: np.ndarray, cols: list[int]) -> np.ndarray:
    """(…, 21) θ with the unfitted slots filled: mass 1 (a placeholder for a held DOF), the
    rest 0."""
    theta = np.asarray(theta, float)
    full = np.zeros(theta.shape[:-1] + (N_PAR,))
    full[..., :6] = 1.0
    full[..., cols] = theta
    return full


def restoring_columns(active: list[int], attitude_moves: dict[str, bool]) -> tuple[list[int],
                                                                               list[str]]:
    """The restoring slots a fit can estimate, and a statement for each one it cannot.

    W − B needs heave excited; W·GM_T and W·GM_L need the attitude logged and roll/pitch
    moving (``attitude_moves``: "roll", "pitch" → φ or θ RMS above 1°)."""
    cols, held = [], []
    if 2 in active:
        cols.append(N_DYN)
    else:
        held.append("W - B: heave not excited; taken as 0 (neutral buoyancy)")
    for k, (dof, j, sym) in enumerate((("roll", 3, "W GM_T"), ("pitch", 4, "W GM_L"))):
        if j in active and attitude_moves.get(dof):
            cols.append(N_DYN + 1 + k)
        elif j not in active:
            held.append(f"{sym}: {dof} not excited; not estimated")
        else:
            held.append(f"{sym}: the log has no {('phi', 'theta')[k]} that moves more than "
                        f"1 deg; not estimated (taken as 0: the {dof} stiffness is held "
                        "from the spec when a spec is validated)")
    return cols, held
