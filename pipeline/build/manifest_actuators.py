"""The manifest's ``actuators`` section: the thruster layout file and the thruster gates."""
from __future__ import annotations

from dataclasses import dataclass

from auvmodel.parsers.thruster_layout import FINS_REFUSED

from auvmodel.pipeline.build.manifest_types import (Dof, DofMap, Key, ListOf, Num, Section,
                                                    Str, Type, label)


@dataclass(frozen=True)
class Refused(Type):
    """A key that is known and refused with its reason (not "unknown key")."""
    reason: str
    hint: str
    text = "(refused)"

    def check(self, doc, value, keys):
        raise doc.error(f"{label(keys)}: {self.reason}", *keys, hint=self.hint)


ACTUATORS = Section("actuators", (
    Key("layout", Str("path"), "thruster layout (auvmodel_thrusters: 1): positions, directions, "
        "thrust curves, limits, time constants", required=True),
    Key("required_dofs", ListOf(Dof()), "gate: DOFs the mission needs, each must be controlled"),
    Key("required_speed", DofMap(Num()), "gate: steady speed at the attainable force per DOF "
        "(negative: in reverse)", "m/s or rad/s"),
    Key("fins", Refused(FINS_REFUSED, "remove `fins:`; model the fins outside auvmodel"),
        "control surfaces: refused (not modelled)"),
), "the thrusters: the model's control inputs", command="thrusters",
    flags={"--layout": "`layout:`", "--require-dof": "`required_dofs:`",
           "--require-speed": "`required_speed:`"})
