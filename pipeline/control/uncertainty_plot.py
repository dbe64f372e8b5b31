"""Plots of an uncertainty study (extra ``plot``): step-response envelopes, Bode bands and a
tornado chart, one panel per DOF (or output) in a grid of up to three columns.

Bands: the darker one holds 90 % of the sampled vehicles (5th–95th percentile at each time
or frequency), the lighter one every vehicle including the corners (the envelope a robust
design must cover); the black dashed line is the nominal.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from auvmodel.parsers.records import ROTATIONAL

from auvmodel.pipeline.damping.plot import grid_shape, pyplot, save
from auvmodel.pipeline.control.uncertainty_study import StudyResult

BAND, ENVELOPE, MEDIAN = "tab:blue", "#c6dbef", "tab:blue"


def _bands(ax, x, rows, every, nominal, log=False):
    p5, p50, p95 = np.nanpercentile(rows, [5, 50, 95], axis=0)
    ax.fill_between(x, np.nanmin(every, axis=0), np.nanmax(every, axis=0), color=ENVELOPE,
                    lw=0, label="envelope (all samples and corners)")
    ax.fill_between(x, p5, p95, color=BAND, alpha=0.35, lw=0, label="5-95 % of samples")
    ax.plot(x, p50, color=MEDIAN, lw=1.2, label="median")
    ax.plot(x, nominal, "k--", lw=1.4, label="nominal")
    if log:
        ax.set_xscale("log")
    ax.grid(alpha=0.3, which="both" if log else "major")


def _every(res: StudyResult, key: str):
    parts = [res.samples[key], res.nominal[key]]
    if res.corners is not None:
        parts.append(res.corners[key])
    return np.concatenate(parts)


def plot_responses(res: StudyResult, path: str | Path) -> None:
    """Velocity of each stepped DOF against time."""
    plt = pyplot()
    dofs = list(res.manoeuvre.steps)
    rows, cols = grid_shape(len(dofs))
    fig, axes = plt.subplots(rows, cols, figsize=(4.4 * cols, 3.3 * rows + 0.5), squeeze=False)
    t = res.samples["t"]
    for ax, dof in zip(axes.flat, dofs):
        key = f"{dof}.response"
        _bands(ax, t, res.samples[key], _every(res, key), res.nominal[key][0])
        rot = dof in ROTATIONAL
        thrust = res.manoeuvre.steps[dof]
        comp = " (compensated)" if dof in res.manoeuvre.steps and res.manoeuvre.compensate \
            and dof in res.pset.compensated else ""
        ax.set_title(f"{dof}: step of {thrust:.3g} {'N m' if rot else 'N'}{comp}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{'angular velocity [rad/s]' if rot else 'velocity [m/s]'}")
        ax.set_xlim(t[0], t[-1])
    _finish(fig, axes, len(dofs), rows)
    save(fig, path, tight=False)


def plot_bode(res: StudyResult, path: str | Path) -> None:
    """|ν_k/τ_k| [dB] and its phase [deg] of the linearised plants, per DOF: magnitude over
    phase, DOFs side by side (up to three per row)."""
    plt = pyplot()
    dofs = list(res.manoeuvre.bode_dofs)
    n = len(dofs)
    cols = min(3, n) if n != 4 else 2
    groups = -(-n // cols)
    fig = plt.figure(figsize=(4.4 * cols, 4.6 * groups + 0.4), layout="constrained")
    subs = np.atleast_1d(fig.subfigures(groups, 1))
    w = res.samples["w"]
    shown = (w >= 1e-2) & (w <= 1e2)
    mag = lambda h: 20 * np.log10(np.abs(h))  # noqa: E731
    ph = lambda h: np.degrees(np.unwrap(np.angle(h), axis=-1))  # noqa: E731
    first = None
    for g, sub in enumerate(subs):
        axes = sub.subplots(2, cols, sharex=True, squeeze=False,
                            gridspec_kw={"height_ratios": [3, 2]})
        for c in range(cols):
            i = g * cols + c
            if i >= n:
                axes[0, c].set_visible(False), axes[1, c].set_visible(False)
                continue
            dof = dofs[i]
            key = f"{dof}.bode"
            h_all = _every(res, key)[:, shown]
            h_s, h_n = res.samples[key][:, shown], res.nominal[key][0][shown]
            ax_m, ax_p = axes[0, c], axes[1, c]
            _bands(ax_m, w[shown], mag(h_s), mag(h_all), mag(h_n), log=True)
            _bands(ax_p, w[shown], ph(h_s), ph(h_all), ph(h_n), log=True)
            lo, hi = ax_p.get_ylim()
            mid = 0.5 * (lo + hi)
            ax_p.set_ylim(min(lo, mid - 50), max(hi, mid + 50))     # no zoom into noise
            unit = "(rad/s)/(N m)" if dof in ROTATIONAL else "(m/s)/N"
            comp = " (compensated: D_LA + δ)" if dof in res.pset.compensated else ""
            ax_m.set_title(f"{dof}: velocity / force{comp}", fontsize=10)
            ax_m.set_ylabel(f"|H| [dB re 1 {unit}]", fontsize=8)
            ax_p.set_ylabel("phase [deg]", fontsize=8)
            ax_p.set_xlabel("frequency [rad/s]")
            first = first or ax_m
    handles, labels = first.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    save(fig, path, tight=False)


def tornado_outputs(res: StudyResult) -> list[str]:
    """The outputs a tornado chart shows: each step's steady value and time constant, each
    bandwidth, each PID loop's phase margin."""
    keys = []
    for dof in res.manoeuvre.steps:
        keys += [f"{dof}.steady", f"{dof}.time_constant"]
    keys += [f"{d}.bandwidth" for d in res.manoeuvre.bode_dofs]
    keys += [f"{d}.pid.phase_margin" for d in res.manoeuvre.pid]
    def moves(k):            # an output no parameter moves (an integrator's 0) has no bars
        return any(np.isfinite(lo[k]) and np.isfinite(hi[k]) and (lo[k] != hi[k])
                   for lo, hi in res.swings.values())
    return [k for k in keys if k in res.nominal and np.isfinite(res.nominal[k][0])
            and moves(k)]


