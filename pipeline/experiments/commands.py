"""Logged thruster commands → thrust → τ through the spec's thruster block.

A log may carry commands instead of τ: channels ``cmd:<key>`` (key a thruster's name, or
``servo1``..``servo16``, ``rc1``.. of an autopilot), values as logged with their unit in
``TrajectoryLog.units``.  When a log has such channels and no τ channel, τ is computed here
and added as the channels X..N, so resampling and replay treat it like logged τ:

* **which thruster**: ``mapping`` gives key → thruster name; a key that is a thruster's
  name maps to it by default.  Every thruster needs a command; unmapped keys are left out
  (warned);
* **command units** (the rule, stated): ``N`` is the thrust itself; a PWM in ``us`` is the
  signed offset from neutral, p − ``neutral`` [µs], when the thruster's curve is in µs, and
  else normalised, (p − ``neutral``)/``half_range`` (ArduSub and Blue Robotics ESCs: 1500 µs
  neutral, 1100–1900 µs, so ±400), which a curve in ``%`` takes × 100; ``1`` (normalised),
  ``%`` and ``rad/s`` are taken as they are by a curve in the same unit (``1`` also by a
  curve without a unit);
* **thrust**: f_i = the thruster's curve at its command, clamped to its command and thrust
  limits (:meth:`Thruster.thrust_at`); no lag (time constants are not applied: the log's
  command rate is the resolution);
* **τ** = T·f (Fossen 2021 §11.2) at every instant any command changes, each command held
  from its sample on (zero-order hold), from the latest first command sample on.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from auvmodel.parsers.errors import AssumptionWarning, FitError
from auvmodel.parsers.trajectory_log import FORCES, Channel, TrajectoryLog

from auvmodel.pipeline.vehicle.thrusters import Thruster, Thrusters

PREFIX = "cmd:"


@dataclass(frozen=True)
class CommandOptions:
    """How logged commands reach the thrusters (module docstring)."""
    mapping: dict[str, str] = field(default_factory=dict)      # log key → thruster name
    pwm_neutral: float = 1500.0                                  # [µs]
    pwm_half_range: float = 400.0                                # [µs]


def command_keys(log: TrajectoryLog) -> list[str]:
    return [k[len(PREFIX):] for k in log.channels if k.startswith(PREFIX)]


def _to_command(values: np.ndarray, unit: str, t: Thruster, opts: CommandOptions,
                key: str, path: str) -> np.ndarray:
    """Logged values → the thruster curve's signed command (module docstring's rule)."""
    cu = (t.command_unit or "").strip()
    cu = "us" if cu in ("µs", "us") else cu
    if unit == "us":
        if cu == "us":
            return values - opts.pwm_neutral
        norm = (values - opts.pwm_neutral) / opts.pwm_half_range
        if cu in ("", "1"):
            return norm
        if cu == "%":
            return 100.0 * norm
    elif unit == cu or (unit == "1" and cu == ""):
        return values
    raise FitError(f"{path}: command {PREFIX}{key} is in {unit!r} but thruster {t.name!r} "
                   f"takes {cu or 'a unitless command'!r}",
                   hint="log the command in the thruster's unit, or give the thruster's "
                        "command_unit in the spec (PWM 'us' converts to '1', '%' or 'us')")


def tau_from_commands(log: TrajectoryLog, thrusters: Thrusters | None,
                      opts: CommandOptions = CommandOptions()) -> TrajectoryLog:
    """The log with τ channels X..N computed from its ``cmd:`` channels (module docstring);
    a log that has τ, or no commands, is returned as it is.

    Raises
    ------
    FitError : commands but no thruster block, a thruster without a command, a mapping to
        an unknown thruster or from a key the log lacks, or units that do not convert.
    """
    keys = command_keys(log)
    if not keys or any(k in log.channels for k in FORCES):
        return log
    if thrusters is None:
        raise FitError(f"{log.path}: the log has thruster commands ({', '.join(keys[:4])}) "
                       "but no tau, and the spec has no actuators block",
                       hint="add the thrusters to the spec (auvmodel thrusters LAYOUT -o "
                            "SPEC) or log tau")
    by_name = {t.name: t for t in thrusters.thrusters}
    for key, name in opts.mapping.items():
        if name not in by_name:
            raise FitError(f"--command-map {key}={name}: no thruster {name!r}",
                           hint=f"thrusters: {', '.join(by_name)}")
        if key not in keys:
            raise FitError(f"--command-map {key}={name}: the log {log.path} has no "
                           f"{PREFIX}{key}", hint=f"its commands: {', '.join(keys)}")
    to_key = {name: key for key, name in opts.mapping.items()}
    for key in keys:
        if key in by_name and key not in opts.mapping:
            to_key.setdefault(key, key)
    missing = [n for n in by_name if n not in to_key]
    if missing:
        raise FitError(f"{log.path}: no command for thruster(s) {', '.join(missing)}",
                       hint="map the log's commands to them: --command-map KEY=THRUSTER "
                            f"(the log has {', '.join(keys)})")
    unused = [k for k in keys if k not in to_key.values()]
    if unused:
        warnings.warn(f"{log.path}: commands {', '.join(unused)} drive no thruster of the spec"
                      " and are left out", AssumptionWarning, stacklevel=2)
    chans = [log.channels[PREFIX + to_key[t.name]] for t in thrusters.thrusters]
    start = max(c.times[0] for c in chans)
    times = np.unique(np.concatenate([c.times[c.times >= start] for c in chans]))
    thrust = np.empty((times.size, len(chans)))
    for i, (t, c) in enumerate(zip(thrusters.thrusters, chans)):
        key = to_key[t.name]
        held = c.values[np.searchsorted(c.times, times, side="right") - 1]
        unit = log.units.get(PREFIX + key, "1")
        if unit == "N":
            thrust[:, i] = np.clip(held, *t.thrust_limits)
            continue
        cmd = _to_command(held, unit, t, opts, key, log.path)
        # commands repeat: evaluate the (scalar) curve once per distinct value
        values, inverse = np.unique(cmd, return_inverse=True)
        thrust[:, i] = np.array([t.thrust_at(v) for v in values])[inverse]
    tau = thrust @ thrusters.matrix.T
    lines = np.zeros(times.size, np.int64)
    channels = dict(log.channels)
    units = dict(log.units)
    for j, name in enumerate(FORCES):
        channels[name] = Channel(name, times, tau[:, j], lines)
        units[name] = "N" if j < 3 else "N m"
    return TrajectoryLog(log.path, channels, units, log.header_line, log.format)
