"""``rigid-body``: the spec's rigid-body block, which every command that needs M_RB reads."""
from __future__ import annotations

import copy

import numpy as np

from auvmodel.parsers.errors import SpecError

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.core.ownership import put_block
from auvmodel.pipeline.stages.added_mass_spec import refresh_totals
from auvmodel.pipeline.vehicle.rigid_body import RigidBody, about_reference, inertia_tensor, mass_matrix

OWNER = "rigid-body"
PRODUCTS_CONVENTION = ("Fossen: I = [[Ix, -Ixy, -Ixz], [-Ixy, Iy, -Iyz], [-Ixz, -Iyz, Iz]] "
                       "with Ixy = integral of x y dm (positive integrals)")


def rigid_body_block(mass: float, r_g, moments, products=(0.0, 0.0, 0.0),
                     products_sign: str = "fossen", about: str = "cg",
                     volume: float | None = None, r_b=None, rho: float | None = None,
                     g: float | None = None, dimensions=None,
                     tolerances: dict | None = None) -> dict:
    """The block: M_RB about the spec's reference point, W and B when ρ, g and ∇ are known."""
    if mass <= 0:
        raise SpecError("the mass must be positive [kg]")
    if any(m <= 0 for m in moments):
        raise SpecError("the principal moments Ix, Iy, Iz must be positive [kg m^2]")
    tensor = inertia_tensor(moments, products, products_sign)
    inertia_o = about_reference(mass, r_g, tensor, about)
    body = RigidBody(mass, np.asarray(r_g, float), inertia_o, volume,
                     None if r_b is None else np.asarray(r_b, float))
    if np.any(np.linalg.eigvalsh(body.inertia_g) <= 0):
        raise SpecError("the inertia tensor about the CG is not positive definite",
                        hint="check the products of inertia and their sign convention "
                             "(--products-sign)")
    block = {"owner": OWNER, "mass": mass, "r_g": list(map(float, r_g)),
             "inertia_about_reference": inertia_o.tolist(),
             "inertia_about_cg": body.inertia_g.tolist(),
             "inertia_given_about": about, "products_of_inertia": PRODUCTS_CONVENTION,
             "mass_matrix": mass_matrix(body).tolist(),
             "volume": volume, "r_b": None if r_b is None else list(map(float, r_b))}
    if dimensions is not None:      # overall length, width, height [m]
        if len(dimensions) != 3 or any(d <= 0 for d in dimensions):
            raise SpecError("the dimensions must be three positive lengths L W H [m]")
        block["dimensions"] = list(map(float, dimensions))
    if tolerances:                  # intervals the uncertainty study samples (± each)
        tol = {k: (list(map(float, v)) if isinstance(v, (list, tuple)) else float(v))
               for k, v in tolerances.items() if v is not None}
        if any(x < 0 for v in tol.values() for x in (v if isinstance(v, list) else [v])):
            raise SpecError("rigid-body tolerances must be non-negative (they are ± widths)")
        block["tolerances"] = {**tol, "units": {"mass_percent": "%", "inertia_percent":
                                                "% of each principal moment about the CG",
                                                "cg": "m", "cb": "m"}}
    if g is not None:
        block["weight"] = mass * g
        if volume is not None and rho is not None:
            block["buoyancy"] = rho * g * volume
    return block


def put_rigid_body(spec: dict | None, command: str, rho=None, g=None, **kwargs) -> dict:
    """A new spec with the rigid-body block (and the fluid's ρ, g where the spec had none)."""
    out = copy.deepcopy(spec) if spec is not None else specs.new_spec()
    fluid = out["fluid"]
    for key, value in (("rho", rho), ("g", g)):
        if value is not None:
            if fluid.get(key) is not None and not np.isclose(fluid[key], value):
                raise SpecError(f"--{key} {value:g} disagrees with the spec's fluid {key} = "
                                f"{fluid[key]:g}", hint="drop the option or start a new spec")
            fluid[key] = value
    out = put_block(out, "rigid_body", None,
                    rigid_body_block(rho=fluid.get("rho"), g=fluid.get("g"), **kwargs), OWNER)
    refresh_totals(out)
    specs.record_command(out, command, [])
    return out


def rigid_body_report(spec: dict) -> str:
    """What the block means for a control engineer: mass, CG, CB, W, B, W − B and the
    restoring arm.  A submerged body's righting moment is B·BG·sin φ (or θ) with
    BG = z_G − z_B (z down; positive: CG below CB, stable); its waterplane is zero, so the
    metacentric heights reduce to GM_T = GM_L = BG (Fossen 2021 §4.1 with BM = 0)."""
    rb = spec.get("rigid_body") or {}
    fluid = spec.get("fluid") or {}
    lines = [f"mass {rb['mass']:.6g} kg, CG [{_xyz(rb['r_g'])}] m "
             f"(about {((spec.get('frame') or {}).get('reference_point') or {}).get('name', 'the reference point')})"]
    if rb.get("r_b") is not None:
        lines.append(f"CB [{_xyz(rb['r_b'])}] m, volume "
                     + ("unknown" if rb.get("volume") is None else f"{rb['volume']:.6g} m^3"))
    w, b = rb.get("weight"), rb.get("buoyancy")
    if w is None:
        lines.append("W, B: unknown (give --g, and --rho with --volume, for W = m g, B = rho g V)")
    else:
        lines.append(f"W = m g = {w:.6g} N (g = {fluid.get('g'):.6g} m/s^2)")
        if b is None:
            lines.append("B: unknown (needs --rho and --volume)")
        else:
            net = w - b
            net = 0.0 if abs(net) <= 1e-9 * max(abs(w), abs(b)) else net   # rounding only
            trim = ("heavy: sinks" if net > 0 else "light: rises" if net < 0 else
                    "neutrally buoyant")
            lines.append(f"B = rho g V = {b:.6g} N (rho = {fluid.get('rho'):.6g} kg/m^3)")
            lines.append(f"W - B = {net:.6g} N ({trim}; {100 * net / w:.3g} % of W)"
                         if net else f"W - B = 0 N ({trim})")
    if rb.get("r_b") is not None:
        bg = float(rb["r_g"][2]) - float(rb["r_b"][2])
        state = "stable" if bg > 0 else "unstable" if bg < 0 else "neutral"
        lines.append(f"BG = z_G - z_B = {bg:.6g} m ({state} in roll and pitch; fully "
                     "submerged: no waterplane, so GM_T = GM_L = BG)")
        if b is not None:
            lines.append(f"righting moment B BG sin(angle) = {b * bg:.6g} N m x sin(phi or theta)")
    else:
        lines.append("BG: unknown (give --cb for the restoring arm)")
    return "\n".join(lines) + "\n"


def _xyz(v) -> str:
    return ", ".join(f"{float(x):.6g}" for x in v)
