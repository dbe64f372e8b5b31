"""Every uncertain number of a vehicle spec as one list of intervals, and the ensemble of
vehicles a set of samples of them gives.

Where each interval comes from (and what it is called in the output):

* damping, per DOF and term: the merged ``interval`` (the span of the sources), widened to
  include the nominal when an override puts it outside;
* a compensated DOF: for the linear plant the controller sees, D_LA + δ with δ over its
  range — δ(x) = (D_N − D_ND)|x| + (D_L − D_LD) (seed 000 eq. 22) taken over the operating
  range *and* over the damping intervals (the paper's Table 11 uses the nominal alone);
  the nonlinear simulations sample D_L and D_N themselves and apply the compensator's fixed
  model;
* added mass, per entry: the span of the sources (``added_mass.margin``), which already
  includes a source's stated ``uncertainty_percent``; a symmetric pair (i, j), (j, i) is one
  parameter (both entries move by the same fraction of their intervals);
* rigid body: ``rigid_body.tolerances`` (mass and principal inertia in percent, CG and CB
  in metres, ±); a quantity without a stated tolerance is exact, and the list says so.

Every interval is sampled uniformly: nothing is known about where inside it the truth lies.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.vehicle.ensemble import Ensemble, ensemble_of
from auvmodel.pipeline.vehicle.plant import Vehicle

AXES = ("x", "y", "z")
MOMENTS = ("Ix", "Iy", "Iz")


@dataclass(frozen=True)
class Parameter:
    """One uncertain number: nominal, interval [low, high], unit, and where it comes from."""
    name: str
    nominal: float
    low: float
    high: float
    unit: str
    basis: str

    @property
    def width(self) -> float:
        return self.high - self.low

    def as_block(self) -> dict:
        return {"name": self.name, "nominal": self.nominal, "interval": [self.low, self.high],
                "unit": self.unit, "basis": self.basis}


@dataclass(frozen=True)
class ParameterSet:
    """The uncertain parameters of one spec, and the quantities taken as exact."""
    parameters: tuple[Parameter, ...]
    exact: tuple[tuple[str, str], ...]              # (quantity, why it is exact)
    compensated: tuple[str, ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    @property
    def low(self) -> np.ndarray:
        return np.array([p.low for p in self.parameters])

    @property
    def high(self) -> np.ndarray:
        return np.array([p.high for p in self.parameters])

    @property
    def nominal(self) -> np.ndarray:
        return np.array([p.nominal for p in self.parameters])

    def index(self, name: str) -> int:
        return self.names.index(name)

    def select(self, names) -> "ParameterSet":
        """Only the named parameters stay uncertain (the others are fixed at nominal)."""
        keep = [p for p in self.parameters if p.name in set(names)]
        gone = tuple((p.name, "fixed at its nominal for this study") for p in self.parameters
                     if p.name not in set(names))
        return ParameterSet(tuple(keep), self.exact + gone, self.compensated)

    def narrowed(self, name: str, factor: float = 0.5) -> "ParameterSet":
        """The set with one interval narrowed by ``factor`` about its nominal."""
        out = []
        for p in self.parameters:
            if p.name == name:
                p = replace(p, low=p.nominal - factor * (p.nominal - p.low),
                            high=p.nominal + factor * (p.high - p.nominal))
            out.append(p)
        return ParameterSet(tuple(out), self.exact, self.compensated)

    def scale(self, unit: np.ndarray) -> np.ndarray:
        """Unit-cube samples (N, D) → parameter values (N, D)."""
        return self.low + np.asarray(unit, float) * (self.high - self.low)


def _unit(dof: str, term: str) -> str:
    rot = DOFS.index(dof) >= 3
    return {("linear", False): "N s/m", ("quadratic", False): "N s^2/m^2",
            ("linear", True): "N m s/rad", ("quadratic", True): "N m s^2/rad^2"}[term, rot]


def _hull(lo: float, hi: float, nominal: float) -> tuple[float, float, str]:
    if lo <= nominal <= hi:
        return lo, hi, ""
    return min(lo, nominal), max(hi, nominal), "; widened to include the nominal (an override)"


def delta_over_intervals(spec: dict, dof: str) -> tuple[float, float] | None:
    """δ's range for a compensated DOF over its operating range and the damping intervals
    (seed 000 eq. 22; δ is affine in |x| and in (D_L, D_N), so its extremes are at corners)."""
    comp = (spec.get("compensator") or {}).get(dof)
    entry = (spec.get("damping") or {}).get(dof)
    if not comp or not entry or not entry.get("nominal"):
        return None
    nom, margin = entry["nominal"], entry.get("margin") or {}
    lin = [nom["linear"]] + list((margin.get("linear") or {}).get("interval") or [])
    quad = [nom["quadratic"]] + list((margin.get("quadratic") or {}).get("interval") or [])
    lo_x, hi_x = comp["range"]
    xs = [abs(lo_x), abs(hi_x)] + ([0.0] if lo_x <= 0 <= hi_x else [])
    model = comp["model"]
    deltas = [(q - model["quadratic"]) * x + (ln - model["linear"])
              for q in quad for ln in lin for x in xs]
    return float(min(deltas)), float(max(deltas))


def parameters_from_spec(spec: dict, vehicle: Vehicle,
                         added_mass: str = "all") -> ParameterSet:
    """The spec's intervals as :class:`Parameter` rows (see the module docstring).

    Parameters
    ----------
    spec : the vehicle spec; vehicle : its model (``vehicle_from_spec``).
    added_mass : ``"all"`` entries (diagonal and symmetric pairs), ``"diagonal"`` only, or
        ``"none"``.
    """
    params, exact = [], []
    for k, dof in enumerate(DOFS):
        entry = (spec.get("damping") or {}).get(dof)
        if not entry or not entry.get("nominal"):
            continue
        margin = entry.get("margin") or {}
        single = margin.get("n_sources") == 1
        for term in ("linear", "quadratic"):
            name = f"damping.{dof}.{term}"
            iv = (margin.get(term) or {}).get("interval")
            nominal = float(entry["nominal"][term])
            if single or not iv:
                exact.append((name, "one source: spread not measured"))
                continue
            lo, hi, note = _hull(float(iv[0]), float(iv[1]), nominal)
            if hi <= lo:
                exact.append((name, "every source gives the same value"))
                continue
            params.append(Parameter(name, nominal, lo, hi, _unit(dof, term),
                                    "span of the damping sources" + note))
    compensated = []
    for dof in vehicle.compensators:
        rng = delta_over_intervals(spec, dof)
        if rng is not None and rng[1] > rng[0]:
            compensated.append(dof)
            params.append(Parameter(f"compensator.{dof}.delta", 0.0, min(rng[0], 0.0),
                                    max(rng[1], 0.0), _unit(dof, "linear"),
                                    "delta of seed 000 eq. 22 over the operating range and "
                                    "the damping intervals (linear plants only)"))
    params += _added_mass_parameters(spec, vehicle, added_mass, exact)
    params += _rigid_body_parameters(spec, vehicle, exact)
    return ParameterSet(tuple(params), tuple(exact), tuple(compensated))


def _added_mass_parameters(spec, vehicle, which, exact) -> list[Parameter]:
    margin = (spec.get("added_mass") or {}).get("margin") or {}
    if which == "none" or margin.get("interval_low") is None:
        exact.append(("added mass", "no interval in the spec (one source and no stated "
                                    "percentage)" if which != "none" else "not sampled"))
        return []
    lo, hi = np.array(margin["interval_low"]), np.array(margin["interval_high"])
    nom = vehicle.added_mass
    out = []
    for i in range(6):
        for j in range(i, 6):
            if which == "diagonal" and i != j:
                continue
            if hi[i, j] - lo[i, j] <= 0 and hi[j, i] - lo[j, i] <= 0:
                continue
            a, b, note = _hull(lo[i, j], hi[i, j], nom[i, j])
            if b <= a:          # the (i, j) entry is exact but (j, i) is not: rare, keep it
                continue
            name = (f"added_mass[{DOFS[i]}]" if i == j
                    else f"added_mass[{DOFS[i]},{DOFS[j]}]")
            unit = "kg" if i < 3 and j < 3 else ("kg m^2" if i >= 3 else "kg m")
            out.append(Parameter(name, float(nom[i, j]), float(a), float(b), unit,
                                 "span of the added-mass sources" + note
                                 + ("" if i == j else f" (moves ({DOFS[j]},{DOFS[i]}) alike)")))
    if which == "diagonal":
        exact.append(("added mass off-diagonal", "fixed at nominal (--added-mass diagonal)"))
    return out


def _rigid_body_parameters(spec, vehicle, exact) -> list[Parameter]:
    rb = spec.get("rigid_body") or {}
    tol = rb.get("tolerances") or {}
    body = vehicle.body
    out = []
    pct = tol.get("mass_percent")
    if pct:
        out.append(Parameter("rigid_body.mass", body.mass, body.mass * (1 - pct / 100),
                             body.mass * (1 + pct / 100), "kg", f"stated ±{pct:g} %"))
    else:
        exact.append(("rigid_body.mass", "no tolerance stated: exact"))
    pct = tol.get("inertia_percent")
    icg = body.inertia_g
    for k, name in enumerate(MOMENTS):
        if pct:
            out.append(Parameter(f"rigid_body.inertia.{name}", float(icg[k, k]),
                                 float(icg[k, k] * (1 - pct / 100)),
                                 float(icg[k, k] * (1 + pct / 100)), "kg m^2",
                                 f"stated ±{pct:g} % (about the CG)"))
    if not pct:
        exact.append(("rigid_body.inertia", "no tolerance stated: exact"))
    for key, vec, label in (("cg", body.r_g, "r_g"), ("cb", body.r_b, "r_b")):
        d = tol.get(key)
        if not d or not any(d):
            exact.append((f"rigid_body.{key}", "no tolerance stated: exact"))
            continue
        for k, axis in enumerate(AXES):
            if d[k] > 0:
                out.append(Parameter(f"rigid_body.{key}.{axis}", float(vec[k]),
                                     float(vec[k] - d[k]), float(vec[k] + d[k]), "m",
                                     f"stated ±{d[k]:g} m"))
    return out


def sample_ensemble(vehicle: Vehicle, pset: ParameterSet, values: np.ndarray,
                    hold: bool = True) -> Ensemble:
    """The N vehicles of N parameter rows (N, D); parameters not in the set stay nominal.

    The inertia is sampled about the CG and moved to the reference point with the sampled
    mass and CG (parallel axes, Fossen eq. 3.37); the weight scales with the mass (W = m g);
    the buoyancy is kept (the volume is not sampled).  ``hold``: DOFs without damping or
    restoring are held at zero (:func:`~auvmodel.pipeline.vehicle.ensemble.free_dofs`).
    """
    values = np.atleast_2d(np.asarray(values, float))
    n = values.shape[0]
    base = ensemble_of(vehicle, n, hold)
    col = {name: values[:, k] for k, name in enumerate(pset.names)}
    lin, quad = np.array(base.linear), np.array(base.quadratic)
    for k, dof in enumerate(DOFS):
        for arr, term in ((lin, "linear"), (quad, "quadratic")):
            if f"damping.{dof}.{term}" in col:
                arr[k] = col[f"damping.{dof}.{term}"]
    ma = np.array(base.added_mass)
    bounds = _am_bounds(pset, vehicle)
    for i in range(6):
        for j in range(i, 6):
            name = f"added_mass[{DOFS[i]}]" if i == j else f"added_mass[{DOFS[i]},{DOFS[j]}]"
            if name not in col:
                continue
            x = col[name]
            ma[i, j] = x
            if i != j:        # (j, i) moves alike, piecewise about the nominals, so the
                lo, hi = bounds[name]             # nominal maps to the nominal, ends to ends
                n_ij, n_ji = vehicle.added_mass[i, j], vehicle.added_mass[j, i]
                with np.errstate(divide="ignore", invalid="ignore"):
                    down = np.where(n_ij > lo[0], (n_ij - x) / (n_ij - lo[0]), 0.0)
                    up = np.where(hi[0] > n_ij, (x - n_ij) / (hi[0] - n_ij), 0.0)
                ma[j, i] = np.where(x < n_ij, n_ji - down * (n_ji - lo[1]),
                                    n_ji + up * (hi[1] - n_ji))
    mass = col.get("rigid_body.mass", base.mass)
    r_g = np.array([col.get(f"rigid_body.cg.{a}", base.r_g[k]) for k, a in enumerate(AXES)])
    r_b = np.array([col.get(f"rigid_body.cb.{a}", base.r_b[k]) for k, a in enumerate(AXES)])
    icg = np.repeat(vehicle.body.inertia_g[:, :, None], n, axis=-1)
    for k, name in enumerate(MOMENTS):
        if f"rigid_body.inertia.{name}" in col:
            icg[k, k] = col[f"rigid_body.inertia.{name}"]
    inertia_o = np.array(base.inertia_o)
    if any(name.startswith("rigid_body.") for name in col):
        s = np.array([[np.zeros(n), -r_g[2], r_g[1]], [r_g[2], np.zeros(n), -r_g[0]],
                      [-r_g[1], r_g[0], np.zeros(n)]])
        inertia_o = icg - mass * np.einsum("ikn,kjn->ijn", s, s)
    weight = base.weight * mass / vehicle.body.mass
    return Ensemble(mass, r_g, inertia_o, ma, lin, quad, weight, base.buoyancy, r_b,
                    base.compensators, base.free)


def _am_bounds(pset: ParameterSet, vehicle: Vehicle) -> dict:
    """For each off-diagonal pair parameter: ((lo_ij, lo_ji), (hi_ij, hi_ji))."""
    out = {}
    lohi = getattr(vehicle, "added_mass_interval", None)
    for p in pset.parameters:
        if p.name.startswith("added_mass[") and "," in p.name:
            i, j = (DOFS.index(d) for d in p.name[len("added_mass["):-1].split(","))
            if lohi is None:
                out[p.name] = ((p.low, vehicle.added_mass[j, i]), (p.high, vehicle.added_mass[j, i]))
            else:
                lo, hi = lohi
                ji_lo, ji_hi, _ = _hull(lo[j, i], hi[j, i], vehicle.added_mass[j, i])
                out[p.name] = ((p.low, ji_lo), (p.high, ji_hi))
    return out


def linear_damping(vehicle: Vehicle, pset: ParameterSet, values: np.ndarray, nu0,
                   ens: Ensemble) -> np.ndarray:
    """The linear damping of each sampled linear plant at ν₀, (6, N): the tangent
    D_L + 2 D_Q|ν₀| (seed 000 eq. 19), or D_LA + δ for a compensated DOF (eq. 23)."""
    nu0 = np.abs(np.asarray(nu0, float))[:, None]
    d = ens.linear + 2.0 * ens.quadratic * nu0
    values = np.atleast_2d(values)
    for dof, c in vehicle.compensators.items():
        k = DOFS.index(dof)
        name = f"compensator.{dof}.delta"
        delta = values[:, pset.index(name)] if name in pset.names else 0.0
        d[k] = c["d_la"] + delta
    return d
