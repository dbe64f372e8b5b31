"""The one ownership rule for writing into a spec.

Every block a command writes carries ``owner`` (the command).  ``put_block`` is the only way
a block gets into a spec: it returns a new spec with the block in place, refuses to replace a
block another command owns (``OwnershipError``), and keeps every key it does not own —
sibling blocks, derived numbers, experiments, anything a later schema adds.  Derived numbers
(a DOF's nominal, the merged added-mass matrix) are recomputed by the caller's merge after
the put; they belong to no command.
"""
from __future__ import annotations

import copy
from typing import Mapping

from auvmodel.parsers.errors import SpecError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.core.blocks import ActuatorsBlock               # thrusters
from auvmodel.pipeline.core.blocks import (AddedMassExperiment, AddedMassSource, Block,
                                           CompensatorBlock, DampingMatrixSource,
                                           DampingSource, RigidBodyBlock, Where,
                                           empty_damping_entry)


class OwnershipError(SpecError):
    """A command tried to replace a block that another command wrote."""


# section → (record type, the keys from the spec's root to the container, what names it)
SECTIONS: dict[str, tuple[type[Block], tuple[str, ...], str]] = {
    **{f"damping.{dof}": (DampingSource, ("damping", dof, "sources"), "source")
       for dof in DOFS},
    "added_mass": (AddedMassSource, ("added_mass", "sources"), "source"),
    "added_mass.experiments": (AddedMassExperiment, ("added_mass", "experiments"), "source"),
    "compensator": (CompensatorBlock, ("compensator",), "DOF"),
    "rigid_body": (RigidBodyBlock, (), ""),
    "damping_matrix": (DampingMatrixSource, ("damping_matrix", "sources"), "source"),
    "actuators": (ActuatorsBlock, (), ""),
}
# the option a command offers for choosing another name, for the error's hint
RENAME_HINT = {"source": "give this one another name with --source",
               "DOF": "remove the other command's block first (or start a new spec)",
               "": "start a new spec or remove the block first"}


def owner_of(spec: Mapping, section: str, name: str | None = None) -> str | None:
    """The owner of a block, or None when the spec has no such block."""
    block = _get(spec, section, name)
    return None if block is None else block.get("owner")


def get_block(spec: Mapping, section: str, name: str | None = None) -> Block | None:
    """The typed record of one block, or None."""
    cls = _section(section)[0]
    raw = _get(spec, section, name)
    return None if raw is None else cls.from_block(raw, Where(keys=_keys(section, name)))


def put_block(spec: Mapping, section: str, name: str | None, block: Block | Mapping,
              owner: str) -> dict:
    """A new spec with ``block`` at ``section``/``name``, owned by ``owner``.

    Parameters
    ----------
    spec : the spec to start from (not changed).
    section : a key of ``SECTIONS`` (``damping.surge``, ``added_mass``, ``rigid_body`` …).
    name : the source name (or the DOF for ``compensator``; None for ``rigid_body``).
    block : the block, as its record type or as a plain mapping (validated here).
    owner : the command writing it; replacing a block of another owner is refused.
    """
    cls, keys, what = _section(section)
    if (name is None) != (what == ""):
        raise ValueError(f"section {section!r} takes {'no name' if not what else 'a name'}")
    old = _get(spec, section, name)
    if old is not None and old.get("owner") not in (None, owner):
        label = f"{section} {what} '{name}'" if what else section
        raise OwnershipError(f"{label} belongs to `auvmodel {old.get('owner')}`, not "
                             f"`auvmodel {owner}`", hint=RENAME_HINT[what])
    plain = block.to_block() if isinstance(block, Block) else copy.deepcopy(dict(block))
    plain["owner"] = owner
    record = cls.from_block(plain, Where(keys=_keys(section, name)))   # validate
    out = copy.deepcopy(dict(spec))
    if not keys:
        out[section] = record.to_block()
        return out
    if section.startswith("damping.") and not isinstance(
            (out.get("damping") or {}).get(keys[1]), dict):
        out.setdefault("damping", {})[keys[1]] = empty_damping_entry(keys[1])
    container = out
    for k in keys:
        nxt = container.get(k)
        if not isinstance(nxt, dict):
            nxt = {}
            container[k] = nxt
        container = nxt
    container[name] = record.to_block()
    if section.startswith("damping."):        # DOFs in their canonical order
        out["damping"] = {d: out["damping"][d] for d in DOFS if d in out["damping"]}
    return out


def _section(section: str):
    if section not in SECTIONS:
        raise ValueError(f"unknown spec section {section!r}; known: {', '.join(SECTIONS)}")
    return SECTIONS[section]


def _keys(section: str, name: str | None) -> tuple:
    keys = _section(section)[1]
    return (section,) if not keys else keys + (name,)


def _get(spec: Mapping, section: str, name: str | None):
    node = spec
    for k in _keys(section, name):
        if not isinstance(node, Mapping) or k not in node:
            return None
        node = node[k]
    return node if isinstance(node, Mapping) else None
