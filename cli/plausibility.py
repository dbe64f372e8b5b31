"""``--allow-density`` and ``--allow-negative``: one meaning in every command.

:func:`plausibility_options` adds the flags to a command, checks its density options
(every option with ``rho`` in its name) against the water range, and runs the command
inside :func:`auvmodel.parsers.plausibility.allowing`, so that every density read from a
file and every fitted sign below it follows the same rule (parsers/plausibility.py).
"""
from __future__ import annotations

import functools

import click

from auvmodel.parsers.plausibility import WATER_RHO, allowing, check_density

def is_density(name: str) -> bool:
    """A density option by its name: ``--rho``, ``--spec-rho``, ``--input-rho``,
    ``--rho-full`` ... (every density option has ``rho`` as a word of its name)."""
    return "rho" in name.split("_")
DENSITY_HELP = (f"Accept a density outside water ({WATER_RHO[0]:g}-{WATER_RHO[1]:g} kg/m^3), "
                "for another fluid; otherwise it is refused.")
NEGATIVE_HELP = ("Keep a fitted added mass or damping that comes out negative (refused "
                 "otherwise).")


def _option_name(param: str) -> str:
    """The option as the user typed it (``--input-rho``), from the running command."""
    ctx = click.get_current_context(silent=True)
    for p in (ctx.command.params if ctx else ()):
        if p.name == param and getattr(p, "opts", None):
            return max(p.opts, key=len)
    return "--" + param.replace("_", "-")


def plausibility_options(negative: bool = False):
    """Decorator (below ``@click.command``): ``--allow-density`` always, ``--allow-negative``
    when the command fits added mass or damping."""
    def decorate(f):
        @functools.wraps(f)
        def run(*args, allow_density: bool = False, allow_negative: bool = False, **kwargs):
            with allowing(density=allow_density, negative=allow_negative):
                for name, value in kwargs.items():
                    if is_density(name) and isinstance(value, (int, float)):
                        check_density(value, _option_name(name))
                return f(*args, **kwargs)
        run = click.option("--allow-density", is_flag=True, help=DENSITY_HELP)(run)
        if negative:
            run = click.option("--allow-negative", is_flag=True, help=NEGATIVE_HELP)(run)
        return run
    return decorate
