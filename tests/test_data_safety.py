"""Nothing lost, ever: no command writes over its inputs, a failing command writes nothing,
no non-finite number reaches a spec, and bad batch options are refused with a message.

Each case asserts the inputs' hashes unchanged, no output (or temporary) left behind, the
exit code and the message.
"""
from __future__ import annotations

import hashlib
import os
import socket
import stat
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers.errors import SpecError
from auvmodel.pipeline.core import spec as specs

from conftest import CISCREA

PUBLISHED = CISCREA / "published" / "cfx_table8.yaml"
TABLE = CISCREA / "tables" / "table7_starccm.csv"


def run(*argv):
    return CliRunner().invoke(cli, [str(a) for a in argv])


def digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def tree(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` (hidden ones too) → its hash."""
    return {str(p.relative_to(folder)): digest(p) for p in sorted(folder.rglob("*"))
            if p.is_file()}


def refused(res, *words, code=1):
    """Exit ``code`` with an ``error:`` message containing ``words``, no traceback."""
    assert res.exit_code == code, (res.exit_code, res.output)
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exception
    for w in words:
        assert w in res.stderr, (w, res.stderr)


@pytest.fixture
def spec_file(tmp_path):
    """A two-source spec written by fit-damping, and the folder holding only it."""
    folder = tmp_path / "work"
    folder.mkdir()
    s = folder / "S.yaml"
    assert run("fit-damping", PUBLISHED, "-o", s, "-q").exit_code == 0
    assert run("fit-damping", TABLE, "--source", "starccm", "-o", s, "-q").exit_code == 0
    assert sorted(p.name for p in folder.iterdir()) == ["S.yaml"]      # no lock file left
    return s


def light_manifest(folder: Path, rho: float = 1020.0, exports: str = "[json]",
               name: str = "m.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / name
    p.write_text(f"auvmodel_manifest: 1\nname: light\nfluid: {{rho: {rho}}}\n"
                 f"damping:\n  - {{file: {TABLE}}}\nexports: {exports}\nplots: false\n")
    return p


# --- no output over an input ----------------------------------------------------------

def test_export_onto_its_own_spec_is_refused(spec_file):
    before = digest(spec_file)
    res = run("export", spec_file, "--kind", "json", "-o", spec_file)
    refused(res, "refusing to write -o/--output", "it is the input SPEC")
    assert digest(spec_file) == before
    assert [p.name for p in spec_file.parent.iterdir()] == ["S.yaml"]


def test_an_output_naming_an_input_through_a_link_is_refused(spec_file, tmp_path):
    before = digest(spec_file)
    hard, soft = tmp_path / "hard.yaml", tmp_path / "soft.yaml"
    os.link(spec_file, hard)
    soft.symlink_to(spec_file)
    for alias in (hard, soft):
        refused(run("export", spec_file, "--kind", "json", "-o", alias), "it is the input SPEC")
    assert digest(spec_file) == before and soft.is_symlink()


def test_fit_damping_onto_its_sweep_or_plot_onto_an_input_is_refused(tmp_path):
    table = tmp_path / "t.csv"
    table.write_bytes(TABLE.read_bytes())
    before = digest(table)
    refused(run("fit-damping", table, "-o", table), "it is the input FILES")
    refused(run("fit-damping", table, "-o", tmp_path / "s.yaml", "--plot", table),
            "--plot", "it is the input FILES")
    assert digest(table) == before and [p.name for p in tmp_path.iterdir()] == ["t.csv"]


def test_two_outputs_to_one_path_are_refused(tmp_path):
    out = tmp_path / "x.yaml"
    refused(run("fit-damping", PUBLISHED, "-o", out, "--plot", out), "name the same file")
    assert not list(tmp_path.iterdir())


def test_merge_in_place_is_the_documented_exception(spec_file):
    res = run("merge", spec_file, "--method", "mean", "-o", spec_file, "-q")
    assert res.exit_code == 0, res.output
    assert specs.load(spec_file)["damping"]["surge"]["margin"]["method_name"] == "mean"
    assert [p.name for p in spec_file.parent.iterdir()] == ["S.yaml"]   # lock file removed


# --- outputs replace regular files only -----------------------------------------------

def test_an_output_over_a_fifo_a_device_or_a_folder_is_refused(spec_file, tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    device = tmp_path / "null"
    device.symlink_to(os.devnull)
    before = digest(spec_file)
    refused(run("export", spec_file, "--kind", "json", "-o", fifo), "refusing to write over a FIFO")
    refused(run("export", spec_file, "--kind", "json", "-o", device),
            "refusing to write over a device")
    refused(run("fit-damping", PUBLISHED, "-o", tmp_path / "s.yaml", "--plot", fifo),
            "refusing to write over a FIFO")
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert stat.S_ISCHR(os.stat(device).st_mode) and device.is_symlink()   # still the device
    assert digest(spec_file) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fifo", "null", "work"]


def test_the_atomic_writer_refuses_a_folder_and_a_device(tmp_path):
    from auvmodel.parsers.errors import AuvModelError
    from auvmodel.pipeline.core.atomic import write_atomic
    (tmp_path / "d").mkdir()
    with pytest.raises(AuvModelError, match="over a directory"):
        write_atomic(tmp_path / "d", "x")
    with pytest.raises(AuvModelError, match="over a device"):
        write_atomic(os.devnull, "x")
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)
    assert [p.name for p in tmp_path.iterdir()] == ["d"]


# --- a failing command writes nothing -------------------------------------------------

def test_merge_in_place_of_a_malformed_spec_leaves_it_byte_identical(spec_file):
    text = spec_file.read_text()
    bad = text.replace("heave:", "heave: {nominal: {linear: oops}}\n  heave-was:", 1)
    spec_file.write_text(bad)
    before = digest(spec_file)
    res = run("merge", spec_file, "-o", spec_file)
    refused(res, "error:", str(spec_file))
    assert digest(spec_file) == before
    assert [p.name for p in spec_file.parent.iterdir()] == ["S.yaml"]


@pytest.mark.parametrize("failure, code, message", [
    (MemoryError, 1, "out of memory while running `auvmodel merge`"),
    (KeyboardInterrupt, 130, "interrupted: nothing was written")])
def test_a_command_failing_after_its_spec_is_ready_writes_nothing(spec_file, monkeypatch,
                                                                   failure, code, message):
    # the report (computed last) fails: the spec already staged must not replace S.yaml
    import auvmodel.pipeline.damping.report as report

    def fail(*a, **k):
        raise failure()
    monkeypatch.setattr(report, "damping_report", fail)
    before = digest(spec_file)
    other = spec_file.parent / "M.yaml"
    for out in (spec_file, other):
        res = run("merge", spec_file, "--method", "mean", "-o", out)
        refused(res, message, code=code)
        assert "Traceback" not in res.output
    assert digest(spec_file) == before
    assert [p.name for p in spec_file.parent.iterdir()] == ["S.yaml"]


def test_an_output_set_commits_all_or_nothing(tmp_path):
    from auvmodel.pipeline.core.atomic import OutputSet, write_atomic
    (tmp_path / "a.txt").write_text("old a\n")
    with pytest.raises(RuntimeError):
        with OutputSet():
            write_atomic(tmp_path / "a.txt", "new a\n")
            write_atomic(tmp_path / "b.txt", "new b\n")
            assert (tmp_path / "a.txt").read_text() == "old a\n"     # staged, not yet moved
            raise RuntimeError("the third output failed")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]
    assert (tmp_path / "a.txt").read_text() == "old a\n"
    with pytest.raises(RuntimeError):                 # nor the folders made for them
        with OutputSet():
            write_atomic(tmp_path / "new" / "deep" / "c.txt", "c\n")
            raise RuntimeError("failed")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]
    with OutputSet():
        write_atomic(tmp_path / "a.txt", "new a\n")
        write_atomic(tmp_path / "b.txt", "new b\n")
    assert (tmp_path / "a.txt").read_text() == "new a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]


def test_an_output_set_refuses_its_inputs_unless_updated_in_place(tmp_path):
    from auvmodel.parsers.errors import AuvModelError
    from auvmodel.pipeline.core.atomic import OutputSet, write_atomic
    src = tmp_path / "in.yaml"
    src.write_text("x: 1\n")
    with pytest.raises(AuvModelError, match="it is an input"):
        with OutputSet(inputs=[src]):
            write_atomic(tmp_path / "sub" / ".." / "in.yaml", "x: 2\n")
    assert src.read_text() == "x: 1\n"
    with OutputSet(inputs=[src], in_place=[src]):
        write_atomic(src, "x: 2\n")
    assert src.read_text() == "x: 2\n"


# --- build: its folder is one set -----------------------------------------------------

def test_build_into_the_folder_of_its_manifest_is_refused(tmp_path):
    m = light_manifest(tmp_path / "out")
    (tmp_path / "out" / "notes.txt").write_text("mine\n")
    before = tree(tmp_path)
    for outdir in (tmp_path / "out", tmp_path):
        refused(run("build", m, "--outdir", outdir), "lies inside the output folder")
    assert tree(tmp_path) == before and sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_build_into_a_folder_holding_one_of_its_inputs_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    table = out / "t.csv"
    table.write_bytes(TABLE.read_bytes())
    m = tmp_path / "m.yaml"
    m.write_text(light_manifest(tmp_path / "x").read_text().replace(str(TABLE), str(table)))
    before = tree(out)
    refused(run("build", m, "--outdir", out), "the input", "t.csv", "inside the output folder")
    assert tree(out) == before


def test_build_onto_a_file_or_over_the_current_folder_is_refused(tmp_path, monkeypatch):
    m = light_manifest(tmp_path / "in")
    f = tmp_path / "file"
    f.write_text("x")
    refused(run("build", m, "--outdir", f), "--outdir", "is a file", code=2)   # click's check
    monkeypatch.chdir(tmp_path / "in")
    refused(run("build", m, "--outdir", "."), "inside the output folder")
    assert f.read_text() == "x"


def test_build_failing_on_its_second_export_leaves_the_old_set(tmp_path):
    out = tmp_path / "out"
    good = light_manifest(tmp_path / "a")
    assert run("build", good, "--outdir", out).exit_code == 0
    old = tree(out)
    assert {"light.yaml", "light.json", "light_report.md", ".auvmodel-build"} <= set(old)
    # json first, then uuv, refused (no displaced volume): nothing of this build may remain
    bad = light_manifest(tmp_path / "b", rho=1010.0, exports="[json, uuv]")
    refused(run("build", bad, "--outdir", out), "no displaced volume")
    assert tree(out) == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "b", "out"]   # no staging left


def test_build_keeps_the_users_files_and_drops_its_own_stale_ones(tmp_path):
    out = tmp_path / "out"
    m = light_manifest(tmp_path / "a", exports="[json, mss-mat]")
    assert run("build", m, "--outdir", out).exit_code == 0
    (out / "notes.txt").write_text("mine\n")
    (out / "extra").mkdir()
    (out / "extra" / "data.csv").write_text("1,2\n")
    m2 = light_manifest(tmp_path / "b", rho=1010.0)         # exports json only
    res = run("build", m2, "--outdir", out)
    assert res.exit_code == 0, res.output
    names = sorted(p.name for p in out.iterdir())
    assert names == [".auvmodel-build", "extra", "light.json", "light.yaml",
                     "light_report.md", "notes.txt"]           # light.mat was build's: gone
    assert (out / "notes.txt").read_text() == "mine\n"
    assert (out / "extra" / "data.csv").read_text() == "1,2\n"
    assert "rho: 1010.0" in (out / "light.yaml").read_text()


# --- never a non-finite number in a spec ----------------------------------------------

@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "-1"])
def test_merge_weights_must_be_finite_and_not_negative(spec_file, value):
    before = digest(spec_file)
    out = spec_file.parent / "M.yaml"
    res = run("merge", spec_file, "--weights", f"starccm={value}", "-o", out)
    refused(res, "--weights", f"starccm={value}", "finite number >= 0")
    assert digest(spec_file) == before and not out.exists()


def test_the_spec_writer_refuses_nan_and_names_the_key(spec_file):
    spec = specs.load(spec_file)
    spec["damping"]["surge"]["nominal"]["linear"] = float("nan")
    with pytest.raises(SpecError, match=r"nan at damping\.surge\.nominal\.linear"):
        specs.dump(spec)
    spec["damping"]["surge"]["nominal"]["linear"] = 1.0
    spec["frame"]["reference_point"]["position"][2] = float("-inf")
    with pytest.raises(SpecError, match=r"-inf at frame\.reference_point\.position\[2\]"):
        specs.dump(spec)


# --- batch options ----------------------------------------------------------------------

@pytest.mark.parametrize("jobs", ["0", "-3"])
def test_batch_jobs_below_one_is_a_usage_error(tmp_path, jobs):
    m = light_manifest(tmp_path / "in")
    res = run("batch", m, "--jobs", jobs, "--outdir", tmp_path / "out")
    refused(res, "--jobs", code=2)
    assert "Traceback" not in res.output and not (tmp_path / "out").exists()


def test_batch_on_a_closed_scheduler_port_fails_fast_with_a_message(tmp_path):
    pytest.importorskip("distributed", reason="dask.distributed is the dist extra")
    with socket.socket() as s:                 # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    m = light_manifest(tmp_path / "in")
    t0 = time.monotonic()
    res = run("batch", m, "--scheduler", f"tcp://127.0.0.1:{port}", "--outdir", tmp_path / "o")
    refused(res, f"cannot reach the dask scheduler at 'tcp://127.0.0.1:{port}'")
    assert time.monotonic() - t0 < 10 and not (tmp_path / "o").exists()
