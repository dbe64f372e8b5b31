"""Unit spellings found in CFD exports convert to SI (parsers/units.py).

Expected factors are computed here from the definitions (international knot = 1852 m/h,
pound-force = 0.45359237 kg x standard gravity 9.80665 m/s^2, international foot =
0.3048 m), not copied from the module under test.
"""
from __future__ import annotations

import math

import pytest

from auvmodel.parsers.units import KNOT, LBF, UNITS, known_units, lookup, normalise

G0 = 9.80665                      # m/s^2, standard gravity (CGPM 1901)
LB = 0.45359237                   # kg, avoirdupois pound
FOOT = 0.3048                     # m
REL = 1e-12                       # the factors are exact products of exact constants

# (spelling, dimension, SI value of one unit)
SPELLINGS = [
    # speeds
    ("m/s", "velocity", 1.0),
    ("knot", "velocity", 1852.0 / 3600.0),
    ("knots", "velocity", 1852.0 / 3600.0),
    ("kts", "velocity", 1852.0 / 3600.0),
    ("kt", "velocity", 1852.0 / 3600.0),
    ("kn", "velocity", 1852.0 / 3600.0),
    ("km/h", "velocity", 1000.0 / 3600.0),
    ("cm/s", "velocity", 0.01),
    ("mm/s", "velocity", 0.001),
    ("ft/s", "velocity", FOOT),
    # angular rates
    ("rad/s", "angular_velocity", 1.0),
    ("deg/s", "angular_velocity", math.pi / 180.0),
    ("°/s", "angular_velocity", math.pi / 180.0),
    ("rpm", "angular_velocity", 2.0 * math.pi / 60.0),
    ("rev/min", "angular_velocity", 2.0 * math.pi / 60.0),
    # forces
    ("N", "force", 1.0),
    ("kN", "force", 1000.0),
    ("mN", "force", 1e-3),
    ("lbf", "force", LB * G0),
    ("kgf", "force", G0),
    # moments: every way a newton metre gets written
    ("N-m", "moment", 1.0),
    ("N*m", "moment", 1.0),
    ("N m", "moment", 1.0),
    ("N·m", "moment", 1.0),
    ("N⋅m", "moment", 1.0),
    ("Nm", "moment", 1.0),
    ("N.m", "moment", 1.0),
    ("m.N", "moment", 1.0),
    ("kN-m", "moment", 1000.0),
    ("lbf·ft", "moment", LB * G0 * FOOT),
    ("lbf-ft", "moment", LB * G0 * FOOT),
    ("ft-lbf", "moment", LB * G0 * FOOT),
    ("lbf ft", "moment", LB * G0 * FOOT),
    # others the readers meet in the same files
    ("s", "time", 1.0),
    ("ms", "time", 1e-3),
    ("m", "length", 1.0),
    ("mm", "length", 1e-3),
    ("ft", "length", FOOT),
    ("deg", "angle", math.pi / 180.0),
    ("Pa", "pressure", 1.0),
    ("kg/m^3", "density", 1.0),
    ("-", "dimensionless", 1.0),
]


@pytest.mark.parametrize("spelling, dimension, factor", SPELLINGS,
                         ids=[s for s, _, _ in SPELLINGS])
def test_spelling_converts_to_si(spelling, dimension, factor):
    unit = lookup(spelling)
    assert unit is not None, spelling
    assert unit.dimension == dimension
    assert unit.factor == pytest.approx(factor, rel=REL)


# CFX and CFD-Post write units in square brackets with spaces and negative exponents.
CFX = [
    ("[ m s^-1 ]", "m/s", "velocity", 1.0),
    ("[ rad s^-1 ]", "rad/s", "angular_velocity", 1.0),
    ("[ N ]", "N", "force", 1.0),
    ("[N]", "N", "force", 1.0),
    ("[ N m ]", "N.m", "moment", 1.0),
    ("[ kg m^-3 ]", "kg/m^3", "density", 1.0),
    ("[ m ]", "m", "length", 1.0),
    ("(N-m)", "N.m", "moment", 1.0),          # STAR-CCM+ header group kept by a user
    ("  m/s  ", "m/s", "velocity", 1.0),
]


@pytest.mark.parametrize("raw, symbol, dimension, factor", CFX, ids=[c[0] for c in CFX])
def test_bracketed_cfx_spellings(raw, symbol, dimension, factor):
    unit = lookup(raw)
    assert unit is not None
    assert (unit.symbol, unit.dimension) == (symbol, dimension)
    assert unit.factor == pytest.approx(factor, rel=REL)


