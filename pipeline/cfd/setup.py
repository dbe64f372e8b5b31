"""CFD set-up numbers for a body of length L at speeds U: Reynolds number, flow regime, the
fluid domain of seed 001 §3.1 and the first-cell height for a target y⁺.

Fluid properties: ITTC Recommended Procedure 7.5-02-01-03, "Fresh Water and Seawater
Properties" (2011).  The table below keeps five temperatures per fluid (0, 10, 15, 20, 30 °C)
with the values of the classical ITTC tabulation, whose 15 °C seawater value
ν = 1.18831 × 10⁻⁶ m²/s is the ITTC standard seawater quoted in resistance procedures; between
rows ν and ρ are interpolated linearly (ν is convex in T, so a value between rows is high by
at most about 1 %).  The IAPWS-based 2011 revision gives ν = 1.1892 × 10⁻⁶ m²/s at 15 °C
(+0.08 %); check the procedure when the fourth digit matters.

Skin friction (first cell): Schlichting's flat-plate correlation
Cf = (2·log10 Re − 0.65)^−2.3, valid for Re < 10⁹ (Schlichting, Boundary-Layer Theory), or
the ITTC-1957 line Cf = 0.075/(log10 Re − 2)²; then τw = ½ρU²Cf, u* = √(τw/ρ) and
Δy = y⁺·ν/u*, the distance from the wall at which y⁺ is reached.  If the solver evaluates y⁺
at the cell centroid (STAR-CCM+, Fluent, OpenFOAM), the wall-adjacent cell is 2·Δy thick.

Seed 000 eq. 16 quotes Rn ≈ 10⁸–10⁹ for CISCREA (U ≤ 1 m/s, L ≈ 0.5 m): that is
ρ·U·L/1.56 × 10⁻⁶, the paper's "viscosity 1.56 × 10⁻⁶ kg/(s·m)" used as a dynamic viscosity;
seawater's dynamic viscosity is about 1.22 × 10⁻³ Pa·s, so the real Re is three orders lower
and lies in the 10⁵–10⁶ transition range the paper says it avoids.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Literal, Sequence

from auvmodel.parsers.errors import AuvModelError, AuvModelWarning

Fluid = Literal["seawater", "freshwater"]
Correlation = Literal["schlichting", "ittc57"]

TABLE_SOURCE = ("ITTC Recommended Procedure 7.5-02-01-03 (2011), Fresh Water and Seawater "
                "Properties; classical ITTC values, seawater at 15 degC nu = 1.18831e-6 m2/s; "
                "linear interpolation between rows")
# temperature [°C]: (density [kg/m³], kinematic viscosity [m²/s])
ITTC_FRESHWATER = {0.0: (999.8, 1.787e-6), 10.0: (999.7, 1.306e-6), 15.0: (999.1, 1.13902e-6),
                   20.0: (998.2, 1.004e-6), 30.0: (995.7, 0.801e-6)}
ITTC_SEAWATER = {0.0: (1028.0, 1.828e-6), 10.0: (1026.9, 1.354e-6), 15.0: (1025.9, 1.18831e-6),
                 20.0: (1024.7, 1.054e-6), 30.0: (1021.7, 0.849e-6)}
TABLES = {"seawater": ITTC_SEAWATER, "freshwater": ITTC_FRESHWATER}
DEFAULT_TEMPERATURE = 15.0                         # °C, ITTC standard

# seed 000 §"Critical area": 10⁵ ≤ Re ≤ 10⁶ between laminar and turbulent flow
CRITICAL_RANGE = (1.0e5, 1.0e6)
# seed 001 §3.1, in body lengths
DOMAIN_UPSTREAM, DOMAIN_DOWNSTREAM, DOMAIN_WIDTH, DOMAIN_HEIGHT = 4.0, 8.0, 8.0, 8.0
DOMAIN_PAPER_TOTAL = 12.0
# seed 000 Table "Fluid": viscosity 1.56e-6 kg/(s·m), density 1023 kg/m³
SEED000_VISCOSITY, SEED000_RHO = 1.56e-6, 1023.0

CORRELATIONS = {
    "schlichting": "Schlichting flat plate: Cf = (2*log10(Re) - 0.65)**-2.3, Re < 1e9",
    "ittc57": "ITTC-1957 line: Cf = 0.075/(log10(Re) - 2)**2",
}


class SetupError(AuvModelError, ValueError):
    """A CFD set-up input is out of range (non-positive length or speed, unknown fluid, a
    temperature outside the ITTC table)."""


class RegimeWarning(AuvModelWarning):
    """The Reynolds number lies in the laminar–turbulent transition range."""


def fluid_properties(fluid: Fluid = "seawater", temperature: float = DEFAULT_TEMPERATURE
                     ) -> tuple[float, float]:
    """(ρ [kg/m³], ν [m²/s]) from the ITTC table at ``temperature`` [°C], linear between rows."""
    if fluid not in TABLES:
        raise SetupError(f"unknown fluid {fluid!r}", hint="use 'seawater' or 'freshwater'")
    table = TABLES[fluid]
    temps = sorted(table)
    if not isinstance(temperature, (int, float)) or not math.isfinite(temperature) \
            or not temps[0] <= temperature <= temps[-1]:
        raise SetupError(f"temperature {temperature!r} degC is outside the ITTC table "
                         f"({temps[0]:g} to {temps[-1]:g} degC)",
                         hint="give a water temperature inside the table")
    for lo, hi in zip(temps, temps[1:]):
        if lo <= temperature <= hi:
            w = (temperature - lo) / (hi - lo)
            return tuple(float((1 - w) * a + w * b) for a, b in zip(table[lo], table[hi]))
    raise AssertionError("unreachable")  # pragma: no cover


def skin_friction(re: float, correlation: Correlation = "schlichting") -> float:
    """Flat-plate skin-friction coefficient at Reynolds number ``re`` (see module text)."""
    if correlation == "schlichting":
        return (2.0 * math.log10(re) - 0.65) ** -2.3
    if correlation == "ittc57":
        return 0.075 / (math.log10(re) - 2.0) ** 2
    raise SetupError(f"unknown skin-friction correlation {correlation!r}",
                     hint=f"use one of {', '.join(CORRELATIONS)}")


def regime(re: float) -> str:
    if re < CRITICAL_RANGE[0]:
        return "laminar (subcritical)"
    if re <= CRITICAL_RANGE[1]:
        return "transition (critical range 1e5-1e6)"
    return "turbulent (supercritical)"


@dataclass(frozen=True)
class SpeedPoint:
    speed: float                 # [m/s]
    reynolds: float              # U·L/ν
    regime: str
    cf: float                    # skin-friction coefficient
    wall_shear: float            # τw [Pa]
    friction_velocity: float     # u* [m/s]
    first_cell_distance: float   # Δy where y⁺ is reached [m] (cell centroid or node)
    first_cell_height: float     # 2·Δy: wall-adjacent cell thickness with y⁺ at its centroid [m]
    seed000_as_kinematic: float  # U·L/1.56e-6
    seed000_as_dynamic: float    # ρ·U·L/1.56e-6 (what seed 000 eq. 16 did)

    def as_block(self) -> dict:
        return {"speed": self.speed, "reynolds": self.reynolds, "regime": self.regime,
                "skin_friction_cf": self.cf, "wall_shear_stress": self.wall_shear,
                "friction_velocity": self.friction_velocity,
                "first_cell": {"y_plus_distance": self.first_cell_distance,
                               "cell_height_if_y_plus_at_centroid": self.first_cell_height}}


@dataclass(frozen=True)
class CfdSetup:
    length: float
    fluid: str
    temperature: float
    rho: float
    nu: float
    y_plus: float
    correlation: str
    points: tuple[SpeedPoint, ...]
    warnings: tuple[str, ...] = field(default_factory=tuple)

    @property
    def domain(self) -> dict:
        ell = self.length
        parts = {"upstream": DOMAIN_UPSTREAM * ell, "body": ell,
                 "downstream": DOMAIN_DOWNSTREAM * ell}
        total = sum(parts.values())
        return {"source": "seed 001 section 3.1 (inlet 4 L upstream, outlet 8 L downstream, "
                          "width and height 8 L)",
                "upstream": parts["upstream"], "body": parts["body"],
                "downstream": parts["downstream"], "width": DOMAIN_WIDTH * ell,
                "height": DOMAIN_HEIGHT * ell, "length_total": total,
                "length_total_in_L": total / ell, "paper_total": DOMAIN_PAPER_TOTAL * ell,
                "paper_total_in_L": DOMAIN_PAPER_TOTAL,
                "discrepancy": total - DOMAIN_PAPER_TOTAL * ell,
                "note": "the paper states a 12 L length, but 4 L + L + 8 L = 13 L; the parts "
                        "are given here and the total is their sum"}

    def as_block(self) -> dict:
        return {
            "auvmodel_cfd_setup": 1,
            "units": "SI (m, m/s, kg/m3, m2/s, Pa)",
            "length": self.length,
            "fluid": {"name": self.fluid, "temperature_degC": self.temperature,
                      "rho": self.rho, "nu": self.nu, "source": TABLE_SOURCE},
            "critical_range": list(CRITICAL_RANGE),
            "y_plus_target": self.y_plus,
            "skin_friction": {"correlation": self.correlation,
                              "formula": CORRELATIONS[self.correlation],
                              "wall_shear": "tau_w = 0.5*rho*U**2*Cf; u* = sqrt(tau_w/rho); "
                                            "dy = y_plus*nu/u*",
                              "first_cell": "y_plus_distance is where y+ is reached; with y+ "
                                            "evaluated at the cell centroid the wall-adjacent "
                                            "cell is twice as thick"},
            "speeds": [p.as_block() for p in self.points],
            "domain": self.domain,
            "seed000_eq16": {
                "paper_claim": "Rn about 1e8 to 1e9 for U <= 1 m/s, L about 0.5 m",
                "paper_viscosity": "1.56e-6 kg/(s m)",
                "explanation": "rho*U*L/1.56e-6 reproduces the claim: 1.56e-6 was used as a "
                               "dynamic viscosity, but seawater's is about 1.2e-3 Pa s; "
                               "U*L/nu with the ITTC nu is the Reynolds number",
                "values": [{"speed": p.speed, "rho_U_L_over_1.56e-6": p.seed000_as_dynamic,
                            "U_L_over_1.56e-6": p.seed000_as_kinematic,
                            "correct": p.reynolds} for p in self.points]},
            "warnings": list(self.warnings),
        }


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or value <= 0:
        raise SetupError(f"{name} must be a positive number, not {value!r}",
                         hint=f"give the {name} in SI units (greater than zero)")
    return float(value)


def cfd_setup(length: float, speeds: float | Sequence[float], fluid: Fluid = "seawater",
              temperature: float = DEFAULT_TEMPERATURE, y_plus: float = 1.0,
              correlation: Correlation = "schlichting") -> CfdSetup:
    """Reynolds numbers, regimes, domain and first-cell heights for one body.

    Parameters
    ----------
    length : body length in the flow direction L [m]
    speeds : one or more flow speeds U [m/s]
    fluid, temperature : ITTC table and water temperature [°C] (default 15 °C)
    y_plus : target y⁺ of the first cell [-]
    correlation : flat-plate skin-friction correlation ('schlichting' or 'ittc57')

    Warns :class:`RegimeWarning` for each speed with 10⁵ ≤ Re ≤ 10⁶ (seed 000's critical
    range); the messages are also kept in the result.
    """
    length = _positive("length", length)
    speeds = [speeds] if isinstance(speeds, (int, float)) else list(speeds)
    if not speeds:
        raise SetupError("no speed given", hint="give at least one speed [m/s]")
    speeds = [_positive("speed", u) for u in speeds]
    y_plus = _positive("y_plus", y_plus)
    if correlation not in CORRELATIONS:
        raise SetupError(f"unknown skin-friction correlation {correlation!r}",
                         hint=f"use one of {', '.join(CORRELATIONS)}")
    rho, nu = fluid_properties(fluid, temperature)
    points, notes = [], []
    for u in speeds:
        re = u * length / nu
        cf = skin_friction(re, correlation)
        tau = 0.5 * rho * u * u * cf
        ustar = math.sqrt(tau / rho)
        dy = y_plus * nu / ustar
        points.append(SpeedPoint(u, re, regime(re), cf, tau, ustar, dy, 2.0 * dy,
                                 u * length / SEED000_VISCOSITY,
                                 SEED000_RHO * u * length / SEED000_VISCOSITY))
        if CRITICAL_RANGE[0] <= re <= CRITICAL_RANGE[1]:
            msg = (f"Re = {re:.3g} at U = {u:g} m/s lies in the laminar-turbulent transition "
                   f"range 1e5-1e6 (seed 000): drag coefficients there depend on Re and on "
                   f"the turbulence model; a fully turbulent RANS model may not represent it")
            notes.append(msg)
            warnings.warn(msg, RegimeWarning, stacklevel=2)
        if correlation == "schlichting" and re >= 1e9:
            msg = f"Re = {re:.3g} is beyond Schlichting's correlation (Re < 1e9)"
            notes.append(msg)
            warnings.warn(msg, RegimeWarning, stacklevel=2)
    return CfdSetup(length, fluid, float(temperature), rho, nu, y_plus, correlation,
                    tuple(points), tuple(notes))
