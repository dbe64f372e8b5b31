"""Damping plots (extra ``plot``): points, each source's curve, the nominal and its band,
one panel per DOF, as in seed 000 Figs. 10 and 14."""
from __future__ import annotations

import warnings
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


def save(fig, path: str | Path, dpi: int = 110, tight: bool = True) -> None:
    """The figure as a PNG, written atomically, and closed."""
    import io

    plt = pyplot()
    if tight:
        fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    write_atomic(path, buf.getvalue())


def _coef(d: dict, term: str) -> float:
    return d[term]["value"] if isinstance(d[term], dict) else d[term]


def source_curves(entry: dict, v):
    """Each source's curve (and each direction's, when it was fitted per direction) on the
    speeds ``v``, NaN beyond the speed range the source is valid for.

    Returns a list of (source name, direction key, F(v) [N | N m]).
    """
    import numpy as np

    out = []
    for name, src in entry["sources"].items():
        dirs = src.get("directions") or {"symmetric": src["symmetric"]}
        for key, d in dirs.items():
            rng = d.get("speed_range") or src["symmetric"].get("speed_range") or [0, np.inf]
            f = _coef(d, "linear") * v + _coef(d, "quadratic") * v * v
            out.append((name, key, np.where(v <= rng[1] * (1 + 1e-9), f, np.nan)))
    return out


def damping_band(entry: dict, v):
    """The band of the sources: the pointwise envelope (min, max) of their curves on ``v``.

    Not the box of the coefficient intervals: the smallest linear and the smallest quadratic
    term usually come from different sources, so the box's corner curves match no source
    and reach beyond all of them.  Where no source is valid the band is NaN.
    """
    import numpy as np

    curves = np.array([c for _, _, c in source_curves(entry, v)])
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # all-NaN columns: no source
        return np.nanmin(curves, axis=0), np.nanmax(curves, axis=0)


def source_colours(spec: dict) -> dict[str, str]:
    """One colour per source name, the same in every panel (tab10, then tab20)."""
    names = list(dict.fromkeys(n for e in spec["damping"].values() for n in e["sources"]))
    palette = ([f"C{i}" for i in range(10)] + [f"tab:{c}" for c in
               ("olive", "cyan", "pink", "gray", "brown")])
    return {n: palette[i % len(palette)] for i, n in enumerate(names)}


def grid_shape(n: int, ncols: int = 3) -> tuple[int, int]:
    """(rows, columns) of a panel grid: up to three columns (four panels as 2 × 2), so six
    DOFs stay readable."""
    cols = 2 if n == 4 and ncols >= 2 else min(ncols, max(n, 1))
    return -(-n // cols), cols


def plot_damping(spec: dict, path: str | Path, dofs: list[str] | None = None) -> None:
    """Points, each source's curve (one colour per source across panels), the nominal and
    the band the sources span (their envelope), one panel per DOF in a grid."""
    import numpy as np

    plt = pyplot()
    entries = [(d, e) for d, e in spec["damping"].items() if not dofs or d in dofs]
    if not entries:
        raise AuvModelError("the spec has no damping to plot")
    colours = source_colours(spec)
    rows, cols = grid_shape(len(entries))
    fig, axes = plt.subplots(rows, cols, figsize=(4.4 * cols, 3.5 * rows + 0.6),
                             squeeze=False)
    styles = {"positive": "--", "symmetric": "--", "negative": ":"}
    handles = {}
    for ax, (dof, entry) in zip(axes.flat, entries):
        vmax = max([((d.get("speed_range") or src["symmetric"].get("speed_range") or [0, 1])[1])
                    for src in entry["sources"].values()
                    for d in (src.get("directions") or {"s": src["symmetric"]}).values()]
                   or [1.0])
        v = np.linspace(0, vmax, 200)
        lo, hi = damping_band(entry, v)
        h = ax.fill_between(v, lo, hi, color="0.85", lw=0, label="band of the sources")
        handles.setdefault("band of the sources", h)
        for name, key, f in source_curves(entry, v):
            label = name if key != "negative" else f"{name} (negative direction)"
            h, = ax.plot(v, f, styles.get(key, "--"), color=colours[name], lw=1.4, label=label)
            handles.setdefault(label, h)
        for name, src in entry["sources"].items():
            for d in (src.get("directions") or {}).values():
                pts = d.get("points") or (d.get("points_binned") or {}).get("bins") or []
                if pts:
                    ax.plot([abs(p["speed"]) for p in pts], [abs(p["force"]) for p in pts],
                            "o", ms=3.5, color=colours[name])
        nom = entry.get("nominal")
        if nom:
            h, = ax.plot(v, nom["linear"] * v + nom["quadratic"] * v * v, "k-", lw=2,
                         label="nominal")
            handles.setdefault("nominal", h)
        flag = ((entry.get("margin") or {}).get("disagreement") or {}).get("flagged")
        rot = dof in ROTATIONAL
        ax.set_xlabel("angular velocity [rad/s]" if rot else "velocity [m/s]")
        ax.set_ylabel("damping moment [N·m]" if rot else "damping force [N]")
        ax.set_title(dof + ("  (sources disagree)" if flag else ""),
                     color="firebrick" if flag else "black")
        ax.set_xlim(0, vmax)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(entries):]:
        ax.set_visible(False)
    fig.legend(list(handles.values()), list(handles), loc="lower center", fontsize=8,
               ncol=min(len(handles), 4), frameon=False)
    fig.tight_layout(rect=(0, (0.05 + 0.025 * (len(handles) // 4)) * 2 / (rows + 1), 1, 1))
    save(fig, path, tight=False)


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
