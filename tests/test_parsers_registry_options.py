"""The registry passes a reader only the options it takes: the rest are refused by name."""
from __future__ import annotations

import pytest

from auvmodel.parsers import registry
from auvmodel.parsers.errors import AuvModelError, ParseError

from conftest import CISCREA, FIXTURES

TIMING = FIXTURES / "pool" / "timing_runs.csv"


def test_no_registered_reader_swallows_options():
    for name, fmt in registry.formats().items():
        assert registry.reader_options(fmt.reader) is not None, name


def test_an_option_the_format_does_not_take_is_refused_by_name():
    with pytest.raises(ParseError) as err:
        registry.read(TIMING, units={"distance": "m"})
    assert isinstance(err.value, AuvModelError)
    assert str(err.value) == (f"{TIMING}: format 'timing-log' takes no option 'units'; "
                              "it takes no options")
    with pytest.raises(ParseError, match=r"takes no options 'rho', 'unit'; its options are "
                                         r"thrust_deduction"):
        registry.read(FIXTURES / "pool" / "thrust_ciscrea.csv", unit="m", rho=1000.0)


def test_an_option_given_as_none_is_not_given():
    log = registry.read(TIMING, units=None, x_kind=None)
    assert log.format == "timing-log"


def test_a_sweep_file_takes_run_file_units_over_its_own():
    path = CISCREA / "starccm" / "surge.yaml"
    assert registry.read(path, units={"drag": "N"}).units["drag"] == "N"
    assert registry.read(path, units="si").units["*"] == "si"


def test_registering_a_catch_all_reader_is_refused():
    with pytest.raises(RuntimeError, match=r"takes \*\*kwargs"):
        registry.register_format("swallow", (".zzz",), lambda path, **kw: None,
                                 description="d", family="table")
    assert "swallow" not in registry.formats()
