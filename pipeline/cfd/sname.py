"""SNAME names and nondimensional systems shared by the CFD coefficient studies.

Force letters X Y Z K M N and velocity letters u v w p q r (SNAME 1950), which DOF a force
column is, and the divisors of the prime and bis systems (forces over ½ρL²U², moments over
½ρL³U²; bis: mass unit m, length L, time √(L/g)).  Used by :mod:`.pmm` (forced harmonic
motion) and :mod:`.steady` (steady straight-line and drift runs).
"""
from __future__ import annotations

import re
from typing import Literal

import numpy as np

from auvmodel.parsers.records import DOFS, Column

Nondim = Literal["prime", "bis", "none"]

FORCE_LETTER = dict(zip(DOFS, "XYZKMN"))
VELOCITY_LETTER = dict(zip(DOFS, "uvwpqr"))
FORCE_ALIASES = {"surge": ("fx", "x", "surge", "drag"), "sway": ("fy", "y", "sway"),
                 "heave": ("fz", "z", "heave"), "roll": ("mx", "k", "roll"),
                 "pitch": ("my", "m", "pitch"), "yaw": ("mz", "n", "yaw")}
FORCE_DIMENSIONS = ("force", "moment", "torque")


def rotational(dof: str) -> int:
    """1 for roll, pitch and yaw, 0 for the translations (the index counted in k)."""
    return int(DOFS.index(dof) >= 3)


def column_dof(col: Column) -> str | None:
    """The DOF a force or moment column is for, by its name, or None.

    The whole name first (``Fx`` … ``Mz``, ``X`` … ``N``, ``surge`` …); else, as every other
    table reader does (damping sweeps), the words of the name: a STAR-CCM+ monitor export
    names its columns ``"<Monitor>: <Report> (<unit>)"``, e.g. ``Fy Monitor: Force`` (sway)
    or ``Heave Force: Force`` — the DOF when exactly one DOF's alias is among the words."""
    name = col.name.strip().lower()
    for dof, aliases in FORCE_ALIASES.items():
        if name in aliases or name == dof:
            return dof
    words = set(re.findall(r"[a-z]+", name))
    hits = [dof for dof, aliases in FORCE_ALIASES.items() if words & set(aliases)]
    return hits[0] if len(hits) == 1 else None


def nondim_factors(force_dof: str, motion: str, system: Nondim, rho, length, speed,
                   mass, g) -> tuple[dict | None, str]:
    """Divisors of the acceleration and velocity derivatives, and the stated rule."""
    k = rotational(force_dof) + rotational(motion)
    if system == "none":
        return None, "none (dimensional SI values only)"
    if rho is None or length is None:
        return None, "not computed: rho and length are needed"
    if system == "prime":
        if speed is None or speed == 0:
            return None, ("prime system undefined at U = 0 (hover): dimensional values only; "
                          "use the bis system by option")
        return ({"acceleration": 0.5 * rho * length ** (3 + k),
                 "velocity": 0.5 * rho * length ** (2 + k) * speed},
                "SNAME prime: forces over 1/2 rho L^2 U^2, moments over 1/2 rho L^3 U^2; "
                "acceleration derivatives over 1/2 rho L^(3+k), velocity derivatives over "
                "1/2 rho L^(2+k) U, k = number of rotational indices")
    if mass is None:
        return None, "not computed: the bis system needs the mass unit m = rho * volume"
    return ({"acceleration": mass * length ** k,
             "velocity": mass * np.sqrt(g / length) * length ** k},
            "bis: mass unit m, length L, time sqrt(L/g); acceleration derivatives over "
            "m L^k, velocity derivatives over m sqrt(g/L) L^k, k = number of rotational indices")
