"""What every command shares: the error boundary, warnings on stderr, the output rule."""
from __future__ import annotations

import contextlib
import shlex
import sys
import warnings

import click


def command_line() -> str:
    return "auvmodel " + " ".join(shlex.quote(a) for a in sys.argv[1:])


# The one table of exit codes: every command exits with one of these.
EXIT_OK, EXIT_BAD_INPUT, EXIT_USAGE, EXIT_GATE_FAILED, EXIT_DRIFT = 0, 1, 2, 3, 4
EXIT_CODES = {
    EXIT_OK: "success",
    EXIT_BAD_INPUT: "bad input: the message names path:line and what to do",
    EXIT_USAGE: "usage error (click's own)",
    EXIT_GATE_FAILED: "a quality gate failed (build, batch, cfd validate)",
    EXIT_DRIFT: "diff found drift",
}


def _show_warning(message, category, filename, lineno, file=None, line=None):
    click.echo(f"warning: {message}", err=True)


@contextlib.contextmanager
def error_boundary():
    """Bad input → ``error: path:line: ...`` on stderr and exit 1; bugs stay tracebacks.

    The command group enters this once around every command (``main.LazyGroup.invoke``),
    so a new command cannot forget it.  Warnings go to stderr as ``warning: ...``, once each.
    """
    from auvmodel.parsers.errors import AuvModelError
    old = warnings.showwarning
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            warnings.showwarning = _show_warning
            yield
    except AuvModelError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    finally:
        warnings.showwarning = old


def write_output(text: str, out: str | None) -> None:
    """The one output rule: ``-o FILE`` writes it atomically, without ``-o`` to stdout."""
    if out is None:
        click.echo(text, nl=False)
        return
    from auvmodel.pipeline.core.atomic import write_atomic
    write_atomic(out, text)
    click.echo(f"wrote {out}", err=True)


def parse_pairs(values: tuple[str, ...], option: str, what: str,
                keys: tuple[str, ...] | None = None) -> dict[str, float]:
    """``NAME=NUMBER`` options (repeatable) → a mapping; bad ones are usage errors."""
    out = {}
    for v in values:
        name, sep, number = v.rpartition("=")
        try:
            out[name] = float(number)
        except ValueError:
            sep = ""
        if not sep or not name or (keys is not None and name not in keys):
            raise click.BadParameter(f"{v!r}: expected {what}", param_hint=option)
    return out


def parse_weights(values: tuple[str, ...]) -> dict[str, float]:
    return parse_pairs(values, "--weights", "NAME=WEIGHT")


def parse_added_mass(values: tuple[str, ...]) -> dict[str, float]:
    return parse_pairs(values, "--added-mass", "DOF=VALUE", DOFS)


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


# parsers.records.DOFS, spelled out: importing it pulls numpy into every `--help` start-up
DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
DOF_CHOICE = click.Choice(list(DOFS))

