"""Units found in CFD exports, and their conversion to SI at the parser boundary.

One table maps a normalised unit spelling to its dimension and SI factor.  Spellings differ
between tools: STAR-CCM+ writes ``(N-m)``, CFX writes ``[ m s^-1 ]``, users write ``N*m``,
``N·m``, ``kts``; :func:`normalise` folds them before the lookup.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Literal

Dimension = Literal["velocity", "angular_velocity", "force", "moment", "time", "length",
                    "angle", "pressure", "density", "mass", "dimensionless"]

KNOT = 1852.0 / 3600.0          # m/s, international knot
LBF = 4.4482216152605           # N, pound-force (avoirdupois pound x standard gravity)
KGF = 9.80665                   # N, kilogram-force
FT = 0.3048                     # m, international foot
INCH = 0.0254                   # m


@dataclass(frozen=True)
class Unit:
    """A unit: its canonical spelling, dimension and factor to SI (value_SI = factor * value)."""
    symbol: str
    dimension: Dimension
    factor: float


def _table() -> tuple[dict[str, Unit], dict[str, Unit]]:
    # (spellings, dimension, factor); the first spelling is the canonical symbol.  Products
    # are written with "." and powers with "^" after normalisation (see `normalise`).
    entries: list[tuple[tuple[str, ...], Dimension, float]] = [
        (("m/s", "m.s^-1", "mps"), "velocity", 1.0),
        (("knot", "knots", "kt", "kts", "kn"), "velocity", KNOT),
        (("km/h", "km.h^-1", "kph", "kmh"), "velocity", 1000.0 / 3600.0),
        (("cm/s", "cm.s^-1"), "velocity", 0.01),
        (("mm/s", "mm.s^-1"), "velocity", 0.001),
        (("ft/s", "ft.s^-1", "fps"), "velocity", FT),
        (("rad/s", "rad.s^-1", "radian/s", "radians/s"), "angular_velocity", 1.0),
        (("deg/s", "deg.s^-1", "°/s", "degree/s", "degrees/s"), "angular_velocity",
         math.pi / 180.0),
        (("rpm", "rev/min", "rev.min^-1", "r/min"), "angular_velocity", 2.0 * math.pi / 60.0),
        (("N", "newton", "newtons"), "force", 1.0),
        (("kN", "kilonewton", "kilonewtons"), "force", 1000.0),
        (("mN",), "force", 1e-3),
        (("lbf",), "force", LBF),
        (("kgf", "kp"), "force", KGF),
        (("N.m", "m.N", "Nm"), "moment", 1.0),
        (("kN.m", "kNm"), "moment", 1000.0),
        (("lbf.ft", "ft.lbf"), "moment", LBF * FT),
        (("lbf.in", "in.lbf"), "moment", LBF * INCH),
        (("s", "sec", "second", "seconds"), "time", 1.0),
        (("ms",), "time", 1e-3),
        (("min",), "time", 60.0),
        (("m", "metre", "meter", "metres", "meters"), "length", 1.0),
        (("mm",), "length", 1e-3),
        (("cm",), "length", 1e-2),
        (("ft", "feet", "foot"), "length", FT),
        (("in", "inch"), "length", INCH),
        (("rad", "radian", "radians"), "angle", 1.0),
        (("deg", "degree", "degrees", "°"), "angle", math.pi / 180.0),
        (("Pa",), "pressure", 1.0),
        (("kPa",), "pressure", 1e3),
        (("kg/m^3", "kg.m^-3", "kg/m3"), "density", 1.0),
        (("kg",), "mass", 1.0),
        (("-", "1"), "dimensionless", 1.0),
    ]
    exact: dict[str, Unit] = {}
    for spellings, dim, factor in entries:
        for s in spellings:
            exact[s] = Unit(spellings[0], dim, factor)
    # Case-folded spellings, except those whose case carries meaning (kN newton / kn knot,
    # mN / mn, ms / Ms, Nm / nm = nanometre).
    folded: dict[str, list[Unit]] = {}
    for s, u in exact.items():
        folded.setdefault(s.lower(), []).append(u)
    loose = {k: v[0] for k, v in folded.items() if len({u.symbol for u in v}) == 1
             and k not in ("nm", "mn")}
    return exact, loose


UNITS, _LOOSE = _table()


def normalise(raw: str) -> str:
    """Fold the spellings of one unit into the form used by :data:`UNITS`.

    ``[ m s^-1 ]`` → ``m.s^-1``; ``N-m``, ``N*m``, ``N m``, ``N·m`` → ``N.m``.
    """
    s = raw.strip()
    while len(s) >= 2 and s[0] + s[-1] in ("[]", "()"):
        s = s[1:-1].strip()
    s = re.sub(r"(?<=[A-Za-z°])\s*[-*·⋅]\s*(?=[A-Za-z])", ".", s)
    s = re.sub(r"(?<=[A-Za-z0-9°])\s+(?=[A-Za-z])", ".", s)
    return re.sub(r"\s+", "", s)


def lookup(raw: str) -> Unit | None:
    """The unit for a spelling, or ``None`` when it is unknown."""
    s = normalise(raw)
    if s in UNITS:
        return UNITS[s]
    # case is folded only for words (``Knot``, ``RPM``), never for two-letter symbols whose
    # case is a prefix (Ms megasecond / ms, Mm megametre / mm)
    if len(s) >= 3 or s.islower():
        return _LOOSE.get(s.lower())
    return None


def known_units(dimension: Dimension) -> list[str]:
    """Canonical spellings of the known units of one dimension (for error messages)."""
    return sorted({u.symbol for u in UNITS.values() if u.dimension == dimension})