@pytest.mark.parametrize("raw, folded", [
    ("[ m s^-1 ]", "m.s^-1"),
    ("N-m", "N.m"), ("N*m", "N.m"), ("N m", "N.m"), ("N·m", "N.m"), ("N⋅m", "N.m"),
    ("N  -  m", "N.m"),
    ("( N m )", "N.m"),
    ("Nm", "Nm"),              # no separator: stays one token, found as its own spelling
    ("m/s", "m/s"),
])
def test_normalise_folds_separators_and_brackets(raw, folded):
    assert normalise(raw) == folded


def test_negative_exponent_minus_is_not_a_product_sign():
    # "s^-1": the minus follows "^", so it must not be read as "N-m"-style product
    assert normalise("m s^-1") == "m.s^-1"
    assert lookup("m s^-1").symbol == "m/s"


def test_kilonewton_and_knot_are_told_apart_by_case():
    kilonewton, knot = lookup("kN"), lookup("kn")
    assert (kilonewton.dimension, kilonewton.factor) == ("force", 1000.0)
    assert knot.dimension == "velocity"
    assert knot.factor == pytest.approx(0.514444444444, rel=1e-12)


@pytest.mark.parametrize("ambiguous", ["KN", "Kn", " KN ", "nm", "MN", "mn"])
def test_case_ambiguous_spellings_are_refused(ambiguous):
    # "KN" could be kilonewton or knot, "nm" is a nanometre not a newton metre, "MN" a
    # meganewton: a wrong guess is off by 1000 or more, so these stay unknown
    assert lookup(ambiguous) is None


@pytest.mark.parametrize("loose, symbol", [
    ("M/S", "m/s"), ("Knot", "knot"), ("KNOTS", "knot"), ("RPM", "rpm"), ("LBF", "lbf"),
    ("Rad/s", "rad/s"), ("DEG/S", "deg/s"),
])
def test_case_insensitive_where_case_carries_no_meaning(loose, symbol):
    assert lookup(loose).symbol == symbol


@pytest.mark.parametrize("mega", ["Ms", "Mm"])
def test_mega_prefix_is_not_folded_to_milli(mega):
    assert lookup(mega) is None


@pytest.mark.parametrize("unknown", ["furlong/fortnight", "", "   ", "m s-1", "kgf·m",
                                     "Newton metre", "N/m^2/s", "[ ]", "()", "W m^-2 K^-1"])
def test_unknown_units_give_none(unknown):
    assert lookup(unknown) is None


def test_conversion_of_values():
    # 10 knots, 3 ft/s, 100 lbf, 2 kgf, 120 rpm, 90 deg/s to SI
    assert 10 * lookup("kts").factor == pytest.approx(5.144444444444, rel=1e-12)
    assert 3 * lookup("ft/s").factor == pytest.approx(0.9144, rel=1e-12)
    assert 100 * lookup("lbf").factor == pytest.approx(444.82216152605, rel=1e-12)
    assert 2 * lookup("kgf").factor == pytest.approx(19.6133, rel=1e-12)
    assert 120 * lookup("rpm").factor == pytest.approx(4 * math.pi, rel=1e-12)
    assert 90 * lookup("deg/s").factor == pytest.approx(math.pi / 2, rel=1e-12)
    assert 36 * lookup("km/h").factor == pytest.approx(10.0, rel=1e-12)
    assert 1 * lookup("lbf·ft").factor == pytest.approx(1.3558179483314004, rel=1e-12)


def test_named_constants_match_their_definitions():
    assert KNOT == pytest.approx(1852.0 / 3600.0, rel=1e-15)
    assert LBF == pytest.approx(LB * G0, rel=1e-13)


def test_every_spelling_maps_to_a_canonical_symbol_of_the_same_unit():
    for spelling, unit in UNITS.items():
        canonical = UNITS[unit.symbol]
        assert canonical == unit, spelling


def test_known_units_lists_canonical_symbols_per_dimension():
    assert known_units("velocity") == sorted(["m/s", "knot", "km/h", "cm/s", "mm/s", "ft/s"])
    assert {"N", "kN", "lbf", "kgf", "mN"} == set(known_units("force"))
    assert {"N.m", "kN.m", "lbf.ft", "lbf.in"} == set(known_units("moment"))
    assert known_units("angular_velocity") == ["deg/s", "rad/s", "rpm"]
