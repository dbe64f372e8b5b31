"""``build``'s thruster stage: the manifest's ``actuators`` section into the spec, its gates,
its plot and its report section (``build.py`` calls these, one line each)."""
from __future__ import annotations

from pathlib import Path

from auvmodel.parsers.errors import AuvModelError

from auvmodel.pipeline.build.manifest import Manifest


def put(m: Manifest, spec: dict, command: str) -> dict:
    """The spec with the layout's ``actuators`` block (before the compensator, whose limit
    defaults to the attainable torque)."""
    a = m.data.get("actuators")
    if not a:
        return spec
    from auvmodel.pipeline.stages.thrusters import put_actuators
    with m.stage("actuators"):
        return put_actuators(spec, m.file(a["layout"], "actuators", "layout"), command)


def gates(m: Manifest, spec: dict) -> list[dict]:
    """Controllability of the required DOFs and the required speeds."""
    a = m.data.get("actuators") or {}
    if not spec.get("actuators") or not (a.get("required_dofs") or a.get("required_speed")):
        return []
    from auvmodel.pipeline.stages.thrusters_report import analyse, gates as rows
    return rows(analyse(spec), a.get("required_dofs") or (), a.get("required_speed"))


def plot(m: Manifest, spec: dict, out: Path, slug: str, notes: list[str]) -> list[str]:
    """The attainable surge–yaw polygon beside the damping plot."""
    if not spec.get("actuators") or not m.data.get("plots", True):
        return []
    from auvmodel.pipeline.stages.thrusters_report import analyse, plot as draw
    png = out / f"{slug}_thrusters.png"
    try:
        draw(analyse(spec), ("surge", "yaw"), png)
    except AuvModelError as exc:            # no matplotlib: the report says so
        notes.append(str(exc))
        return []
    return [str(png)]


def report_lines(spec: dict) -> list[str]:
    """The report's Thrusters section: attainable wrench and speed envelope."""
    if not spec.get("actuators"):
        return []
    from auvmodel.pipeline.stages.thrusters_report import analyse, markdown_lines
    return markdown_lines(analyse(spec))
