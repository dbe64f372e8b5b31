"""Thrusters: where they sit, where they push, their thrust curves and the configuration matrix.

A thruster i at r_i (Fossen body axes about the spec's reference point [m]) pushing along the
unit vector d_i with thrust f_i [N] (positive along d_i) adds the generalised force

    τ_i = [d_i; r_i × d_i]·f_i,      τ = T·f,   T = [t_1 … t_n]  (6×n)

the thrust configuration matrix of Fossen (2021) §11.2 (*Handbook of Marine Craft
Hydrodynamics and Motion Control*, 2nd ed., ch. 11 "Control allocation"), columns in
[N | N m] per N of thrust.  The thrust of a thruster is a function of its command (its own
units: a PWM signal, a percentage, a shaft speed):

* ``table`` — a bollard table, forward and reverse measured separately (asymmetric), with a
  dead band |c| < D of zero thrust; monotone cubic interpolation (PCHIP, Fritsch & Carlson
  1980) between the points (D, 0) and the measured ones, never extrapolated;
* ``quadratic`` — a published fit f = K·n|n| (K_forward for n ≥ 0, K_reverse for n < 0);
* ``gz`` — gz-sim's Thruster law f = C·ρ·D⁴·ω|ω| (``src/systems/thruster/Thruster.cc``,
  ``AngularVelToThrust``), ω in rad/s, i.e. ``quadratic`` with K = C·ρ·D⁴ both ways.

A curve is non-decreasing in the command, so a thrust has a command (:meth:`ThrustCurve.
command`, the smallest one on a flat piece): the allocation works in thrust, the thrusters
are commanded in their own units.  Built from the spec's ``actuators`` block
(:func:`thrusters_from_spec`); the block is written by ``auvmodel thrusters`` and ``build``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, Mapping

import numpy as np

from auvmodel.parsers.errors import SpecError
from auvmodel.parsers.records import DOFS

CurveKind = Literal["table", "quadratic", "gz"]


def _frozen(a) -> np.ndarray | None:
    if a is None:
        return None
    out = np.array(a, float, copy=True)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class ThrustCurve:
    """Thrust [N] as a function of the signed command [command units].

    Parameters
    ----------
    kind : "table" | "quadratic" | "gz"
    forward, reverse : (commands, thrust) of a table, commands > dead band and increasing,
        thrust magnitudes [N]; ``reverse`` None for a thruster that does not reverse.
    dead_band : command magnitude below which the thrust is zero (tables).
    k_forward, k_reverse : K of f = K·n|n| [N per command unit²] (quadratic, gz).
    """
    kind: CurveKind
    forward: tuple[np.ndarray, np.ndarray] | None = None
    reverse: tuple[np.ndarray, np.ndarray] | None = None
    dead_band: float = 0.0
    k_forward: float = 0.0
    k_reverse: float = 0.0
    _pchip: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        for side in ("forward", "reverse"):
            pts = getattr(self, side)
            if pts is not None:
                c, f = (_frozen(x) for x in pts)
                object.__setattr__(self, side, (c, f))

    @classmethod
    def table(cls, forward, reverse=None, dead_band: float | None = None) -> "ThrustCurve":
        """A bollard-table curve; refuses a table that does not reach zero thrust."""
        band = float(dead_band or 0.0)
        sides = {}
        for label, pts in (("forward", forward), ("reverse", reverse)):
            if pts is None:
                sides[label] = None
                continue
            c, f = np.asarray(pts[0], float), np.asarray(pts[1], float)
            if c.size < 2 or c.shape != f.shape or np.any(np.diff(c) <= 0):
                raise SpecError(f"the {label} table needs two or more increasing commands")
            if np.any(np.diff(f) < 0) or np.any(f < 0):
                raise SpecError(f"the {label} thrust must be ≥ 0 and must not decrease as the "
                                "command rises")
            if c[0] < band or (c[0] == band and f[0] != 0):
                raise SpecError(f"the {label} table measures {f[0]:g} N at command {c[0]:g}, "
                                f"inside the dead band {band:g}",
                                hint="lower the dead band or drop the row")
            if c[0] > band:
                if dead_band is None:
                    raise SpecError(f"the {label} table starts at command {c[0]:g} "
                                    f"({f[0]:g} N) and says nothing below it",
                                    hint="give the dead band (the command below which the "
                                         "propeller gives no thrust) or a row at command 0")
                # the dead band's edge is the curve's zero: (D, 0) starts the interpolation
                c, f = np.r_[band, c], np.r_[0.0, f]
            sides[label] = (c, f)
        if sides["forward"] is None:
            raise SpecError("a thrust table needs its forward side")
        return cls("table", sides["forward"], sides["reverse"], band)

    @classmethod
    def quadratic(cls, k_forward: float, k_reverse: float) -> "ThrustCurve":
        return cls("quadratic", k_forward=float(k_forward), k_reverse=float(k_reverse))

    @classmethod
    def gz(cls, thrust_coefficient: float, diameter: float, rho: float) -> "ThrustCurve":
        """gz-sim's C·ρ·D⁴·ω|ω| (same both ways)."""
        k = thrust_coefficient * rho * diameter ** 4
        return cls("gz", k_forward=k, k_reverse=k)

    # --- evaluation ----------------------------------------------------------------------

    @property
    def command_range(self) -> tuple[float, float]:
        """The commands the curve is defined for (a table is never extrapolated)."""
        if self.kind != "table":
            return -math.inf, math.inf
        lo = -float(self.reverse[0][-1]) if self.reverse is not None else 0.0
        return lo, float(self.forward[0][-1])

    def _side(self, sign: int):
        pts = self.forward if sign > 0 else self.reverse
        if sign not in self._pchip:
            from scipy.interpolate import PchipInterpolator
            self._pchip[sign] = PchipInterpolator(pts[0], pts[1], extrapolate=False)
        return pts, self._pchip[sign]

    def thrust(self, command: float) -> float:
        """f(c) [N], signed: positive along the thruster's direction."""
        c = float(command)
        if self.kind != "table":
            return (self.k_forward if c >= 0 else self.k_reverse) * c * abs(c)
        lo, hi = self.command_range
        if not lo - 1e-12 <= c <= hi + 1e-12:
            raise SpecError(f"command {c:g} is outside the thrust table ({lo:g} to {hi:g})",
                            hint="the table is never extrapolated; limit the command")
        s = abs(min(max(c, lo), hi))
        if s <= self.dead_band:
            return 0.0
        sign = 1 if c > 0 else -1
        pts, p = self._side(sign)
        hit = np.flatnonzero(pts[0] == s)
        value = float(pts[1][hit[0]]) if hit.size else float(p(s))
        return sign * value

    def command(self, thrust: float) -> float:
        """The command giving ``thrust`` [N] (inverse of :meth:`thrust`); the smallest
        magnitude where the curve is flat; a thrust beyond the curve gives its end."""
        f = float(thrust)
        if f == 0:
            return 0.0
        sign = 1 if f > 0 else -1
        if self.kind != "table":
            k = self.k_forward if sign > 0 else self.k_reverse
            return sign * math.sqrt(abs(f) / k) if k > 0 else 0.0
        if sign < 0 and self.reverse is None:
            return 0.0
        pts, p = self._side(sign)
        c, t = pts
        target = abs(f)
        if target >= t[-1]:
            return sign * float(c[np.flatnonzero(t >= t[-1])[0]])
        k = int(np.searchsorted(t, target, side="left"))
        if t[k] == target:
            return sign * float(c[k])
        from scipy.optimize import brentq
        return sign * float(brentq(lambda x: float(p(x)) - target, c[k - 1], c[k],
                                   xtol=1e-14, rtol=4 * np.finfo(float).eps))


