"""Old option names and spellings that still work, each with a one-line note.

The command-line vocabulary is one across commands (``--source`` names a damping source,
``--model`` a fit model; ``--frequency-limit`` and ``--torque-limit``; ``--rho`` the water's
or the spec's density, ``--input-rho`` an input's; axes as three letters such as ``FRD``).
Scripts written for the earlier names keep running: :func:`renamed` gives a command class
that rewrites an old option name to the new one before parsing (the old name is not listed
in ``--help``), and :class:`AxesChoice` reads the old axis words.
"""
from __future__ import annotations

import click


def _note(old: str, new: str) -> None:
    click.echo(f"note: {old} is now {new} (the old name still works, for now)", err=True)


def renamed(renames: dict[str, str], base: type[click.Command] = click.Command):
    """A command class that accepts each old option name of ``renames`` as its new one."""

    class Renamed(base):
        old_names = dict(renames)

        def parse_args(self, ctx, args):
            out, noted = [], set()
            for k, arg in enumerate(args):
                if arg == "--":                      # the rest are arguments, not options
                    out += args[k:]
                    break
                name, eq, value = arg.partition("=")
                if name in self.old_names:
                    new = self.old_names[name]
                    if name not in noted:
                        _note(name, new)
                        noted.add(name)
                    arg = new + eq + value
                out.append(arg)
            return super().parse_args(ctx, out)

    return Renamed


class AxesChoice(click.ParamType):
    """Axes as three letters (the directions of x, y, z: F/B, R/L, D/U) from a fixed set,
    mapped to the internal name the reader uses; the earlier words are read with a note."""
    name = "axes"

    def __init__(self, letters: dict[str, str], words: dict[str, str]):
        self.letters = letters               # e.g. {"FLU": "x-forward", ...}
        self.words = words                   # e.g. {"x-forward": "FLU", ...}

    def get_metavar(self, param, *args, **kwargs) -> str:
        return "[" + "|".join(self.letters) + "]"

    def convert(self, value, param, ctx):
        if value is None:
            return value
        text = str(value)
        if text.upper() in self.letters:
            return self.letters[text.upper()]
        if text in self.words:
            _note(f"{param.opts[0] if param else '--axes'} {text}",
                  f"{param.opts[0] if param else '--axes'} {self.words[text]}")
            return self.letters[self.words[text]]
        self.fail(f"{text!r}: give the body directions of x, y, z as three letters, one of "
                  f"{', '.join(self.letters)} (FLU: x forward, z up, as WAMIT; BRU: x aft, "
                  f"z up; FRD: Fossen's x forward, y starboard, z down)", param, ctx)


# the matrix and mesh axes added-mass reads, by letters and by their earlier words
MATRIX_AXES = AxesChoice({"FLU": "x-forward", "BRU": "x-aft", "FRD": "fossen"},
                         {"x-forward": "FLU", "x-aft": "BRU", "fossen": "FRD"})
