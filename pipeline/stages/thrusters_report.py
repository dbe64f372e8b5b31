"""What ``auvmodel thrusters`` reports: T, rank, the attainable wrench, the speed envelope,
the gates, and the attainable polygon of a DOF pair (plot)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvmodel.parsers.errors import SpecError
from auvmodel.parsers.records import DOFS, ROTATIONAL

from auvmodel.pipeline.control.allocation import (Controllability, DofLimit,
                                                  attainable_wrench, controllability)
from auvmodel.pipeline.control.envelope import SpeedLimit, speed_envelope
from auvmodel.pipeline.stages.thrusters import spec_thrusters
from auvmodel.pipeline.vehicle.thrusters import Thrusters


@dataclass(frozen=True, eq=False)
class ThrusterAnalysis:
    thrusters: Thrusters
    matrix: np.ndarray
    controllability: Controllability
    attainable: dict[str, DofLimit]
    envelope: dict[str, SpeedLimit]


def _damping(spec: dict):
    """Nominal D_L, D_Q per DOF and their margin intervals, from the spec's damping block."""
    lin, quad, iv = np.zeros(6), np.zeros(6), {}
    for k, dof in enumerate(DOFS):
        e = (spec.get("damping") or {}).get(dof) or {}
        nom = e.get("nominal")
        if not nom:
            continue
        lin[k], quad[k] = nom["linear"], nom["quadratic"]
        m = e.get("margin") or {}
        if (m.get("linear") or {}).get("interval") and (m.get("quadratic") or {}).get("interval"):
            iv[dof] = (tuple(m["linear"]["interval"]), tuple(m["quadratic"]["interval"]))
    return lin, quad, iv


def analyse(spec: dict) -> ThrusterAnalysis:
    """The spec's thrusters against its damping (module docstring)."""
    th = spec_thrusters(spec)
    if th is None:
        raise SpecError("the spec has no actuators block",
                        hint="add the thrusters with `auvmodel thrusters SPEC --layout "
                             "LAYOUT.yaml -o SPEC` (or `actuators:` in the manifest)")
    T = th.matrix
    aw = attainable_wrench(T, th.f_min, th.f_max)
    lin, quad, iv = _damping(spec)
    return ThrusterAnalysis(th, T, controllability(T), aw, speed_envelope(aw, lin, quad, iv))


def gates(a: ThrusterAnalysis, required_dofs=(), required_speed=None) -> list[dict]:
    """Gate rows (``build``'s format): a DOF the mission needs is uncontrolled; the maximum
    speed (forward, and reverse for a negative requirement) is below a required speed."""
    out = []
    for dof in required_dofs:
        ok = dof in a.controllability.controlled
        out.append({"name": f"controllable {dof}", "passed": ok,
                    "detail": f"rank {a.controllability.rank}; controlled: "
                              f"{', '.join(a.controllability.controlled) or 'none'}"})
    for dof, need in (required_speed or {}).items():
        s = a.envelope[dof]
        have = s.speed_max if need >= 0 else s.speed_min
        ok = have is not None and abs(have) >= abs(need)
        shown = "none" if have is None else f"{have:.4g}"
        out.append({"name": f"speed {dof}", "passed": ok,
                    "detail": f"steady speed at the attainable force {shown} {s.unit} "
                              f"(required {need:g} {s.unit})"})
    return out


def _fmt(x) -> str:
    return "-" if x is None else f"{x:.4g}"


def _iv(iv) -> str:
    return "-" if iv is None else f"[{iv[0]:.4g}, {iv[1]:.4g}]"


def report_text(a: ThrusterAnalysis) -> str:
    """Plain-text tables for the terminal."""
    names = a.thrusters.names
    w = max(8, *(len(n) + 1 for n in names))
    lines = ["Thrust configuration matrix T (tau = T f; rows X Y Z [N/N], K M N [N m/N]):",
             " " * 6 + "".join(n.rjust(w) for n in names)]
    for k, label in enumerate(("X", "Y", "Z", "K", "M", "N")):
        lines.append(f"  {label:<4}" + "".join(f"{x:{w}.4f}" for x in a.matrix[k]))
    c = a.controllability
    lines += ["", f"rank {c.rank}; controlled: {', '.join(c.controlled) or 'none'}; "
                  f"uncontrolled: {', '.join(c.uncontrolled) or 'none'}", "",
              "Thrust limits [N]: " + ", ".join(
                  f"{t.name} [{t.thrust_limits[0]:.4g}, {t.thrust_limits[1]:.4g}]"
                  for t in a.thrusters.thrusters), "",
              "Attainable wrench, each DOF alone (others held at zero):",
              f"  {'DOF':<6}{'min':>10}{'max':>10}  unit"]
    for dof in DOFS:
        lim = a.attainable[dof]
        lines.append(f"  {dof:<6}{lim.minimum:10.4g}{lim.maximum:10.4g}  "
                     f"{'N m' if dof in ROTATIONAL else 'N'}")
    lines += ["", "Speed envelope (steady speed at the attainable force; interval from the "
                  "damping margins):",
              f"  {'DOF':<6}{'forward':>10} {'interval':>20}{'reverse':>10} {'interval':>20}"]
    for dof in DOFS:
        s = a.envelope[dof]
        lines.append(f"  {dof:<6}{_fmt(s.speed_max):>10} {_iv(s.speed_max_interval):>20}"
                     f"{_fmt(s.speed_min):>10} {_iv(s.speed_min_interval):>20}  {s.unit}"
                     + (f"  ({s.note})" if s.note else ""))
    return "\n".join(lines) + "\n"


