"""The README's synopsis matches ``--help``: every option a synopsis line shows is an
option of that command, and every required option of a command shown is in its synopsis.

Synopsis blocks are the README's ``text`` code blocks; a synopsis starts at a line
``auvmodel COMMAND [SUBCOMMAND] ...`` and goes on over the indented lines below it."""
from __future__ import annotations

import re
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from auvmodel.cli.main import cli

README = Path(__file__).resolve().parent.parent / "README.md"
OPTION = re.compile(r"(?<![\w'-])(--[a-z][a-z0-9-]*|-[a-zA-Z])(?![\w-])")


def synopses() -> list[tuple[int, list[str], str]]:
    """(line, command path, text) of every synopsis in the README's text blocks."""
    out, in_text, current = [], False, None
    for number, line in enumerate(README.read_text(encoding="utf-8").splitlines(), start=1):
        if line.startswith("```"):
            in_text = line.strip() == "```text" and not in_text
            current = None
            continue
        if not in_text:
            continue
        if line.startswith("auvmodel "):
            words = line.split("#")[0].split()[1:]
            path = [words[0]]
            group = cli.get_command(click.Context(cli), words[0])
            if isinstance(group, click.Group) and len(words) > 1:
                path.append(words[1])
            current = [number, path, line.split("#")[0]]
            out.append(current)
        elif current is not None and line.startswith(" "):
            current[2] += " " + line.split("#")[0]
    return [tuple(x) for x in out]


SYNOPSES = synopses()


def help_options(path: list[str]) -> set[str]:
    res = CliRunner().invoke(cli, [*path, "--help"])
    assert res.exit_code == 0, res.output
    options = res.output.split("Options:", 1)[1]
    found = set()
    for line in options.splitlines():
        m = re.match(r"^  (-\w)?(?:, )?(--[\w-]+)?", line)
        if m:
            found |= {g for g in m.groups() if g}
    return found


def required_options(path: list[str]) -> list[tuple[str, ...]]:
    """The spellings (e.g. ``-o``, ``--output``) of each required option."""
    cmd = cli
    ctx = click.Context(cli)
    for name in path:
        cmd = cmd.get_command(ctx, name)
    return [tuple(p.opts) for p in cmd.params if isinstance(p, click.Option) and p.required]


def test_the_readme_has_a_synopsis_of_every_command():
    shown = {" ".join(path) for _, path, _ in SYNOPSES}
    for name in cli.list_commands(click.Context(cli)):
        cmd = cli.get_command(click.Context(cli), name)
        subs = (cmd.list_commands(click.Context(cmd)) if isinstance(cmd, click.Group)
                else [None])
        for sub in subs:
            full = name if sub is None else f"{name} {sub}"
            assert full in shown, f"no synopsis of `auvmodel {full}` in README.md"


@pytest.mark.parametrize("line,path,text", SYNOPSES,
                         ids=[f"README.md:{line}" for line, _, _ in SYNOPSES])
def test_every_option_in_the_synopsis_is_in_help(line, path, text):
    have = help_options(path)
    shown = set(OPTION.findall(text.split(None, len(path) + 1)[-1]))
    missing = sorted(shown - have)
    assert not missing, (f"README.md:{line}: `auvmodel {' '.join(path)}` shows {missing}, "
                         f"which its --help does not have")


@pytest.mark.parametrize("line,path,text", SYNOPSES,
                         ids=[f"README.md:{line}" for line, _, _ in SYNOPSES])
def test_required_options_are_in_the_synopsis(line, path, text):
    if "--schema" in text:                      # `build --schema`: the other form of build
        return
    shown = set(OPTION.findall(text))
    absent = [max(opts, key=len) for opts in required_options(path) if not shown & set(opts)]
    assert not absent, (f"README.md:{line}: `auvmodel {' '.join(path)}` requires {absent}, "
                        "not in its synopsis")
