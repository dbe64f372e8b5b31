"""Property-based fuzzing: every registered format's reader, and a few commands, on damaged
copies of a good input.  Each run must succeed or raise an ``AuvModelError`` that names the
file; never another exception; the input is never changed.

A bounded number of examples per format runs here (``make test``); ``make fuzz``
(``tools/fuzz.py``) runs thousands through the real CLI.
"""
from __future__ import annotations

import hashlib
import itertools
import re
import shutil
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from auvmodel.parsers import registry
from auvmodel.parsers.errors import AuvModelError

from conftest import CISCREA, FIXTURES
from format_samples import BINARY, READ_OPTIONS, SAMPLES, binary_sample

FUZZ = settings(max_examples=25, deadline=5000, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow,
                                       HealthCheck.function_scoped_fixture])
TOKENS = [b"nan", b"inf", b"-inf", b"1e308", b"1e20", b"-0", b"", b"abc", b"1,5", b"[1, 2]",
          b"{a: 1}", b"null", b"\xe9", b"\x00", b"\xef\xbb\xbf", b"99999999999999999999"]
NUMBER = re.compile(rb"[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")


@st.composite
def damaged(draw, seed: bytes, binary: bool = False) -> bytes:
    """``seed`` after one to three damages: a byte flip, a cut, a line deleted or doubled,
    a number replaced by a bad token, a byte-order mark, CRLF or UTF-16."""
    data = seed
    ops = ["flip", "cut"] if binary else ["flip", "cut", "delete", "double", "token", "bom",
                                          "crlf", "utf16"]
    for op in draw(st.lists(st.sampled_from(ops), min_size=1, max_size=3)):
        if op == "flip" and data:
            i = draw(st.integers(0, len(data) - 1))
            data = data[:i] + bytes([draw(st.integers(0, 255))]) + data[i + 1:]
        elif op == "cut":
            data = data[:draw(st.integers(0, len(data)))]
        elif op in ("delete", "double"):
            lines = data.splitlines(keepends=True) or [b""]
            i = draw(st.integers(0, len(lines) - 1))
            lines[i:i + 1] = [] if op == "delete" else [lines[i], lines[i]]
            data = b"".join(lines)
        elif op == "token":
            hits = list(NUMBER.finditer(data))
            if hits:
                m = hits[draw(st.integers(0, len(hits) - 1))]
                data = data[:m.start()] + draw(st.sampled_from(TOKENS)) + data[m.end():]
        elif op == "bom":
            data = b"\xef\xbb\xbf" + data
        elif op == "crlf":
            data = data.replace(b"\n", b"\r\n")
        elif op == "utf16":
            data = data.decode("utf-8", "replace").encode("utf-16")
    return data


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A scratch folder with the sweep file's run files beside it."""
    folder = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(CISCREA / "starccm" / "surge", folder / "surge")
    return folder


_counter = itertools.count()


def seed_of(fmt: str) -> tuple[bytes, str]:
    if fmt == "sweep-file":
        return (CISCREA / "starccm" / "surge.yaml").read_bytes(), ".yaml"
    if fmt not in SAMPLES:      # a format without a sample yet: damage another's text
        fmt_suffixes = registry.get_format(fmt).suffixes
        return SAMPLES["plain-table"][0].encode(), (fmt_suffixes or (".txt",))[0] or ".txt"
    text, suffix = SAMPLES[fmt]
    return (binary_sample(fmt) if fmt in BINARY else text.encode()), suffix


def check_read(folder, fmt: str, data: bytes) -> None:
    path = folder / f"in{next(_counter)}{seed_of(fmt)[1]}"
    path.write_bytes(data)
    digest = hashlib.sha256(data).hexdigest()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            registry.read(path, format=fmt, **READ_OPTIONS.get(fmt, {}))
    except AuvModelError as exc:
        assert exc.path is not None and str(path) in str(exc), f"{fmt}: {exc!r}"
    finally:
        assert hashlib.sha256(path.read_bytes()).hexdigest() == digest, "input changed"
        path.unlink()


FORMATS = sorted(registry.formats())
# the formats without a text sample (binary logs) open third-party readers: seconds each
PARAMS = [pytest.param(f, marks=() if f in SAMPLES or f == "sweep-file" else pytest.mark.slow)
          for f in FORMATS]


@pytest.mark.parametrize("fmt", PARAMS)
def test_every_reader_refuses_damage_cleanly(workdir, fmt):
    seed, _ = seed_of(fmt)
    # a format without a sample of its own gets a few damaged texts of another's
    examples = 25 if fmt in SAMPLES or fmt == "sweep-file" else 6

    @settings(FUZZ, max_examples=examples)
    @given(data=damaged(seed, binary=fmt in BINARY))
    def prop(data):
        check_read(workdir, fmt, data)
    prop()


# --- a few commands in-process, through the CLI's one error boundary

def _command_ok(res, path) -> None:
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exc_info
    assert res.exit_code in (0, 1, 2, 3, 4)
    if res.exit_code == 1:
        assert path.name in res.stderr, res.stderr


COMMANDS = [
    ("plain", FIXTURES / "ciscrea" / "tables" / "table7_starccm.csv", ".csv",
     lambda p, o: ["fit-damping", p, "-q", "-o", o]),
    ("mesh", FIXTURES / "seed001" / "mesh_study_table4.csv", ".csv",
     lambda p, o: ["cfd", "mesh-study", p, "-o", o]),
    ("sweep", FIXTURES / "seed001_sweeps" / "table11_parameter1.csv", ".csv",
     lambda p, o: ["cfd", "sweep", p, "--order", "3", "-o", o]),
    ("wamit", FIXTURES / "wamit" / "ciscrea_ma1.1", ".1",
     lambda p, o: ["added-mass", p, "--rho", "1025", "--length", "0.5", "-o", o]),
]


@pytest.mark.slow
@pytest.mark.parametrize("name, seed, suffix, argv", COMMANDS, ids=[c[0] for c in COMMANDS])
def test_commands_refuse_damage_cleanly(workdir, name, seed, suffix, argv):
    from click.testing import CliRunner

    from auvmodel.cli.main import cli
    raw = seed.read_bytes()

    @settings(FUZZ, max_examples=10)
    @given(data=damaged(raw))
    def prop(data):
        n = next(_counter)
        path = workdir / f"cmd{n}{suffix}"
        out = workdir / f"out{n}.yaml"
        path.write_bytes(data)
        res = CliRunner().invoke(cli, [str(a) for a in argv(path, out)])
        _command_ok(res, path)
        assert path.read_bytes() == data, "input changed"
        if res.exit_code != 0:
            assert not out.exists(), "a failed command left its output"
        path.unlink()
        out.unlink(missing_ok=True)
    prop()