def markdown_lines(a: ThrusterAnalysis) -> list[str]:
    """The build report's section."""
    c = a.controllability
    out = ["", "## Thrusters", "",
           f"{len(a.thrusters.names)} thrusters ({', '.join(a.thrusters.names)}); T has rank "
           f"{c.rank}: controlled {', '.join(c.controlled) or 'none'}; uncontrolled "
           f"{', '.join(c.uncontrolled) or 'none'}.", "",
           "| DOF | attainable min | attainable max | forward speed | interval | reverse speed "
           "| interval |", "|---|---|---|---|---|---|---|"]
    for dof in DOFS:
        lim, s = a.attainable[dof], a.envelope[dof]
        unit = "N m" if dof in ROTATIONAL else "N"
        out.append(f"| {dof} | {lim.minimum:.4g} {unit} | {lim.maximum:.4g} {unit} | "
                   f"{_fmt(s.speed_max)} | {_iv(s.speed_max_interval)} | {_fmt(s.speed_min)} "
                   f"| {_iv(s.speed_min_interval)} |")
    out += ["", "Attainable: each DOF alone, the others held at zero. Speeds [m/s, rad/s]: "
                "steady speed at that force, D_L u + D_Q u|u| = X, interval from the damping "
                "margins (bollard thrust: an upper bound at speed)."]
    notes = [f"{d}: {s.note}" for d, s in a.envelope.items() if s.note]
    out += [f"* {n}" for n in notes] if notes else []
    return out


def analysis_block(a: ThrusterAnalysis) -> dict:
    """The analysis as a plain mapping (YAML report)."""
    c = a.controllability
    return {
        "thrusters": list(a.thrusters.names), "configuration_matrix": a.matrix.tolist(),
        "rank": c.rank, "singular_values": list(c.singular_values),
        "controlled": list(c.controlled), "uncontrolled": list(c.uncontrolled),
        "attainable_wrench": {d: {"min": x.minimum, "max": x.maximum,
                                  "thrust_at_max": list(x.thrust_at_maximum),
                                  "thrust_at_min": list(x.thrust_at_minimum)}
                              for d, x in a.attainable.items()},
        "speed_envelope": {d: {"force": [s.force_min, s.force_max],
                               "speed_forward": s.speed_max, "speed_reverse": s.speed_min,
                               "forward_interval": None if s.speed_max_interval is None
                               else list(s.speed_max_interval),
                               "reverse_interval": None if s.speed_min_interval is None
                               else list(s.speed_min_interval),
                               "unit": s.unit, "note": s.note} for d, s in a.envelope.items()},
        "conventions": {"attainable": "each DOF alone, the other five held at zero",
                        "speed": "D_L u + D_Q u|u| = attainable force; interval from the "
                                 "damping margins"}}


def plot(a: ThrusterAnalysis, pair: tuple[str, str], path) -> None:
    from auvmodel.pipeline.control.thruster_plot import plot_polygon
    plot_polygon(a.thrusters, pair, path)


__all__ = ["ThrusterAnalysis", "analyse", "analysis_block", "gates", "markdown_lines",
           "plot", "report_text", "run_thrusters"]


def run_thrusters(spec: dict | None, layout: str | None, command: str, required_dofs=(),
                  required_speed=None) -> tuple[dict, ThrusterAnalysis, list[dict]]:
    """``auvmodel thrusters``: put the layout (when given), analyse, evaluate the gates."""
    from auvmodel.pipeline.stages.thrusters import put_actuators
    if layout is not None:
        spec = put_actuators(spec, layout, command)
    elif spec is None:
        raise SpecError("give a SPEC with an actuators block, or --layout LAYOUT.yaml")
    a = analyse(spec)
    return spec, a, gates(a, required_dofs, required_speed)
