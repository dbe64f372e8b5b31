"""Every example of README.md runs as written and exits 0.

The README's runnable examples are its ``sh`` code blocks (synopsis blocks, with brackets
and placeholders, are ``text``) and its ``python`` block.  Each block's lines run in order,
through ``bash`` as a user would type them, in one scratch folder holding a copy of
``fixtures/`` (outputs land there, never in the repository), with this environment's
``bin/`` first on PATH — what activating it does (the README's "auvmodel on your PATH").
``make ...`` lines are the set-up, not examples: ``make demo``'s build (the command the
README names) runs before the python block.  Lines with ``--mesh`` need the ``bem`` extra:
they run where capytaine is installed (``.venv-bem``) and are skipped, saying so, where it is
not.
"""
from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
pytestmark = pytest.mark.slow
HAS_BEM = importlib.util.find_spec("capytaine") is not None
TIMEOUT = 600


def blocks(text: str) -> list[tuple[str, int, str]]:
    """(language, first line number, body) of every fenced code block."""
    out, lines = [], text.splitlines()
    k = 0
    while k < len(lines):
        m = re.match(r"^```(\w*)\s*$", lines[k])
        if m:
            end = next(j for j in range(k + 1, len(lines)) if lines[j].startswith("```"))
            out.append((m.group(1), k + 2, "\n".join(lines[k + 1:end])))
            k = end
        k += 1
    return out


def commands(body: str) -> list[str]:
    """The command lines of a shell block: continuation lines joined, comments dropped."""
    out, pending = [], ""
    for line in body.splitlines():
        line = pending + line
        if line.rstrip().endswith("\\"):
            pending = line.rstrip()[:-1] + " "
            continue
        pending = ""
        if line.strip() and not line.lstrip().startswith("#"):
            out.append(line.strip())
    return out


TEXT = README.read_text(encoding="utf-8")
EXAMPLES = [(lang, line, body) for lang, line, body in blocks(TEXT) if lang in ("sh", "python")]
DEMO = re.search(r"`make demo` runs `(auvmodel build [^`]+)`", TEXT)


def test_the_readme_has_examples_and_names_the_demo_build():
    shell = [c for lang, _, body in EXAMPLES if lang == "sh" for c in commands(body)]
    assert sum(c.startswith("auvmodel ") for c in shell) >= 10
    assert any("--mesh" in c for c in shell)
    assert DEMO is not None, "the README says what `make demo` runs"


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    shutil.copytree(ROOT / "fixtures", d / "fixtures")
    return d


def _env() -> dict:
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.setdefault("MPLBACKEND", "Agg")
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def _run(cmd: str, cwd: Path, line: int):
    res = subprocess.run(["bash", "-c", cmd], cwd=cwd, env=_env(), capture_output=True,
                         text=True, timeout=TIMEOUT)
    assert res.returncode == 0, (f"README.md:{line}: `{cmd}` exited {res.returncode}\n"
                                 f"{res.stderr[-3000:]}")
    return res


# a block with a --mesh example is also marked bem, so that the .venv-bem run of `make test`
# (which selects "bem or not slow") runs it where capytaine is installed
@pytest.mark.parametrize("lang,line,body", [
    pytest.param(lang, line, body, id=f"README.md:{line}",
                 marks=[pytest.mark.bem] if "--mesh" in body else [])
    for lang, line, body in EXAMPLES])
def test_readme_example_runs_as_written(lang, line, body, workdir):
    if lang == "python":
        if not (workdir / "demo-out").exists():
            _run(DEMO.group(1), workdir, line)          # what `make demo` leaves behind
        script = workdir / f"readme_{line}.py"
        script.write_text(body + "\n")
        _run(f"python {script.name}", workdir, line)
        return
    skipped = []
    for cmd in commands(body):
        if cmd.startswith("make "):
            continue
        if "--mesh" in cmd and not HAS_BEM:
            skipped.append(cmd)
            continue
        _run(cmd, workdir, line)
    if skipped:
        pytest.skip(f"{len(skipped)} --mesh example(s) need the bem extra (capytaine), "
                    "installed in .venv-bem: " + "; ".join(skipped))
