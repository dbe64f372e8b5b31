"""Options shared by ``experiment trajectory`` and ``validate`` for free-running logs:
segments, the motion channels' time offset, and how logged thruster commands reach the
spec's thrusters."""
from __future__ import annotations

import click


def _offset(value: str, allow_auto: bool):
    if allow_auto and value == "auto":
        return "auto"
    try:
        return float(value)
    except ValueError:
        raise click.BadParameter(("'auto' or " if allow_auto else "")
                                 + "a time in seconds, e.g. 0.005") from None


def command_options(mapping: tuple[str, ...], pwm: tuple[float, float] | None):
    """The ``CommandOptions`` of ``--command-map KEY=THRUSTER`` and ``--pwm N H``."""
    from auvmodel.pipeline.experiments.commands import CommandOptions

    pairs = {}
    for item in mapping:
        key, sep, name = item.partition("=")
        if not sep or not key.strip() or not name.strip():
            raise click.BadParameter(f"{item!r}: write KEY=THRUSTER, e.g. servo1=thr1",
                                     param_hint="--command-map")
        pairs[key.strip().removeprefix("cmd:")] = name.strip()
    neutral, half = pwm if pwm else (1500.0, 400.0)
    if half <= 0:
        raise click.BadParameter("the half range must be > 0 us", param_hint="--pwm")
    return CommandOptions(pairs, float(neutral), float(half))


def log_options(allow_auto_offset: bool):
    """Decorator adding --segments, --time-offset, --command-map and --pwm."""
    default = "auto" if allow_auto_offset else "0"

    def deco(f):
        f = click.option("--pwm", nargs=2, type=float, metavar="NEUTRAL HALF",
                         help="PWM rule for commands logged in us: (p - NEUTRAL)/HALF is the "
                              "normalised command [default 1500 400].")(f)
        f = click.option("--command-map", "command_map", multiple=True, metavar="KEY=THRUSTER",
                         help="Logged command cmd:KEY drives THRUSTER of the spec "
                              "(repeatable; default: KEY is the thruster's name).")(f)
        f = click.option("--time-offset", "time_offset", default=default, show_default=True,
                         callback=lambda c, p, v: _offset(v, allow_auto_offset),
                         help="Lag of the motion channels behind tau [s]"
                              + ("; auto: estimated per sensor clock." if allow_auto_offset
                                 else "."))(f)
        f = click.option("--segments", type=click.Choice(["auto"]),
                         help="auto: use only the steady thrust steps (stretches where "
                              "tau changes at most once a second per DOF).")(f)
        return f
    return deco
