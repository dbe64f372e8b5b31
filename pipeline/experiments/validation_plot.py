"""Overlay plots of a validation (``validate --plot``): logged and predicted ν per DOF.

One PNG per log, a panel per logged DOF: the logged velocity (grey), the model's prediction
over each window (coloured, each window restarting from the logged state), the fit % in the
title.  ``--plot FILE.png`` with one log writes that file; a folder (or several logs) gets
``<log stem>.png`` per log.  matplotlib on Agg, files written atomically.
"""
from __future__ import annotations

from pathlib import Path

from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.damping.plot import pyplot, save
from auvmodel.pipeline.experiments.log_series import Series
from auvmodel.pipeline.experiments.validation import Validation

UNITS = ("m/s",) * 3 + ("rad/s",) * 3


def plot_paths(target: str, logs: list[str]) -> list[Path]:
    """The PNG of each log for ``--plot TARGET`` (module docstring)."""
    t = Path(target)
    if t.suffix.lower() == ".png" and len(logs) == 1:
        return [t]
    folder = t.with_suffix("") if t.suffix.lower() == ".png" else t
    stems = [Path(p).stem or Path(p).name for p in logs]
    return [folder / (f"{s}-{k + 1}.png" if stems.count(s) > 1 else f"{s}.png")
            for k, s in enumerate(stems)]


def plot_validation(series: Series, run: Validation, path: str | Path,
                    title: str | None = None) -> None:
    """One overlay figure of a run (module docstring)."""
    plt = pyplot()
    dofs = [j for j in range(6) if series.dofs_logged[j]]
    fig, axes = plt.subplots(len(dofs), 1, figsize=(10, 1.9 * len(dofs) + 0.6), sharex=True,
                             squeeze=False)
    pred = run.predicted
    for ax, j in zip(axes[:, 0], dofs):
        ax.plot(series.t, series.nu[:, j], color="0.6", lw=0.7, label="logged")
        ax.plot(series.t, pred[:, j], color="tab:blue", lw=1.0, label="predicted")
        f = run.dofs[DOFS[j]]
        ax.set_ylabel(f"{DOFS[j]}\n[{UNITS[j]}]")
        ax.set_title(f"{DOFS[j]}: " + (f"fit {f.fit:.1f} %" if f.fit is not None
                                       else (f.note or "no fit")), fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    for a, b in run.spans:
        for ax in axes[:, 0]:
            ax.axvline(a, color="0.85", lw=0.5)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(title or f"{run.path} (horizon {run.horizon:g} s)", fontsize=10)
    save(fig, path)
