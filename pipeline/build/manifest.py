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

Paths are relative to the manifest; errors name the manifest's line.  Every key and its type
is a row of ``manifest_schema`` (printed by ``auvmodel build --schema``).
"""
from __future__ import annotations

import re
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.yamlfile import Located, load

from auvmodel.pipeline.build.manifest_schema import EXPORTS, ROOT, section_at, validate
from auvmodel.pipeline.build.manifest_types import Section, label

TOP = set(ROOT.allowed)
FLAG = re.compile(r"(?<![\w-])--([a-z][a-z0-9-]*)")


@dataclass(frozen=True)
class Manifest:
    path: str
    doc: Located
    name: str
    base: Path
    data: dict = field(default_factory=dict)
    inputs: list = field(default_factory=list)        # every file the stages read (build)

    def file(self, raw: str, *keys) -> str:
        p = (self.base / str(raw)).resolve()
        if not p.exists():
            raise self.doc.error(f"'{raw}' does not exist", *keys,
                                 hint="paths are relative to the manifest")
        self.inputs.append(str(p))
        return str(p)

    def line(self, *keys) -> int:
        return self.doc.line(*keys)

    @contextmanager
    def stage(self, *keys):
        """Run a stage for the manifest entry at ``keys``: its bad-input errors come out in
        manifest words (``rho:`` on the source, not ``--rho``) with the entry's line."""
        try:
            yield
        except AuvModelError as exc:
            raise self.reworded(exc, *keys) from exc

    def reworded(self, exc: AuvModelError, *keys) -> AuvModelError:
        section = section_at(self.data, keys)
        message, hint = reword(exc.message, section), reword(exc.hint, section)
        path, line = exc.path, exc.line
        where = f"{label(keys)} at {self.path}:{self.line(*keys)}"
        if path is None:
            path, line = self.path, self.line(*keys)
        elif Path(path).resolve() != Path(self.path).resolve():
            hint = f"{hint}; the manifest entry is {where}" if hint else (
                f"the manifest entry is {where}")
        try:
            return type(exc)(message, path, line, exc.text, hint)
        except TypeError:                 # a subclass with its own signature
            return AuvModelError(message, path, line, exc.text, hint)


def read_manifest(path: str) -> Manifest:
    """Read and check a manifest: every section typed, unknown keys refused at their line."""
    doc = load(path)
    data = validate(doc)
    return Manifest(str(path), doc, str(data["name"]), Path(path).resolve().parent, data)


def reword(text: str | None, section: Section) -> str | None:
    """A stage's message in manifest words: ``--rho`` → ``rho:``, the section's own phrases
    (``--model NAME`` → ``model: NAME``), ``the command line`` → ``the manifest``."""
    if not text:
        return text
    text = re.sub(r"\bCLI (?=--)", "", text)
    text = re.sub(r"--units '([^'=]*)=UNIT'", r"`units: {\1: UNIT}`", text)
    for cli, words in sorted(section.flags.items(), key=lambda kv: -len(kv[0])):
        text = re.sub(re.escape(cli) + r"(?![\w-])", lambda _, w=words: w, text)
    text = text.replace("the command line", "the manifest")

    def key(m: re.Match) -> str:
        name = m.group(1).replace("-", "_")
        if name in section.allowed:
            return f"`{name}:`"
        return f"`auvmodel {section.command or 'build'} --{m.group(1)}` (no manifest key)"
    text = FLAG.sub(key, text)
    return re.sub(r"(`[^`]+`)(?: or \1)+", r"\1", text)


__all__ = ["Manifest", "read_manifest", "reword", "EXPORTS", "TOP"]
