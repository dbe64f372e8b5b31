"""What every command shares: the error boundary, warnings on stderr, the output rule."""
from __future__ import annotations

import contextlib
import functools
import math
import shlex
import sys
import warnings

import click


def command_line() -> str:
    return "auvmodel " + " ".join(shlex.quote(a) for a in sys.argv[1:])


# The one table of exit codes: every command exits with one of these.
EXIT_OK, EXIT_BAD_INPUT, EXIT_USAGE, EXIT_GATE_FAILED, EXIT_DRIFT = 0, 1, 2, 3, 4
EXIT_INTERRUPTED = 130                  # Ctrl-C, as shells report SIGINT (128 + 2)
EXIT_CODES = {
    EXIT_OK: "success",
    EXIT_BAD_INPUT: "bad input: the message names path:line and what to do",
    EXIT_USAGE: "usage error (click's own)",
    EXIT_GATE_FAILED: "a quality gate failed (build, batch, cfd validate)",
    EXIT_DRIFT: "diff found drift",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C); nothing was written",
}


def _show_warning(message, category, filename, lineno, file=None, line=None):
    click.echo(f"warning: {message}", err=True)


@contextlib.contextmanager
def error_boundary(command: str | None = None):
    """Bad input → ``error: path:line: ...`` on stderr and exit 1; bugs stay tracebacks.

    The command group enters this once around every command (``main.LazyGroup.invoke``),
    so a new command cannot forget it.  Warnings go to stderr as ``warning: ...``, once each.
    Every file the command writes goes through one ``OutputSet``: staged beside its target,
    renamed only when the command finished, removed when it fails (an error, running out
    of memory, Ctrl-C), so a failing command leaves nothing behind.
    """
    from auvmodel.parsers.errors import AuvModelError
    from auvmodel.pipeline.core.atomic import OutputSet
    old = warnings.showwarning
    outputs = OutputSet()
    try:
        with warnings.catch_warnings(), outputs:
            warnings.simplefilter("always")
            warnings.showwarning = _show_warning
            yield
    except AuvModelError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except MemoryError:
        what = f"`auvmodel {command}`" if command else "this command"
        click.echo(f"error: out of memory while running {what} (nothing was written); try "
                   "a smaller or decimated input, or a machine with more memory", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        # (Ctrl-C after the renames, as the command ends, leaves complete outputs)
        click.echo("interrupted: " + (f"after writing {', '.join(outputs.committed)}"
                                      if outputs.committed else "nothing was written"),
                   err=True)
        sys.exit(EXIT_INTERRUPTED)
    finally:
        warnings.showwarning = old


# --- the output rule ----------------------------------------------------------------------

# Parameters that name files a command writes (everything else of type click.Path is read)
OUTPUT_PARAMS = {"out", "outdir", "plot", "report", "json_path", "junit", "matlab",
                 "write_wamit", "into"}
# Commands whose ``-o`` is "create or update this spec": ``-o`` may name their SPEC argument
# (an update in place, under the spec's lock); every other output equal to an input is refused
IN_PLACE_COMMANDS = {"merge", "compensate", "rigid-body", "thrusters"}


def guard_outputs(command: click.Command) -> click.Command:
    """Check every invocation of ``command`` (and of a group's subcommands) against the
    output rule before it runs: no output over an input, no output over a device, FIFO or
    folder, no two outputs to one path."""
    if isinstance(command, click.Group):
        for sub in command.commands.values():
            guard_outputs(sub)
        return command
    callback = command.callback
    if callback is None or getattr(callback, "_auvmodel_guarded", False):
        return command

    @functools.wraps(callback)
    def guarded(*args, **kwargs):
        check_invocation(click.get_current_context())
        return callback(*args, **kwargs)
    guarded._auvmodel_guarded = True
    command.callback = guarded
    return command


def _label(param: click.Parameter) -> str:
    if isinstance(param, click.Argument):
        return param.human_readable_name
    return "/".join(param.opts)


def check_invocation(ctx: click.Context) -> None:
    """Register the invocation's inputs with the open ``OutputSet`` and refuse its declared
    outputs that would replace an input (the in-place update of a spec aside)."""
    from auvmodel.parsers.errors import AuvModelError
    from auvmodel.pipeline.core.atomic import current_output_set, same_file
    outputs = current_output_set()
    if outputs is None:
        return
    declared: list[tuple[str, str, bool]] = []          # (label, path, is a file)
    for param in ctx.command.params:
        value = ctx.params.get(param.name)
        if value is None or not isinstance(param.type, click.Path):
            continue                  # (a PREFIX's files are checked as they are staged)
        values = value if isinstance(value, (tuple, list)) else (value,)
        for v in (str(x) for x in values):
            if param.name in OUTPUT_PARAMS:
                is_file = not (isinstance(param.type, click.Path) and not param.type.file_okay)
                declared.append((_label(param), v, is_file))
            else:
                outputs.add_input(v, f"the input {_label(param)}")
    name = ctx.info_name
    spec_in, out = ctx.params.get("spec_path"), ctx.params.get("out")
    if name in IN_PLACE_COMMANDS and spec_in and out and out != "-" and same_file(spec_in, out):
        outputs.hold_lock(out)            # read → merge → rename under the spec's lock
        outputs.allow_in_place(out)
    seen: list[tuple[str, str]] = []
    for label, path, is_file in declared:
        if path == "-":
            continue
        for other_label, other in seen:
            if same_file(path, other):
                raise AuvModelError(f"{other_label} and {label} name the same file",
                                    path, hint="give each output its own path")
        seen.append((label, path))
        if is_file:
            outputs.check_target(path, label)


def write_output(text: str, out: str | None) -> None:
    """The one output rule: ``-o FILE`` writes it atomically, without ``-o`` (or with
    ``-o -``) to stdout.  Inside a command the file is renamed into place only when the
    command has finished (``error_boundary``)."""
    if out is None or out == "-":
        click.echo(text, nl=False)
        return
    from auvmodel.pipeline.core.atomic import current_output_set, write_atomic
    write_atomic(out, text)
    outputs = current_output_set()
    if outputs is None:
        click.echo(f"wrote {out}", err=True)
    else:                                    # said once it is true
        outputs.after_commit(lambda: click.echo(f"wrote {out}", err=True))


def parse_pairs(values: tuple[str, ...], option: str, what: str,
                keys: tuple[str, ...] | None = None,
                minimum: float | None = None) -> dict[str, float]:
    """``NAME=NUMBER`` options (repeatable) → a mapping; malformed ones are usage errors,
    a NaN, an infinity or a number below ``minimum`` is bad input (exit 1)."""
    from auvmodel.parsers.errors import AuvModelError
    out = {}
    for v in values:
        name, sep, number = v.rpartition("=")
        try:
            out[name] = float(number)
        except ValueError:
            sep = ""
        if not sep or not name or (keys is not None and name not in keys):
            raise click.BadParameter(f"{v!r}: expected {what}", param_hint=option)
        if not math.isfinite(out[name]) or (minimum is not None and out[name] < minimum):
            bound = "" if minimum is None else f" >= {minimum:g}"
            raise AuvModelError(f"{option} {v!r}: the value must be a finite number{bound}",
                                hint=f"give {what} with a finite number{bound}")
    return out


def parse_weights(values: tuple[str, ...]) -> dict[str, float]:
    return parse_pairs(values, "--weights", "NAME=WEIGHT", minimum=0.0)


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

