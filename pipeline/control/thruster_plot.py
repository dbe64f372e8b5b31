"""The attainable polygon of a DOF pair (matplotlib, extra ``plot``)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from auvmodel.parsers.records import ROTATIONAL

from auvmodel.pipeline.damping.plot import pyplot, save
from auvmodel.pipeline.control.allocation import attainable_polygon, attainable_wrench
from auvmodel.pipeline.vehicle.thrusters import Thrusters

SYMBOL = {"surge": "X", "sway": "Y", "heave": "Z", "roll": "K", "pitch": "M", "yaw": "N"}


def _label(dof: str) -> str:
    return f"{dof} {SYMBOL[dof]} [{'N m' if dof in ROTATIONAL else 'N'}]"


def plot_polygon(thrusters: Thrusters, pair: tuple[str, str], path: str | Path) -> np.ndarray:
    """Plot {(τ_i, τ_j)} attainable with the other four DOFs at zero; returns its vertices.

    The pure-DOF limits (each DOF alone) are marked on the axes; a DOF no thruster reaches
    makes the set a segment, drawn as one.
    """
    T, lo, hi = thrusters.matrix, thrusters.f_min, thrusters.f_max
    poly = attainable_polygon(T, lo, hi, pair)
    aw = attainable_wrench(T, lo, hi)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 5.0))
    if len(poly) >= 3:
        closed = np.vstack([poly, poly[:1]])
        ax.fill(closed[:, 0], closed[:, 1], color="tab:blue", alpha=0.25,
                label="attainable (other DOFs at zero)")
        ax.plot(closed[:, 0], closed[:, 1], color="tab:blue", lw=1.5)
    else:
        ax.plot(poly[:, 0], poly[:, 1], color="tab:blue", lw=3,
                label="attainable (a segment: one DOF is not reached)")
    ax.plot(poly[:, 0], poly[:, 1], "o", color="tab:blue", ms=4)
    a, b = aw[pair[0]], aw[pair[1]]
    ax.plot([a.minimum, a.maximum], [0, 0], "s", color="tab:red", ms=6,
            label=f"{pair[0]} alone [{a.minimum:.3g}, {a.maximum:.3g}]")
    ax.plot([0, 0], [b.minimum, b.maximum], "D", color="tab:green", ms=6,
            label=f"{pair[1]} alone [{b.minimum:.3g}, {b.maximum:.3g}]")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.axvline(0, color="0.6", lw=0.8)
    ax.set_xlabel(_label(pair[0]))
    ax.set_ylabel(_label(pair[1]))
    ax.set_title(f"Attainable {SYMBOL[pair[0]]}–{SYMBOL[pair[1]]} set, "
                 f"{len(thrusters.names)} thrusters")
    # room around the set so the markers at its corners stay visible
    span = np.ptp(poly, axis=0) if len(poly) > 1 else np.ones(2)
    span = np.where(span > 0, span, 1.0)
    ax.set_xlim(poly[:, 0].min() - 0.12 * span[0], poly[:, 0].max() + 0.12 * span[0])
    ax.set_ylim(poly[:, 1].min() - 0.12 * span[1], poly[:, 1].max() + 0.35 * span[1])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    save(fig, path)
    return poly
