"""The speed envelope: the steady speed each DOF reaches at its attainable force.

At steady speed the thrust balances the damping, D_L·u + D_Q·u|u| = X (the spec's
τ_damp = −(D_L + D_Q|ν|)ν for one DOF, other DOFs at rest), so with X the largest force the
thrusters make on the DOF with the others at zero (:func:`auvmodel.pipeline.control.
allocation.attainable_wrench`) the forward speed is

    u = 2X / (D_L + √(D_L² + 4·D_Q·X))          (the root of D_Q u² + D_L u − X = 0)

and the reverse speed the same with the smallest (negative) force.  The form above is the
usual (−D_L + √(D_L² + 4 D_Q X)) / (2 D_Q) without its cancellation for a small D_Q, and
holds for D_Q = 0 (u = X/D_L).  u falls as either coefficient rises, so the damping margins'
intervals [D_L,lo, D_L,hi] × [D_Q,lo, D_Q,hi] give the speed interval
[u(D_L,hi, D_Q,hi), u(D_L,lo, D_Q,lo)].  Bollard thrust overstates the thrust at speed (thrust
deduction, seed 000 §4): these are upper bounds when the curves are bollard tables.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from auvmodel.parsers.records import DOFS, ROTATIONAL

from auvmodel.pipeline.control.allocation import DofLimit


def steady_speed(linear: float, quadratic: float, force: float) -> float:
    """u with D_L·u + D_Q·u|u| = X [m/s | rad/s]; ±inf without damping, 0 for X = 0."""
    if force == 0:
        return 0.0
    x = abs(force)
    if linear <= 0 and quadratic <= 0:
        return math.copysign(math.inf, force)
    return math.copysign(2.0 * x / (linear + math.sqrt(linear * linear + 4.0 * quadratic * x)),
                         force)


@dataclass(frozen=True)
class SpeedLimit:
    """One DOF's steady speeds at its attainable force, both directions, with intervals."""
    dof: str
    force_max: float                          # [N | N m]
    force_min: float
    speed_max: float | None                   # [m/s | rad/s]; None: no damping or force
    speed_min: float | None
    speed_max_interval: tuple[float, float] | None
    speed_min_interval: tuple[float, float] | None
    damping: tuple[float, float] | None       # nominal (D_L, D_Q)
    note: str | None = None

    @property
    def unit(self) -> str:
        return "rad/s" if self.dof in ROTATIONAL else "m/s"


def _interval(force, lin_iv, quad_iv) -> tuple[float, float] | None:
    if lin_iv is None or quad_iv is None:
        return None
    a = steady_speed(max(lin_iv), max(quad_iv), force)
    b = steady_speed(min(lin_iv), min(quad_iv), force)
    return (min(a, b), max(a, b))


def speed_envelope(limits: dict[str, DofLimit], linear, quadratic,
                   intervals: dict | None = None) -> dict[str, SpeedLimit]:
    """Per DOF the steady speeds at the attainable force (module docstring).

    Parameters
    ----------
    limits : the attainable wrench, per DOF (``attainable_wrench``).
    linear, quadratic : the nominal D_L and D_Q per DOF (6 each, positive D entries).
    intervals : DOF → ((D_L lo, hi), (D_Q lo, hi)), the damping margins, when known.
    """
    out = {}
    for k, dof in enumerate(DOFS):
        lim = limits[dof]
        dl, dq = float(linear[k]), float(quadratic[k])
        lin_iv, quad_iv = (intervals or {}).get(dof, (None, None))
        note = None
        if lim.maximum == 0 and lim.minimum == 0:
            out[dof] = SpeedLimit(dof, 0.0, 0.0, None, None, None, None, (dl, dq),
                                  "no thruster makes a pure force on this DOF")
            continue
        if dl <= 0 and dq <= 0:
            out[dof] = SpeedLimit(dof, lim.maximum, lim.minimum, None, None, None, None,
                                  None, "no damping in the spec: no steady speed")
            continue
        top, low = steady_speed(dl, dq, lim.maximum), steady_speed(dl, dq, lim.minimum)
        iv_top, iv_low = (_interval(f, lin_iv, quad_iv) for f in (lim.maximum, lim.minimum))
        if iv_top is not None and not iv_top[0] - 1e-12 <= top <= iv_top[1] + 1e-12:
            note = ("the nominal damping lies outside its sources' interval (an override): "
                    "the nominal speed is outside the speed interval")
        out[dof] = SpeedLimit(dof, lim.maximum, lim.minimum, top, low, iv_top, iv_low,
                              (dl, dq), note)
    return out


__all__ = ["SpeedLimit", "speed_envelope", "steady_speed"]
