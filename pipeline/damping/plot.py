"""Damping plots (extra ``plot``): points, each source's curve, the nominal and its band,
one panel per DOF, as in seed 000 Figs. 10 and 14."""
from __future__ import annotations

from pathlib import Path

from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.records import ROTATIONAL

from auvmodel.pipeline.core.atomic import write_atomic


def pyplot():
    """matplotlib's pyplot on the Agg backend, or a clear error naming the extra."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise AuvModelError("plotting needs matplotlib",
                            hint="install the plot extra: pip install 'auvmodel[plot]'") from None
    return plt


def save(fig, path: str | Path, dpi: int = 110) -> None:
    """The figure as a PNG, written atomically, and closed."""
    import io

    plt = pyplot()
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    write_atomic(path, buf.getvalue())


def plot_damping(spec: dict, path: str | Path, dofs: list[str] | None = None) -> None:
    import numpy as np

    plt = pyplot()

    entries = [(d, e) for d, e in spec["damping"].items() if not dofs or d in dofs]
    if not entries:
        raise AuvModelError("the spec has no damping to plot")
    fig, axes = plt.subplots(1, len(entries), figsize=(4.2 * len(entries), 3.6), squeeze=False)
    for ax, (dof, entry) in zip(axes[0], entries):
        vmax = 0.0
        for name, src in entry["sources"].items():
            dirs = src.get("directions") or {"symmetric": src["symmetric"]}
            for key, d in dirs.items():
                rng = d.get("speed_range") or src["symmetric"].get("speed_range") or [0, 1]
                vmax = max(vmax, rng[1])
                v = np.linspace(0, rng[1], 100)
                lin = d["linear"]["value"] if isinstance(d["linear"], dict) else d["linear"]
                quad = (d["quadratic"]["value"] if isinstance(d["quadratic"], dict)
                        else d["quadratic"])
                label = name if key in ("positive", "symmetric") else f"{name} ({key})"
                line, = ax.plot(v, lin * v + quad * v * v, "--", lw=1.2, label=label)
                pts = d.get("points") or []
                if pts:
                    ax.plot([abs(p["speed"]) for p in pts], [abs(p["force"]) for p in pts],
                            "o", ms=4, color=line.get_color())
        nom, margin = entry.get("nominal"), entry.get("margin") or {}
        if nom and vmax > 0:
            v = np.linspace(0, vmax, 100)
            f = nom["linear"] * v + nom["quadratic"] * v * v
            ax.plot(v, f, "k-", lw=2, label="nominal")
            lo = [margin["linear"]["interval"][0], margin["quadratic"]["interval"][0]]
            hi = [margin["linear"]["interval"][1], margin["quadratic"]["interval"][1]]
            ax.fill_between(v, lo[0] * v + lo[1] * v * v, hi[0] * v + hi[1] * v * v,
                            color="0.8", alpha=0.6, label="source span")
        rot = dof in ROTATIONAL
        ax.set_xlabel("angular velocity [rad/s]" if rot else "velocity [m/s]")
        ax.set_ylabel("damping moment [N·m]" if rot else "damping force [N]")
        ax.set_title(dof)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    save(fig, path)


def plot_decay(runs, path: str | Path) -> None:
    """Each decay record: the tracked angle and the fitted solution, with the residuals."""
    plt = pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True,
                             gridspec_kw={"height_ratios": [3, 1]})
    for k, run in enumerate(runs):
        t, theta = run.angle.t, run.angle.theta
        line, = axes[0].plot(t, theta, ".", ms=3, label=f"track {k + 1}")
        axes[0].plot(t, run.fit.theta_fit, "-", lw=1, color=line.get_color(),
                     label=f"fit: m_a {run.added_mass.value:.4g}")
        axes[1].plot(t, run.fit.residuals, ".", ms=2, color=line.get_color())
    axes[0].set_ylabel("angle [rad]")
    axes[0].set_title(f"free decay ({runs[0].dof}, {runs[0].rig})")
    axes[0].legend(fontsize=7)
    axes[1].set_ylabel("residual [rad]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    save(fig, path, dpi=100)
