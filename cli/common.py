"""What every command shares: the error boundary, warnings on stderr, the output rule."""
from __future__ import annotations

import functools
import shlex
import sys
import warnings

import click


def command_line() -> str:
    return "auvmodel " + " ".join(shlex.quote(a) for a in sys.argv[1:])


def _show_warning(message, category, filename, lineno, file=None, line=None):
    click.echo(f"warning: {message}", err=True)


def guarded(func):
    """Bad input → ``error: path:line: ...`` on stderr and exit 1; bugs stay tracebacks."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        from auvmodel.parsers.errors import AuvModelError
        old = warnings.showwarning
        warnings.showwarning = _show_warning
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("always")
                warnings.showwarning = _show_warning
                return func(*args, **kwargs)
        except AuvModelError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(1)
        finally:
            warnings.showwarning = old
    return wrapper


def write_spec_output(text: str, out: str | None) -> None:
    """The one output rule: ``-o SPEC`` writes it atomically, without ``-o`` to stdout."""
    if out is None:
        click.echo(text, nl=False)
        return
    from auvmodel.pipeline.atomic import write_atomic
    write_atomic(out, text)
    click.echo(f"wrote {out}", err=True)


def parse_units(values: tuple[str, ...]):
    """``--units COL=UNIT`` (repeatable) and ``--units si`` → the reader's units option."""
    if not values:
        return None
    out: dict[str, str] = {}
    for v in values:
        if v.lower() == "si":
            out["*"] = "si"
            continue
        col, sep, unit = v.rpartition("=")
        if not sep or not col or not unit:
            raise click.BadParameter(f"{v!r}: expected COL=UNIT or si", param_hint="--units")
        out[col] = unit
    return out


def parse_weights(values: tuple[str, ...]) -> dict[str, float]:
    out = {}
    for v in values:
        name, sep, w = v.rpartition("=")
        try:
            out[name] = float(w)
        except ValueError:
            sep = ""
        if not sep or not name:
            raise click.BadParameter(f"{v!r}: expected NAME=WEIGHT", param_hint="--weights")
    return out


DOF_CHOICE = click.Choice(["surge", "sway", "heave", "roll", "pitch", "yaw"])


def parse_added_mass(values: tuple[str, ...]) -> dict[str, float]:
    out = {}
    for v in values:
        dof, sep, value = v.partition("=")
        try:
            out[dof] = float(value)
        except ValueError:
            sep = ""
        if not sep or dof not in ("surge", "sway", "heave", "roll", "pitch", "yaw"):
            raise click.BadParameter(f"{v!r}: expected DOF=VALUE", param_hint="--added-mass")
    return out


def write_text_output(text: str, out: str | None) -> None:
    """A non-spec output: ``-o FILE`` atomically, else stdout."""
    if out is None:
        click.echo(text, nl=False)
        return
    from auvmodel.pipeline.atomic import write_atomic
    write_atomic(out, text)
    click.echo(f"wrote {out}", err=True)
