"""``thrusters``: a thruster layout into the spec's ``actuators`` block, and what uses it.

The block (owner ``thrusters``) holds per thruster its position (Fossen axes about the
spec's reference point) and unit direction, the thrust curve's numbers (a bollard table's
points, or the coefficients of a fit), the command and thrust limits and the time constant,
with the input files' hashes; and, derived when it is written, T, its rank, the DOFs it
controls and the attainable wrench (``auvmodel.pipeline.control.allocation``).

The other stages read it through :func:`actuator_chain` (``simulate`` and ``simulate
--mission`` command the thrusters through it), :func:`attainable_limit` (``compensate``'s
default ``--limit``) and :func:`linear_document` (``linearize``'s thruster inputs B·T).
"""
from __future__ import annotations

import math

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import ParseError, SpecError
from auvmodel.parsers.records import DOFS
from auvmodel.parsers.thruster_layout import ThrusterEntry, ThrusterLayout

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.core.ownership import put_block
from auvmodel.pipeline.core.provenance import InputFile
from auvmodel.pipeline.control.allocation import (Priority, allocate, attainable_wrench,
                                                  controllability)
from auvmodel.pipeline.simulation.actuated import ActuatorChain
from auvmodel.pipeline.vehicle.thrusters import (Thrusters, curve_from_block,
                                                 thrusters_from_block)

OWNER = "thrusters"
CONVENTIONS = {
    "position": "m, Fossen body axes (x fwd, y stbd, z down) about frame.reference_point",
    "direction": "unit vector; positive thrust pushes the vehicle along it",
    "thrust": "N, positive along the direction",
    "command": "signed, in the thruster's own units; 0 gives no thrust",
    "matrix": "tau = T f, column i = [d_i; r_i x d_i] (Fossen 2021 sec. 11.2)",
    "curve": "table: PCHIP between (dead band, 0) and the measured points, never "
             "extrapolated; quadratic: k n|n|; gz: C rho D^4 w|w| (gz-sim Thruster)",
}


def _curve_block(e: ThrusterEntry, rho: float | None) -> dict:
    if e.curve == "table":
        side = {}
        for label, c in (("forward", e.bollard.forward), ("reverse", e.bollard.reverse)):
            side[label] = None if c is None else {"commands": c.commands.tolist(),
                                                  "thrust": c.thrust.tolist()}
        return {"kind": "table", "dead_band": e.dead_band, **side}
    if e.curve == "quadratic":
        return {"kind": "quadratic", "k_forward": e.quadratic[0], "k_reverse": e.quadratic[1]}
    c, dia, rho_e = e.gz
    if rho_e is None and rho is None:
        raise SpecError("gz-sim's thrust law needs the fluid density",
                        hint="give `fluid_density:` on the thruster or the spec's fluid.rho")
    return {"kind": "gz", "thrust_coefficient": c, "propeller_diameter": dia,
            "fluid_density": rho_e if rho_e is not None else rho}


def thruster_block(e: ThrusterEntry, rho: float | None = None) -> dict:
    """One thruster's block: curve numbers, command limits (the table's range unless
    given) and the thrust limits they give (narrowed by given thrust limits)."""
    curve_b = _curve_block(e, rho)
    curve = curve_from_block(curve_b)
    lo_dom, hi_dom = curve.command_range
    notes = [e.direction_note] if e.direction_note else []
    if e.command_limits is not None:
        c_lo, c_hi = e.command_limits
        if c_lo < lo_dom - 1e-12 or c_hi > hi_dom + 1e-12:
            raise SpecError(f"command_limits [{c_lo:g}, {c_hi:g}] reach beyond the thrust "
                            f"table ({lo_dom:g} to {hi_dom:g})",
                            hint="the table is never extrapolated: measure further or "
                                 "narrow the limits")
    elif e.curve == "table":
        c_lo, c_hi = lo_dom, hi_dom
    elif e.thrust_limits is not None:
        c_lo, c_hi = curve.command(e.thrust_limits[0]), curve.command(e.thrust_limits[1])
    else:
        raise SpecError(f"thruster '{e.name}' has a fitted curve and no limits",
                        hint="give `command_limits:` or `thrust_limits:` (a fit has no end)")
    if not c_lo <= 0.0 <= c_hi:
        raise SpecError(f"command_limits [{c_lo:g}, {c_hi:g}] must include 0 (no thrust)",
                        hint="commands are signed, 0 = stopped")
    f_lo, f_hi = curve.thrust(c_lo), curve.thrust(c_hi)
    if e.thrust_limits is not None:
        f_lo, f_hi = max(f_lo, e.thrust_limits[0]), min(f_hi, e.thrust_limits[1])
    if f_hi <= 0:
        raise SpecError(f"thruster '{e.name}' gives no forward thrust inside its limits")
    return {"position": list(e.position), "direction": list(e.direction),
            "command_unit": e.command_unit, "command_limits": [float(c_lo), float(c_hi)],
            "thrust_limits": [float(f_lo), float(f_hi)], "time_constant": e.time_constant,
            "curve": curve_b, "notes": notes}


