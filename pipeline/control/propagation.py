"""What sampled vehicles do: step responses of the nonlinear model, Bode responses and
bandwidths of the linearised plants, PID loop margins — for many parameter rows at once.

One call of :func:`evaluate` takes N rows of parameter values and integrates the N vehicles
together (:func:`auvmodel.pipeline.vehicle.ensemble.rk4`, one fixed-step RK4 over the array
of vehicles, not a loop of ``solve_ivp``), once per thrust step; the linear plants come from
one batched linearisation.  Rows are processed in chunks to bound memory, locally or on a
dask.distributed cluster (:func:`run_rows`).

Step-response measures (of the stepped DOF's velocity ν_k, from rest):

* steady value — the last sample (the run must be long enough; ``settled`` says whether the
  last tenth of the run stayed within 0.5 % of it);
* time constant — the first time ν_k reaches 63.2 % of the steady value (exact for a
  first-order plant, ``T = m/d``);
* overshoot — (max ν_k − steady)/steady, percent, 0 for a monotone response;
* settling time — the last time ν_k is outside ±2 % of the steady value.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.vehicle.ensemble import linearise, rk4
from auvmodel.pipeline.vehicle.plant import Vehicle
from auvmodel.pipeline.vehicle.uncertain import ParameterSet, linear_damping, sample_ensemble
from auvmodel.pipeline.control.frequency import DEFAULT_GRID, Pid, bandwidth, loop_margins, responses

STEP_MEASURES = ("steady", "time_constant", "overshoot_percent", "settling_time")
UNITS = {"steady": ("m/s", "rad/s"), "time_constant": ("s", "s"),
         "overshoot_percent": ("%", "%"), "settling_time": ("s", "s"),
         "bandwidth": ("rad/s", "rad/s"), "gain_margin_db": ("dB", "dB"),
         "phase_margin": ("deg", "deg"), "stable": ("-", "-")}


@dataclass(frozen=True)
class Manoeuvre:
    """The runs every sample makes: thrust steps [N | N m] per DOF (one run each, from rest),
    their duration and RK4 step [s], the operating point of the linear plants, PID loops."""
    steps: dict = field(default_factory=dict)          # dof → thrust of its step
    duration: float = 10.0
    dt: float = 0.01
    nu0: tuple = (0.0,) * 6
    pid: dict = field(default_factory=dict)            # dof → Pid
    compensate: bool = True
    frequencies: np.ndarray = field(default_factory=lambda: DEFAULT_GRID)
    bode_dofs: tuple = ()
    series: bool = False                               # keep the time series and Bode data


def default_steps(spec: dict, vehicle: Vehicle, compensate: bool = True) -> dict:
    """A thrust step per DOF with damping, sized to reach half of the speed range the fits
    cover (so the response stays where the model was measured): τ = D_L v* + D_Q v*²,
    v* = ½ v_max; a compensated DOF gets D_LA v* (its linear plant's nominal)."""
    out = {}
    for k, dof in enumerate(DOFS):
        entry = (spec.get("damping") or {}).get(dof)
        if not entry or not entry.get("nominal"):
            continue
        rng = (entry.get("margin") or {}).get("speed_range") or [0.0, 1.0]
        v = 0.5 * rng[1]
        if dof in vehicle.compensators and compensate:
            out[dof] = float(vehicle.compensators[dof]["d_la"] * v)
        else:
            out[dof] = float(vehicle.linear[k] * v + vehicle.quadratic[k] * v * v)
    return {d: t for d, t in out.items() if t > 0}


def step_measures(t: np.ndarray, y: np.ndarray) -> dict[str, np.ndarray]:
    """The measures of the module docstring for responses y (N, T) on times t (T,)."""
    final = y[:, -1]
    s = np.where(final < 0, -1.0, 1.0)
    yy = y * s[:, None]
    fin = np.abs(final)
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = yy >= 0.632 * fin[:, None]
        k = np.argmax(reach, axis=1)
        k = np.maximum(k, 1)
        y0, y1 = yy[np.arange(len(k)), k - 1], yy[np.arange(len(k)), k]
        frac = (0.632 * fin - y0) / (y1 - y0)
        tau = t[k - 1] + np.clip(frac, 0, 1) * (t[k] - t[k - 1])
        over = np.maximum(0.0, (yy.max(axis=1) - fin) / fin * 100.0)
        outside = np.abs(yy - fin[:, None]) > 0.02 * fin[:, None]
        last = yy.shape[1] - 1 - np.argmax(outside[:, ::-1], axis=1)
        settle = np.where(outside.any(axis=1), t[np.minimum(last + 1, len(t) - 1)], 0.0)
        tail = yy[:, int(0.9 * yy.shape[1]):]
        settled = np.abs(tail - fin[:, None]).max(axis=1) <= 0.005 * fin
    return {"steady": final, "time_constant": tau, "overshoot_percent": over,
            "settling_time": settle, "settled": settled}


def evaluate(vehicle: Vehicle, pset: ParameterSet, values: np.ndarray,
             man: Manoeuvre) -> dict:
    """Every output for the rows ``values`` (N, D): ``{name: (N,) array}``, and with
    ``man.series`` the time series ``"<dof>.response"`` (N, T) and Bode data
    ``"<dof>.bode"`` (N, F) complex."""
    ens = sample_ensemble(vehicle, pset, values)
    out: dict = {}
    finite = np.ones(ens.n, bool)
    pitched_over = np.zeros(ens.n, bool)
    for dof, thrust in man.steps.items():
        k = DOFS.index(dof)
        tau = np.zeros(6)
        tau[k] = thrust
        rec = rk4(ens, tau, man.duration, man.dt, record=(6 + k,), compensate=man.compensate)
        finite &= rec.finite
        pitched_over |= rec.pitched_over
        y = rec.x[0]
        for name, arr in step_measures(rec.t, y).items():
            out[f"{dof}.{name}"] = arr
        if man.series:
            out[f"{dof}.response"] = y
            out["t"] = rec.t
    need_linear = man.pid or man.bode_dofs
    if need_linear:
        d = linear_damping(vehicle, pset, values, man.nu0, ens)
        a, b = linearise(ens, man.nu0, np.zeros(6), d)
        w = man.frequencies
        pairs = ([(6 + DOFS.index(d), DOFS.index(d)) for d in man.bode_dofs]
                 + [(DOFS.index(d), DOFS.index(d)) for d in man.pid])
        hs = responses(a, b, pairs, w)
        for dof in man.bode_dofs:
            k = DOFS.index(dof)
            h = hs[(6 + k, k)]
            out[f"{dof}.bandwidth"] = bandwidth(h, w)
            if man.series:
                out[f"{dof}.bode"] = h
                out["w"] = w
        for dof, pid in man.pid.items():
            k = DOFS.index(dof)
            m = loop_margins(a, b, k, pid, w, hs[(k, k)])
            with np.errstate(divide="ignore"):
                out[f"{dof}.pid.gain_margin_db"] = 20 * np.log10(m.gm)
            out[f"{dof}.pid.phase_margin"] = m.pm
            out[f"{dof}.pid.stable"] = m.stable.astype(float)
    out["finite"] = finite.astype(float)
    out["pitched_over"] = pitched_over.astype(float)
    return out


def _evaluate_chunk(args) -> dict:
    """One chunk of rows (a module-level function, so dask and process pools can ship it)."""
    vehicle, pset, values, man = args
    return evaluate(vehicle, pset, values, man)


def run_rows(vehicle: Vehicle, pset: ParameterSet, values: np.ndarray, man: Manoeuvre,
             chunk: int = 2000, scheduler=None, tracker=None) -> dict:
    """:func:`evaluate` over all rows in chunks of ``chunk``; with ``scheduler`` (an address
    or a dask.distributed Client) the chunks run on that cluster (extra ``dist``).
    ``tracker`` (a :class:`auvmodel.pipeline.core.progress.Task`) advances by the rows of
    each chunk as it ends."""
    values = np.atleast_2d(values)
    parts = [(vehicle, pset, values[s:s + chunk], man) for s in range(0, len(values), chunk)]

    def counted(part):
        out = _evaluate_chunk(part)
        if tracker is not None:
            tracker.advance(len(part[2]))
        return out
    if scheduler is None:
        results = [counted(p) for p in parts]
    else:
        try:
            from dask.distributed import Client
        except ImportError:
            raise AuvModelError("running on a cluster needs dask.distributed",
                                hint="install the dist extra: pip install 'auvmodel[dist]'"
                                ) from None
        own = not isinstance(scheduler, Client)
        from auvmodel.pipeline.core.cluster import connect
        client = connect(Client, scheduler) if own else scheduler
        try:
            results = client.gather(client.map(_evaluate_chunk, parts, pure=False))
            if tracker is not None:
                tracker.advance(len(values))
        finally:
            if own:
                client.close()
    out = {}
    for key in results[0]:
        if key in ("t", "w"):
            out[key] = results[0][key]
        else:
            out[key] = np.concatenate([r[key] for r in results])
    return out


def summary(x: np.ndarray, nominal: float | None = None,
            percentiles=(5, 50, 95)) -> dict:
    """Mean, standard deviation, percentiles, min and max of the finite values, and the
    nominal when given."""
    x = np.asarray(x, float)
    ok = x[np.isfinite(x)]
    out = {"nominal": None if nominal is None else float(nominal)}
    if ok.size == 0:
        return {**out, "n": 0}
    out.update({"mean": float(ok.mean()), "std": float(ok.std(ddof=1)) if ok.size > 1 else 0.0})
    for p, v in zip(percentiles, np.percentile(ok, percentiles)):
        out[f"p{p:g}"] = float(v)
    out.update({"min": float(ok.min()), "max": float(ok.max()), "n": int(ok.size)})
    return out


def unit_of(name: str) -> str:
    dof, measure = name.split(".")[0], name.split(".")[-1]
    rot = DOFS.index(dof) >= 3 if dof in DOFS else False
    return UNITS.get(measure, ("-", "-"))[rot]


def parse_pid(text: str) -> Pid:
    """``KP,KI,KD[,TF]`` → :class:`Pid`."""
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        vals = []
    if not 1 <= len(vals) <= 4:
        raise AuvModelError(f"PID gains {text!r} are not KP,KI,KD[,TF]",
                            hint="e.g. --pid yaw=2,0.5,1 (TF, the derivative filter, 0.01 s)")
    return Pid(*vals)