@dataclass(frozen=True, eq=False)
class Thruster:
    """One thruster: geometry (Fossen axes about the reference point), curve and limits."""
    name: str
    position: np.ndarray                      # r [m]
    direction: np.ndarray                     # d, unit
    curve: ThrustCurve
    command_limits: tuple[float, float]       # [command units]
    thrust_limits: tuple[float, float]        # [N], lo ≤ 0 ≤ hi
    time_constant: float | None = None        # [s], first-order lag of the command
    command_unit: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "position", _frozen(np.reshape(self.position, 3)))
        object.__setattr__(self, "direction", _frozen(np.reshape(self.direction, 3)))

    @property
    def column(self) -> np.ndarray:
        """t_i = [d_i; r_i × d_i] (Fossen 2021 §11.2)."""
        return np.r_[self.direction, np.cross(self.position, self.direction)]

    def command_for(self, thrust: float) -> float:
        """The command for a thrust, inside the command limits."""
        lo, hi = self.command_limits
        return min(max(self.curve.command(thrust), lo), hi)

    def thrust_at(self, command: float) -> float:
        """The thrust of a command (clamped to the command limits, then to the thrust
        limits: the saturation a consumer applies)."""
        lo, hi = self.command_limits
        f = self.curve.thrust(min(max(float(command), lo), hi))
        return min(max(f, self.thrust_limits[0]), self.thrust_limits[1])