def derived(thrusters: Thrusters) -> dict:
    """T, its rank, the controlled DOFs and the attainable wrench (for the block)."""
    T = thrusters.matrix
    ctl = controllability(T)
    aw = attainable_wrench(T, thrusters.f_min, thrusters.f_max)
    return {"names": list(thrusters.names), "configuration_matrix": T.tolist(),
            "rank": ctl.rank, "controlled": list(ctl.controlled),
            "uncontrolled": list(ctl.uncontrolled),
            "attainable_wrench": {d: {"min": aw[d].minimum, "max": aw[d].maximum} for d in DOFS}}


def actuators_block(layout: ThrusterLayout, rho: float | None = None) -> dict:
    """The ``actuators`` block of a layout; errors name the layout's line."""
    thrusters, inputs = {}, [InputFile.of(layout.path, "thruster-layout").record()]
    for e in layout.thrusters:
        try:
            thrusters[e.name] = thruster_block(e, rho)
        except SpecError as exc:
            raise ParseError(exc.message, layout.path, e.line, hint=exc.hint) from None
        if e.bollard is not None:
            rec = InputFile.of(e.bollard.path, "propeller-thrust").record()
            if rec not in inputs:
                inputs.append(rec)
            thrusters[e.name]["bollard"] = rec["path"]
    block = {"conventions": dict(CONVENTIONS), "thrusters": thrusters}
    block.update(derived(thrusters_from_block(block)))
    block["inputs"] = inputs
    return block


def put_actuators(spec: dict | None, layout_path: str, command: str) -> dict:
    """A new spec with the layout's ``actuators`` block (owner ``thrusters``)."""
    layout = registry.read(layout_path, format="thruster-layout")
    out = spec if spec is not None else specs.new_spec(layout.vehicle)
    block = actuators_block(layout, (out.get("fluid") or {}).get("rho"))
    block["owner"] = OWNER
    out = put_block(out, "actuators", None, block, OWNER)
    notes = [f"thruster {n}: {x}" for n, t in block["thrusters"].items() for x in t["notes"]]
    specs.record_command(out, command, notes)
    return out


def spec_thrusters(spec: dict) -> Thrusters | None:
    block = spec.get("actuators")
    return None if not block else thrusters_from_block(block)


def actuator_chain(spec: dict, priority: Priority = "direction") -> ActuatorChain | None:
    """The spec's thrusters commanded through the bounded allocation, or None."""
    th = spec_thrusters(spec)
    if th is None:
        return None
    T, lo, hi = th.matrix, th.f_min, th.f_max
    return ActuatorChain(th, lambda tau: allocate(T, tau, lo, hi, priority).thrust)


def attainable_limit(spec: dict | None, dof: str) -> float | None:
    """The symmetric limit |τ_dof| ≤ min(max, −min) of the attainable wrench with the other
    DOFs at zero [N | N m]; None without thrusters or when the DOF is not controlled."""
    th = None if spec is None else spec_thrusters(spec)
    if th is None:
        return None
    lim = attainable_wrench(th.matrix, th.f_min, th.f_max)[dof]
    value = min(lim.maximum, -lim.minimum)
    return value if value > 0 else None


def linear_document(spec: dict, v, nu0=None, eta0=None, dofs=None) -> dict:
    """``linearize``'s document, with the thruster inputs when the spec has thrusters:
    u_f = f (thrust per thruster [N]) enters as ẋ = A x + (B·T) u_f."""
    from auvmodel.pipeline.control.linear_models import linear_model_document
    doc = linear_model_document(v, nu0, eta0, dofs)
    th = spec_thrusters(spec)
    if th is not None:
        b = np.asarray(doc["nominal"]["B"], float) @ th.matrix
        doc["thruster_inputs"] = {
            "inputs": list(th.names), "B": b.tolist(), "T": th.matrix.tolist(),
            "thrust_limits": [list(t.thrust_limits) for t in th.thrusters],
            "convention": "dx/dt = A x + (B T) f, f the thrust of each thruster [N] "
                          "(tau = T f); the same A as the tau-driven model"}
    return doc


def yaw_limit_default(spec: dict | None, given: float | None, fallback: float = 1.0) -> float:
    """The mission's yaw-moment saturation: as given, else the attainable yaw torque."""
    if given is not None:
        return given
    value = attainable_limit(spec, "yaw")
    return fallback if value is None or not math.isfinite(value) else value


__all__ = ["OWNER", "actuators_block", "actuator_chain", "attainable_limit", "derived",
           "linear_document", "put_actuators", "spec_thrusters", "thruster_block",
           "yaw_limit_default"]
