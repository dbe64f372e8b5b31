import math
import pickle
import warnings

import pytest

from auvmodel.parsers.errors import AuvModelError
from auvmodel.pipeline.cfd import setup as cs


def _quiet(*args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cs.RegimeWarning)
        return cs.cfd_setup(*args, **kw)


def test_ciscrea_seawater_default_temperature_reynolds_and_warning():
    with pytest.warns(cs.RegimeWarning, match="transition"):
        r = cs.cfd_setup(0.525, 1.0)
    assert r.temperature == 15.0 and r.nu == pytest.approx(1.18831e-6)
    p = r.points[0]
    assert p.reynolds == pytest.approx(4.42e5, abs=5e2)            # printed 4.42e+05
    assert p.reynolds == pytest.approx(0.525 / 1.18831e-6)
    assert p.regime.startswith("transition")
    block = r.as_block()
    assert block["fluid"]["temperature_degC"] == 15.0
    assert "7.5-02-01-03" in block["fluid"]["source"]
    assert block["warnings"] and "transition" in block["warnings"][0]


def test_seed000_eq16_value_reproduced_and_explained():
    r = _quiet(0.525, 1.0)
    v = r.as_block()["seed000_eq16"]["values"][0]
    assert v["rho_U_L_over_1.56e-6"] == pytest.approx(1023 * 0.525 / 1.56e-6)   # 3.44e8
    assert 1e8 <= v["rho_U_L_over_1.56e-6"] <= 1e9
    assert v["U_L_over_1.56e-6"] == pytest.approx(3.365e5, rel=1e-3)
    assert v["correct"] == pytest.approx(4.418e5, rel=1e-3)


def test_domain_exact_multiples_and_discrepancy():
    d = _quiet(0.525, 1.0).domain
    L = 0.525
    assert d["upstream"] == 4 * L and d["downstream"] == 8 * L
    assert d["width"] == 8 * L and d["height"] == 8 * L and d["body"] == L
    assert d["length_total"] == pytest.approx(13 * L) and d["length_total_in_L"] == 13
    assert d["paper_total"] == pytest.approx(12 * L)
    assert d["discrepancy"] == pytest.approx(L)


def test_first_cell_height_hand_calculation_schlichting():
    r = _quiet(0.525, 1.0)
    p = r.points[0]
    re = 0.525 / 1.18831e-6
    cf = (2 * math.log10(re) - 0.65) ** -2.3                  # 0.004344
    ustar = math.sqrt(0.5 * cf)                              # U = 1: u* = U sqrt(Cf/2)
    dy = 1.18831e-6 / ustar
    assert cf == pytest.approx(4.344e-3, rel=1e-3)
    assert p.cf == pytest.approx(cf)
    assert p.wall_shear == pytest.approx(0.5 * 1025.9 * cf)
    assert p.first_cell_distance == pytest.approx(dy)
    assert dy == pytest.approx(2.55e-5, rel=2e-3)
    assert p.first_cell_height == pytest.approx(2 * dy)
    assert "Schlichting" in r.as_block()["skin_friction"]["formula"]


def test_ittc57_and_y_plus_scaling():
    a = _quiet(2.0, 3.0, correlation="ittc57", y_plus=30)
    re = 6.0 / 1.18831e-6
    cf = 0.075 / (math.log10(re) - 2) ** 2
    assert a.points[0].first_cell_distance == pytest.approx(30 * 1.18831e-6 / (3 * math.sqrt(cf / 2)))
    assert a.points[0].regime.startswith("turbulent") and not a.warnings


def test_fresh_water_interpolation_and_several_speeds():
    r = _quiet(1.0, [0.05, 0.5], fluid="freshwater", temperature=12.5)
    assert r.nu == pytest.approx(0.5 * 1.306e-6 + 0.5 * 1.13902e-6)
    assert r.points[0].regime.startswith("laminar")
    assert [p.speed for p in r.points] == [0.05, 0.5]
    assert len(r.warnings) == 1


@pytest.mark.parametrize("kw", [dict(length=0, speeds=1), dict(length=-1, speeds=1),
                                dict(length=1, speeds=0), dict(length=1, speeds=[1, -0.5]),
                                dict(length=1, speeds=[]),
                                dict(length=1, speeds=1, temperature=35),
                                dict(length=1, speeds=1, temperature=-2),
                                dict(length=1, speeds=1, fluid="oil")])
def test_bad_inputs(kw):
    with pytest.raises(AuvModelError) as e:
        cs.cfd_setup(**kw)
    assert isinstance(e.value, ValueError) and str(e.value)
    assert pickle.loads(pickle.dumps(e.value)).message == e.value.message


def test_zero_length_message_is_clear():
    with pytest.raises(cs.SetupError, match="length must be a positive number"):
        cs.cfd_setup(0.0, 1.0)


def test_block_is_plain_yaml():
    import yaml
    text = yaml.safe_dump(_quiet(0.525, [0.5, 1.0]).as_block(), sort_keys=False)
    assert yaml.safe_load(text)["speeds"][1]["speed"] == 1.0