@dataclass(frozen=True, eq=False)
class Thrusters:
    """The vehicle's thrusters, in the order of the columns of T."""
    thrusters: tuple[Thruster, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.thrusters)

    @property
    def matrix(self) -> np.ndarray:
        """T (6×n): τ = T·f, Fossen 2021 §11.2."""
        return np.column_stack([t.column for t in self.thrusters])

    @property
    def f_min(self) -> np.ndarray:
        return np.array([t.thrust_limits[0] for t in self.thrusters])

    @property
    def f_max(self) -> np.ndarray:
        return np.array([t.thrust_limits[1] for t in self.thrusters])

    @property
    def time_constants(self) -> np.ndarray:
        """Per thruster [s]; 0 where unknown (no lag)."""
        return np.array([t.time_constant or 0.0 for t in self.thrusters])

    def wrench(self, f) -> np.ndarray:
        return self.matrix @ np.asarray(f, float)

    def commands_for(self, f) -> np.ndarray:
        return np.array([t.command_for(x) for t, x in zip(self.thrusters, f)])

    def thrusts_at(self, commands) -> np.ndarray:
        return np.array([t.thrust_at(c) for t, c in zip(self.thrusters, commands)])


def curve_from_block(block: Mapping) -> ThrustCurve:
    """The thrust curve of a spec block ``actuators.thrusters.<name>.curve``."""
    kind = block.get("kind")
    if kind == "table":
        side = {s: None if block.get(s) is None else (block[s]["commands"], block[s]["thrust"])
                for s in ("forward", "reverse")}
        return ThrustCurve.table(side["forward"], side["reverse"], block.get("dead_band"))
    if kind == "quadratic":
        return ThrustCurve.quadratic(block["k_forward"], block["k_reverse"])
    if kind == "gz":
        return ThrustCurve.gz(block["thrust_coefficient"], block["propeller_diameter"],
                              block["fluid_density"])
    raise SpecError(f"unknown thrust curve kind {kind!r}", hint="table, quadratic or gz")


def thrusters_from_block(block: Mapping) -> Thrusters:
    """The :class:`Thrusters` of a spec's ``actuators`` block (plain mapping)."""
    out = []
    for name, t in (block.get("thrusters") or {}).items():
        out.append(Thruster(name, t["position"], t["direction"], curve_from_block(t["curve"]),
                            tuple(t["command_limits"]), tuple(t["thrust_limits"]),
                            t.get("time_constant"), t.get("command_unit")))
    if not out:
        raise SpecError("the actuators block has no thrusters")
    return Thrusters(tuple(out))


def thrusters_from_spec(spec: Mapping) -> Thrusters | None:
    """The spec's thrusters, or None when it has no ``actuators`` block."""
    block = spec.get("actuators")
    return None if not block else thrusters_from_block(block)


__all__ = ["ThrustCurve", "Thruster", "Thrusters", "curve_from_block", "thrusters_from_block",
           "thrusters_from_spec", "DOFS"]
