"""The vehicle manifest: everything one vehicle's model is built from, in one YAML file.

::

    auvmodel_manifest: 1
    name: CISCREA
    fluid: {rho: 1023.0, g: 9.81}
    reference_point: {name: CO, position: [0.0, 0.0, 0.0]}
    rigid_body: {mass: 15.5, cg: [0, 0, 0.02], inertia: [0.28, 0.34, 0.3578], about: cg,
                 products: [0, 0, 0], products_sign: fossen, volume: 0.0151, cb: [0, 0, 0]}
    added_mass:
      - {file: wamit/ciscrea_ma1.1, rho: 1025, length: 0.5}
      - {file: mcc/ciscrea_ma2.txt, axes: fossen}
    damping:
      - {file: starccm/surge.yaml}
      - {file: published/cfx_table8.yaml, weight: 1.0}
      - {pool: pool/runs.csv, thrust_table: pool/thrust.csv, source: pool, transient: false}
    compensator: {dof: yaw, target_linear: 1.2, range: [-4, 4], model: starccm, limit: 6,
                  warn_limits: false, use_intervals: true}
    overrides:                       # numbers the sources cannot give, visible in provenance
      damping: {sway: {linear: 4.88, quadratic: 57.48, reason: "seed 000 Table 9"}}
    exports: [json]
    gates: {max_margin_percent: 200, positive_definite: true}
    plots: true                      # the damping plot (false for large batches)

Paths are relative to the manifest; errors name the manifest's line.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from auvmodel.parsers import schema
from auvmodel.parsers.errors import ParseError
from auvmodel.parsers.records import DOFS
from auvmodel.parsers.yamlfile import Located, load

TOP = {"auvmodel_manifest", "name", "fluid", "reference_point", "rigid_body", "added_mass",
       "damping", "compensator", "overrides", "exports", "gates", "plots"}
EXPORTS = ("gz-sim", "uuv", "mss-mat", "json")


@dataclass(frozen=True)
class Manifest:
    path: str
    doc: Located
    name: str
    base: Path
    data: dict = field(default_factory=dict)

    def file(self, raw: str, *keys) -> str:
        p = (self.base / str(raw)).resolve()
        if not p.exists():
            raise self.doc.error(f"'{raw}' does not exist", *keys,
                                 hint="paths are relative to the manifest")
        return str(p)

    def line(self, *keys) -> int:
        return self.doc.line(*keys)


def read_manifest(path: str) -> Manifest:
    doc = load(path)
    schema.version(doc, "auvmodel_manifest")
    data = schema.mapping(doc, doc.data, allowed=TOP)
    if "name" not in data:
        raise doc.error("the manifest needs a 'name'")
    fluid = schema.mapping(doc, data.get("fluid") or {}, "fluid", allowed={"rho", "g"})
    for k in ("rho", "g"):
        if k in fluid:
            schema.number(doc, fluid[k], "fluid", k, positive=True)
    for section in ("added_mass", "damping"):
        items = data.get(section) or []
        if not isinstance(items, list):
            raise doc.error(f"'{section}' must be a list of sources", section)
        for i, item in enumerate(items):
            schema.mapping(doc, item, section, i)
            if not {"file", "mesh", "primitives", "pool"} & set(item):
                raise doc.error("a source needs 'file' (or 'mesh', 'primitives', 'pool')",
                                section, i)
    for i, kind in enumerate(data.get("exports") or []):
        if kind not in EXPORTS:
            raise doc.error(f"unknown export '{kind}'", "exports", i,
                            hint=f"use {', '.join(EXPORTS)}")
    for dof in ((data.get("overrides") or {}).get("damping") or {}):
        if dof not in DOFS:
            raise doc.error(f"unknown DOF '{dof}'", "overrides", "damping", dof)
    return Manifest(str(path), doc, str(data["name"]), Path(path).resolve().parent, data)


__all__ = ["Manifest", "read_manifest", "ParseError"]
