"""Physical plausibility: values that parse but cannot be what the user meant.

Two rules, each in one place for every command, file and manifest:

* **Water density.**  Every density that comes in (an option such as ``--rho``, a manifest's
  ``fluid.rho`` or a source's ``rho:``, a shapes file, a rig file, a spec's fluid) must lie
  in :data:`WATER_RHO` [kg/m^3] — fresh water up to about 40 °C (992) to deep sea water
  (about 1050), with a small margin below.  ``1.025`` (g/cm^3 typed as kg/m^3) would make every added mass
  and buoyancy 1000× too small; it is refused with "did you mean 1025 kg/m^3?".  Another
  fluid is accepted with ``--allow-density`` (manifest: ``fluid.allow_density: true``).
* **Signs.**  A fitted added mass or damping that comes out negative is refused, naming the
  source, the DOF and the value, unless asked for with ``--allow-negative`` (manifest:
  ``allow_negative: true``): a negative value is almost always a bad sample, a wrong
  sign convention or a wrong setup value, and it makes a simulation gain energy.

The command line sets what is allowed for the duration of one command with
:func:`allowing`; the checks read it, so every layer below applies the same rule without
an extra argument through every call.
"""
from __future__ import annotations

import contextlib
import contextvars
import math
import warnings
from typing import Iterator

from .errors import AssumptionWarning, AuvModelError

WATER_RHO = (990.0, 1050.0)                  # [kg/m^3]
#: The largest magnitude any reader takes: beyond it a number is a damaged value, and it
#: overflows what comes next (matrix checks, spline slopes, squares in the fits).
LARGEST = 1e100
DENSITY_OPTION = "--allow-density"
NEGATIVE_OPTION = "--allow-negative"

_ALLOWED: contextvars.ContextVar[frozenset] = contextvars.ContextVar("auvmodel_allowed",
                                                                     default=frozenset())


class PlausibilityError(AuvModelError, ValueError):
    """A value that parses but is not physically plausible (exit 1)."""


@contextlib.contextmanager
def allowing(density: bool = False, negative: bool = False) -> Iterator[None]:
    """Within the block, densities outside water and negative fits are accepted (warned)."""
    extra = {name for name, on in (("density", density), ("negative", negative)) if on}
    token = _ALLOWED.set(_ALLOWED.get() | frozenset(extra))
    try:
        yield
    finally:
        _ALLOWED.reset(token)


def allowed(what: str) -> bool:
    """Whether ``what`` ("density" or "negative") is allowed for the running command."""
    return what in _ALLOWED.get()


def _unit_hint(rho: float, switch: str) -> str:
    lo, hi = WATER_RHO
    for factor, unit in ((1000.0, "g/cm^3 or t/m^3"), (0.001, "g/m^3")):
        if lo <= rho * factor <= hi:
            return (f"did you mean {rho * factor:g} kg/m^3? ({rho:g} looks like {unit}); "
                    f"or {switch} if the fluid is not water")
    return (f"give it in kg/m^3 (fresh water ≈ 998, sea water ≈ 1025), or {switch} "
            "if the fluid is not water")


def check_density(rho: float | None, what: str, path: str | None = None,
                  line: int | None = None, allow: bool | None = None,
                  switch: str = DENSITY_OPTION) -> float | None:
    """``rho`` [kg/m^3] when it is water's, else a PlausibilityError naming ``what`` (the
    option or key) and ``path:line``; with ``allow`` (default: :func:`allowing`) a density
    outside water is accepted with a warning.  ``None`` (not given) passes through.
    ``switch`` is how the user allows it where the value came from (a manifest's key)."""
    if rho is None:
        return None
    try:
        value = float(rho)
    except (TypeError, ValueError):
        raise PlausibilityError(f"{what} = {rho!r} is not a number", path, line,
                                hint="give the density in kg/m^3") from None
    if not math.isfinite(value) or value <= 0:
        raise PlausibilityError(f"{what} = {value:g} is not a density", path, line,
                                hint="give a positive density in kg/m^3")
    lo, hi = WATER_RHO
    if lo <= value <= hi:
        return value
    if allowed("density") if allow is None else allow:
        where = f"{path}:{line}: " if path and line else (f"{path}: " if path else "")
        warnings.warn(f"{where}{what} = {value:g} kg/m^3 is outside water ({lo:g}–{hi:g}); "
                      f"used as given ({switch})", AssumptionWarning, stacklevel=2)
        return value
    raise PlausibilityError(f"{what} = {value:g} kg/m^3 is outside the density of water "
                            f"({lo:g}–{hi:g} kg/m^3)", path, line,
                            hint=_unit_hint(value, switch))


def check_not_negative(value: float, what: str, path: str | None = None,
                       line: int | None = None, hint: str | None = None,
                       allow: bool | None = None) -> float:
    """``value`` when ≥ 0; a negative fitted added mass or damping is a PlausibilityError
    (``what`` names the source, DOF and term) unless allowed (warned then)."""
    v = float(value)
    if not v < 0:
        return v
    if allowed("negative") if allow is None else allow:
        warnings.warn(f"{what} = {v:.4g} is negative; kept as asked ({NEGATIVE_OPTION})",
                      AssumptionWarning, stacklevel=2)
        return v
    tail = f"; or {NEGATIVE_OPTION} to keep it"
    raise PlausibilityError(f"{what} = {v:.4g} is negative, which is not physical", path, line,
                            hint=(hint or "check the input's sign convention and its samples")
                            + tail)