def plot_tornado(res: StudyResult, path: str | Path, top: int = 8) -> None:
    """One-at-a-time swings: each output with one parameter at the low (left colour) or
    high end of its interval, the others nominal; the largest ``top`` swings, sorted."""
    plt = pyplot()
    keys = tornado_outputs(res)
    rows, cols = grid_shape(len(keys))
    fig, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, 2.9 * rows + 0.5), squeeze=False)
    for ax, key in zip(axes.flat, keys):
        nom = res.nominal[key][0]
        swings = [(name, lo[key], hi[key]) for name, (lo, hi) in res.swings.items()]
        swings = [s for s in swings if np.isfinite(s[1]) and np.isfinite(s[2])
                  and abs(s[2] - s[1]) > 1e-9 * max(abs(nom), 1e-12)]
        swings.sort(key=lambda s: -abs(s[2] - s[1]))
        if swings:           # bars too short to see are left out (the list says how many)
            big = abs(swings[0][2] - swings[0][1])
            swings = [s for s in swings if abs(s[2] - s[1]) >= 1e-2 * big]
        swings = swings[:top][::-1]
        y = np.arange(len(swings))
        for k, (name, lo, hi) in enumerate(swings):
            ax.barh(k, lo - nom, left=nom, color="tab:orange", height=0.6,
                    label="parameter at its low end" if k == 0 else None)
            ax.barh(k, hi - nom, left=nom, color="tab:blue", height=0.6, alpha=0.8,
                    label="parameter at its high end" if k == 0 else None)
        ax.axvline(nom, color="k", lw=1)
        ax.set_yticks(y, [s[0] for s in swings], fontsize=7)
        ax.set_title(_label(key), fontsize=9)
        from auvmodel.pipeline.control.propagation import unit_of
        ax.set_xlabel(f"[{unit_of(key)}]")
        ax.grid(alpha=0.3, axis="x")
    _finish(fig, axes, len(keys), rows)
    save(fig, path, tight=False)


LABELS = {"steady": "step: steady value", "time_constant": "step: time constant",
          "bandwidth": "bandwidth of the linear plant", "phase_margin": "PID phase margin"}


def _label(key: str) -> str:
    return f"{key.split('.')[0]} {LABELS.get(key.split('.')[-1], key.split('.')[-1])}"


def _finish(fig, axes, used: int, rows: int) -> None:
    for ax in list(axes.flat)[used:]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.07 / rows, 1, 1))


__all__ = ["plot_responses", "plot_bode", "plot_tornado"]
