"""The gz-sim releases an SDF export can target, and the buoyancy volume it must carry.

Release facts (shared reference simulators.md §3.1, with the sources it names):

* SDF version: ``<fluid_added_mass>`` and ``<sdf version="1.11">`` need sdformat ≥ 14
  (Harmonic); sdformat 13 (Garden) refuses a newer version, sdformat 12 (Fortress) reads up
  to 1.9 and drops what it does not know with only a converter message.
* Plugin names: Fortress (ign-gazebo 6) finds ``gz-sim-*`` file names only from 6.16 and the
  ``gz::sim::`` class names only from 6.18, so its target uses the ``ignition-gazebo-*`` /
  ``ignition::gazebo::`` spelling every 6.x release knows (as the Tethys example does).
* Added mass: Fortress and Garden have only the plugin's legacy ``<xDotU>``-style terms
  (Fossen sign, negative; any physics engine).  Harmonic adds ``<fluid_added_mass>`` on the
  link's ``<inertial>``, integrated by DART (gz-physics ``dartsim/src/AddedMassFeatures.cc``),
  which is the default; Bullet and MuJoCo ignore it, so the legacy form is offered there too.

Buoyancy: gz-sim's Buoyancy system takes volume and centre of volume from the link's
``<collision>`` shapes only (``src/systems/buoyancy/Buoyancy.cc``: Σ shape volume, the
volume-weighted collision positions); a link without one gets no buoyancy.  The export writes
one sphere of volume ∇ centred on the centre of buoyancy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from auvmodel.pipeline.exports.common import ExportError, ExportReport, Model

GzVersion = Literal["fortress", "garden", "harmonic"]
DEFAULT_GZ_VERSION: GzVersion = "harmonic"


@dataclass(frozen=True)
class GzTarget:
    name: str
    release: str
    sdf_version: str
    hydrodynamics: tuple[str, str]          # plugin filename, class name
    buoyancy: tuple[str, str]
    fluid_added_mass: bool                  # the SDF/physics path exists
    sdformat: str

    def physics(self, added_mass: str) -> str:
        if added_mass == "fluid":
            return ("DART (gz-physics dartsim, the default engine): it integrates "
                    "<fluid_added_mass>; Bullet and MuJoCo ignore it (export with "
                    "--legacy-added-mass for them)")
        return ("any engine (DART, Bullet): added mass by the Hydrodynamics plugin's "
                "legacy terms, explicit (known to be less stable than DART's)")


TARGETS: dict[str, GzTarget] = {
    "fortress": GzTarget("fortress", "Gazebo Fortress (ign-gazebo 6, ROS 2 Humble)", "1.9",
                         ("ignition-gazebo-hydrodynamics-system",
                          "ignition::gazebo::systems::Hydrodynamics"),
                         ("ignition-gazebo-buoyancy-system",
                          "ignition::gazebo::systems::Buoyancy"), False, "sdformat 12"),
    "garden": GzTarget("garden", "Gazebo Garden (gz-sim 7)", "1.10",
                       ("gz-sim-hydrodynamics-system", "gz::sim::systems::Hydrodynamics"),
                       ("gz-sim-buoyancy-system", "gz::sim::systems::Buoyancy"), False,
                       "sdformat 13"),
    "harmonic": GzTarget("harmonic", "Gazebo Harmonic and later (gz-sim 8+)", "1.11",
                         ("gz-sim-hydrodynamics-system", "gz::sim::systems::Hydrodynamics"),
                         ("gz-sim-buoyancy-system", "gz::sim::systems::Buoyancy"), True,
                         "sdformat 14"),
}


def target(name: str | None) -> GzTarget:
    key = name or DEFAULT_GZ_VERSION
    if key not in TARGETS:
        raise ExportError(f"unknown gz-sim target '{name}'",
                          hint=f"one of {', '.join(TARGETS)}")
    return TARGETS[key]


def displaced_volume(m: Model, report: ExportReport, neutrally_buoyant: bool = False
                     ) -> float:
    """∇ [m³] for the buoyancy volume: the spec's volume, B/(ρg), or m/ρ when the vehicle is
    declared neutrally buoyant; refused when none is known (the vehicle would sink)."""
    if m.volume is not None:
        return m.volume
    if m.buoyancy is not None:
        report.notes.append("volume = buoyancy / (rho g)")
        return m.buoyancy / (m.rho * m.g)
    if neutrally_buoyant and m.mass is not None:
        report.notes.append(f"declared neutrally buoyant: volume = mass / rho = "
                            f"{m.mass:g} / {m.rho:g}")
        return m.mass / m.rho
    raise ExportError(
        "the spec has no displaced volume (rigid_body.volume or buoyancy): gz-sim's Buoyancy "
        "system would give the vehicle no buoyancy at all",
        hint="give the displaced volume and the centre of buoyancy (auvmodel rigid-body "
             "--volume V --cb X Y Z), or declare the vehicle neutrally buoyant "
             "(--neutrally-buoyant; it needs the mass)")


def sphere_radius(volume: float) -> float:
    """Radius [m] of the sphere of volume ∇: (3∇ / 4π)^(1/3)."""
    return (3.0 * volume / (4.0 * math.pi)) ** (1.0 / 3.0)
