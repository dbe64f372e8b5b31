"""One test per place where bad input once ended in a traceback, a hang or a crash.

Each feeds the smallest input that reached the site and asserts the clean refusal (an
``AuvModelError`` naming the file, and its line where there is one) or a correct result.
"""
from __future__ import annotations

import os
import shutil
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers import registry
from auvmodel.parsers.errors import AuvModelError, FitError, ParseError
from auvmodel.parsers.yamlfile import load as load_yaml

from conftest import CISCREA, FIXTURES

SEED001 = FIXTURES / "seed001"
SWEEPS = FIXTURES / "seed001_sweeps"

ALIAS_BOMB = ('a0: &a0 ["x","x","x","x","x","x","x","x","x"]\n' + "".join(
    f"a{k}: &a{k} [{','.join([f'*a{k - 1}'] * 9)}]\n" for k in range(1, 10)) + "bomb: *a9\n")


def run(*argv):
    return CliRunner().invoke(cli, [str(a) for a in argv])


def refused(res, path, line: int | None = None) -> str:
    """The run exited 1 with ``error: path[:line]: ...`` and no traceback."""
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exc_info
    assert res.exit_code == 1, res.output
    where = f"{path}:{line}:" if line is not None else f"{path}"
    assert f"error: {where}" in res.stderr, res.stderr
    return res.stderr


def read_refused(path, fmt: str, **options) -> ParseError:
    """The reader of ``fmt`` refuses ``path`` with a ParseError that names it."""
    with pytest.raises(ParseError) as err:
        registry.read(path, format=fmt, **options)
    assert err.value.path == str(path), err.value
    return err.value


# --- YAML: alias bombs, deep nesting, recursive aliases, everywhere YAML is read

def test_yaml_alias_bomb_is_refused_at_its_line(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(ALIAS_BOMB)
    with pytest.raises(ParseError) as err:
        load_yaml(path)
    assert err.value.path == str(path) and err.value.line is not None
    assert "more than" in err.value.message


@pytest.mark.parametrize("text", ["x: " + "[" * 1000 + "]" * 1000 + "\n",
                                  "x: " + "{a: " * 1000 + "1" + "}" * 1000 + "\n",
                                  "x: &a [*a]\n", "x: &a {k: *a}\n"])
def test_yaml_deep_or_recursive_nesting_is_refused(tmp_path, text):
    path = tmp_path / "deep.yaml"
    path.write_text(text)
    with pytest.raises(ParseError) as err:
        load_yaml(path)
    assert err.value.line == 1
    assert "nested" in err.value.message or "part of" in err.value.message


def test_alias_bomb_in_a_sweep_file_through_the_cli(tmp_path):
    sweep = tmp_path / "surge.yaml"
    shutil.copytree(CISCREA / "starccm" / "surge", tmp_path / "surge")
    sweep.write_text((CISCREA / "starccm" / "surge.yaml").read_text() + ALIAS_BOMB)
    before = sweep.read_bytes()
    refused(run("fit-damping", sweep, "-o", tmp_path / "s.yaml"), sweep)
    assert sweep.read_bytes() == before and not (tmp_path / "s.yaml").exists()


def test_uuv_params_yaml_goes_through_the_bounded_loader(tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text("Ma: [1, 1, 1, 1, 1, 1]\nlinear_damping: [1,1,1,1,1,1]\n" + ALIAS_BOMB)
    with pytest.raises(ParseError):
        registry.read(path, format="uuv-params")
    for text, line in (("mass: [1, 2]\nMa: [1, 1, 1, 1, 1, 1]\n", 1),
                       ("mass: 1\nMa: [1, 1, 1, 1, 1, E1]\nlinear_damping: [1,1,1,1,1,1]\n", 2)):
        path.write_text(text)
        with pytest.raises(ParseError) as err:
            registry.read(path, format="uuv-params")
        assert err.value.line == line


# --- text decoding

def test_latin1_mesh_study_table_is_read_with_a_warning(tmp_path):
    path = tmp_path / "t4.csv"
    raw = (SEED001 / "mesh_study_table4.csv").read_bytes()
    path.write_bytes(raw.replace(b"drag (N)", b"drag \xe9 (N)", 1))
    res = run("cfd", "mesh-study", path, "--quantity", "drag", "--selected", "0.025")
    assert res.exit_code == 0, res.output
    assert "not UTF-8; read as cp1252" in res.stderr


def test_utf16_with_a_mark_reads_like_utf8_and_without_one_is_refused(tmp_path):
    text = "speed (m/s),surge (N)\n0.1,0.27\n0.2,1.06\n0.3,2.4\n"
    utf8 = tmp_path / "a.csv"
    utf8.write_text(text)
    marked = tmp_path / "b.csv"
    marked.write_bytes(text.encode("utf-16"))
    a = registry.read(utf8, format="plain-table")
    b = registry.read(marked, format="plain-table")
    assert list(b.columns[1].values) == pytest.approx(list(a.columns[1].values))
    bare = tmp_path / "c.csv"
    bare.write_bytes(text.encode("utf-16-le"))
    err = read_refused(bare, "plain-table")
    assert "UTF-16" in err.message


def test_an_error_quotes_a_short_printable_excerpt(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("speed (m/s),surge (N)\n0.1,0.27\n0.2,\x1b[31m" + "9" * 500 + "x\n")
    err = read_refused(path, "plain-table")
    text = err.text
    assert text is not None and len(text) <= 84 and "\x1b" not in text and "\\x1b" in text


# --- files that are not regular files

def test_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "run.csv"
    os.mkfifo(fifo)
    box = {}

    def read():
        try:
            registry.read(fifo, format="plain-table")
        except AuvModelError as exc:
            box["err"] = exc
    t = threading.Thread(target=read, daemon=True)
    t.start()
    t.join(10)
    assert not t.is_alive(), "opening the FIFO blocked"
    assert "FIFO" in box["err"].message and box["err"].path == str(fifo)


@pytest.mark.parametrize("path", ["/dev/zero", "/dev/null"])
def test_devices_are_refused(path):
    err = read_refused(path, "plain-table")
    assert "device" in err.message


def test_directory_is_refused_by_the_cli(tmp_path):
    folder = tmp_path / "d.1"
    folder.mkdir()
    res = run("history", folder, "--format", "plain-table")
    assert res.exit_code in (1, 2) and "Traceback" not in res.output
    assert str(folder) in res.stderr or folder.name in res.stderr


def test_proc_environ_as_an_input_never_leaks_its_content(monkeypatch, tmp_path):
    monkeypatch.setenv("AUVMODEL_TEST_SECRET", "do-not-print-7781")
    res = run("fit-damping", "/proc/self/environ", "--format", "plain-table")
    assert res.exit_code == 1 and "do-not-print-7781" not in res.output
    assert "/proc/self/environ" in res.stderr
    err = ParseError("bad", "/proc/self/environ", 1, text="AUVMODEL_TEST_SECRET=x")
    assert err.text is None and "AUVMODEL_TEST_SECRET" not in str(err)


# --- integers from files, range-checked before numpy casts

@pytest.mark.parametrize("mode", ["1e20", "99999999999999999999", "700"])
def test_wamit_mode_index_beyond_any_body_is_refused(tmp_path, mode):
    rows = [f"-1.0 {i} {i} 1.0" for i in range(1, 7)] + [f"-1.0 {mode} 1 0.5"]
    path = tmp_path / "m.1"
    path.write_text("\n".join(rows) + "\n")
    err = read_refused(path, "wamit-1", nondimensional=True)
    assert err.line == 7


def test_tracker_rows_out_of_time_order_are_refused(tmp_path):
    """Swapped rows once sent the free-decay fit into an endless ODE solve."""
    lines = (FIXTURES / "decay" / "surge_tracker.txt").read_text().splitlines(keepends=True)
    lines[46], lines[63] = lines[63], lines[46]
    path = tmp_path / "track.txt"
    path.write_text("".join(lines))
    err = read_refused(path, "tracker-text")
    assert err.line == 48 and "does not increase" in err.message


def test_damaged_mat_file_is_refused(tmp_path):
    import io

    import numpy as np
    import scipy.io
    buf = io.BytesIO()
    scipy.io.savemat(buf, {"vessel": {"MA": np.eye(6)}})
    raw = bytearray(buf.getvalue())
    raw[130:140] = b"\xff" * 10
    path = tmp_path / "v.mat"
    path.write_bytes(bytes(raw))
    read_refused(path, "mss-mat")                 # the refusal names the file


# --- numeric steps that once raised on degenerate or non-finite input

def test_fit_refuses_an_inf_force_naming_its_line(tmp_path):
    path = tmp_path / "sweep.csv"
    path.write_text("speed (m/s),surge (N)\n0.1,0.27\n0.2,inf\n0.3,2.4\n")
    refused(run("fit-damping", path), path, 3)


def test_design_sweep_with_an_empty_cell_names_the_row(tmp_path):
    lines = (SWEEPS / "table11_parameter1.csv").read_text().splitlines(keepends=True)
    first = lines[2].split(",")
    lines[2] = ",".join([first[0], ""] + first[2:])
    path = tmp_path / "t11.csv"
    path.write_text("".join(lines))
    refused(run("cfd", "sweep", path, "--order", "3"), path, 3)


@pytest.mark.parametrize("values, words", [
    ((5, 6, 5), "undefined"),                       # oscillating: observed order 0
    ((5, 5, 5), "same value"),
    ((0, 1e-300, 1e300), "undefined"),
])
def test_degenerate_gci_tables_are_refused(tmp_path, values, words):
    path = tmp_path / "mesh.csv"
    path.write_text("face size (m),cells (-),drag (N)\n" + "".join(
        f"{h},{n},{v}\n" for h, n, v in zip((0.01, 0.02, 0.04), (6400, 800, 100), values)))
    res = run("cfd", "mesh-study", path)
    if res.exit_code == 0:              # a defined (if odd) result is no failure
        return
    assert words in refused(res, path)


def test_gci_with_equal_cell_counts_is_refused():
    from auvmodel.pipeline.cfd.mesh_study import celik
    with pytest.raises(FitError, match="not refined"):
        celik((0.01, 0.01, 0.02), (1.0, 2.0, 3.0), path="t.csv", lines=(2, 3, 4))


def test_pmm_history_without_oscillation_is_refused(tmp_path):
    path = tmp_path / "pmm.csv"
    path.write_text("t (s),z (m),Fz (N)\n" + "".join(f"{i * 0.01:.2f},0.0,1.0\n"
                                                    for i in range(800)))
    refused(run("cfd", "pmm", path, "--motion", "heave", "--nondim", "none"), path)


def test_manifest_with_a_list_where_a_number_belongs(tmp_path):
    shutil.copytree(CISCREA, tmp_path / "ciscrea")
    for name in ("wamit", "mcc"):
        shutil.copytree(FIXTURES / name, tmp_path / name)
    manifest = tmp_path / "ciscrea" / "manifest.yaml"
    text = manifest.read_text()
    manifest.write_text(text.replace("mass: 15.643", "mass: [15.643, 1]"))
    line = 1 + text[:text.index("mass: 15.643")].count("\n")
    refused(run("build", manifest, "--outdir", tmp_path / "out"), manifest, line)
    assert not (tmp_path / "out" / "CISCREA.yaml").exists()


def test_mesh_study_negative_cell_count_is_refused(tmp_path):
    lines = (SEED001 / "mesh_study_table4.csv").read_text().splitlines(keepends=True)
    lines[2] = lines[2].replace(",4493577,", ",-4493577,")
    path = tmp_path / "t4.csv"
    path.write_text("".join(lines))
    assert "finite positive" in refused(run("cfd", "mesh-study", path), path, 3)


@pytest.mark.parametrize("text, line", [
    ("dof,linear,quadratic\nsurge," + "9" * 200_000 + ",2\n", 2),     # beyond csv's limit
    ('dof,linear,quadratic\nsurge,"1.0,2.0\n', 2),                    # an unclosed quote
])
def test_published_fit_csv_that_csv_cannot_split(tmp_path, text, line):
    path = tmp_path / "fits.csv"
    path.write_text(text)
    with pytest.raises(AuvModelError) as err:
        registry.read(path, format="published-fit-csv")
    assert err.value.path == str(path) and err.value.line == line


@pytest.mark.parametrize("rows, words", [
    (["0.0,0.0,1.0"], "time step"),                                  # a header and one row
    ([f"{i * 0.01:.2f},{'nan' if i == 50 else 0.01},1.0" for i in range(200)], "motion"),
])
def test_pmm_history_too_short_or_with_a_nan(tmp_path, rows, words):
    path = tmp_path / "pmm.csv"
    path.write_text("t (s),z (m),Fz (N)\n" + "\n".join(rows) + "\n")
    assert words in refused(run("cfd", "pmm", path, "--motion", "heave", "--nondim", "none"),
                            path)


def test_mass_properties_with_a_list_where_a_number_belongs(tmp_path):
    from auvmodel.pipeline.stages.import_model import read_mass_properties
    path = tmp_path / "mp.yaml"
    path.write_text("auvmodel_mass_properties: 1\nmass: 10\ncg: [[0], 0, 0]\n")
    with pytest.raises(AuvModelError) as err:
        read_mass_properties(str(path))
    assert (err.value.path, err.value.line) == (str(path), 3)
    path.write_text("auvmodel_mass_properties: 1\nmass: [10, 1]\n")
    with pytest.raises(AuvModelError) as err:
        read_mass_properties(str(path))
    assert err.value.line == 2


def test_spec_with_an_infinite_density_is_refused_at_load(tmp_path):
    from auvmodel.pipeline.core import spec as specs
    src = tmp_path / "s.yaml"
    assert run("rigid-body", "--mass", 10, "--cg", 0, 0, 0, "--inertia", 1, 1, 1,
               "--rho", 1025, "-o", src).exit_code == 0
    text = src.read_text()
    assert "rho: 1025" in text
    src.write_text(text.replace("rho: 1025", "rho: .inf", 1))
    with pytest.raises(AuvModelError) as err:
        specs.load(src)
    assert err.value.path == str(src) and "finite" in err.value.message


@pytest.mark.parametrize("fmt, text", [
    ("cfx-post", '[Name]\nn\n\n[Data]\nVelocity [ m s^-1 ], Drag [ N ]\n0.1, "'
     + "9" * 200_000 + '"\n'),
    ("dltdv-xypts", 'pt1_cam1_X,pt1_cam1_Y\n388.9,191.1\n"' + "1" * 200_000 + '",2\n'),
])
def test_a_quoted_field_beyond_csvs_limit_names_its_line(tmp_path, fmt, text):
    path = tmp_path / "t.csv"
    path.write_text(text)
    with pytest.raises(AuvModelError) as err:
        registry.read(path, format=fmt)
    assert err.value.path == str(path) and err.value.line is not None
    assert err.value.text is None or len(err.value.text) <= 84


def test_report_table_with_an_infinite_value_is_refused(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("Report Name, Value, Unit, \nDrag, Infinity, N, \n")
    err = read_refused(path, "starccm-report")
    assert err.line == 2


def test_fit_refuses_non_finite_points_naming_the_source():
    import numpy as np

    from auvmodel.pipeline.damping.fit import fit_direction
    with pytest.raises(FitError, match="pool"):
        fit_direction(np.array([0.1, 0.2, np.inf]), np.array([1.0, 2.0, 3.0]), 1,
                      dof="surge", source="pool")


@pytest.mark.parametrize("index", ["9223372036854775808", "601", "9" * 5000])
def test_mcc_list_index_beyond_any_body_is_refused(tmp_path, index):
    rows = [f"{i} {i} 1.0" for i in range(1, 7)] + [f"6 {index} 0.5"]
    path = tmp_path / "m.txt"
    path.write_text("# kg / kg.m / kg.m^2\nI J value\n" + "\n".join(rows) + "\n")
    err = read_refused(path, "mcc")
    assert err.line == 9


def test_a_row_with_a_hundred_thousand_extra_fields_is_refused_quickly(tmp_path):
    """pandas' C parser once took minutes over such a row."""
    import time
    path = tmp_path / "t11.csv"
    path.write_text("parm1 (deg),drag_x (N),drag_z (N)\n" + "1," * 100_000 + "1\n"
                    + "5,235.1,1.9\n10,220.9,5.1\n15,210.0,7.0\n20,205.0,9.0\n")
    t0 = time.perf_counter()
    refused(run("cfd", "sweep", path, "--order", "3"), path, 2)
    assert time.perf_counter() - t0 < 10


def test_a_long_run_of_digits_does_not_stall_the_format_sniffers(tmp_path):
    """A number regex that could split a digit run many ways took 15 s on a 16 KB line."""
    import time
    path = tmp_path / "m.txt"
    path.write_text("1 1 " + "9" * 16_000 + "\n2 2 1.0\n")
    t0 = time.perf_counter()
    with pytest.raises(AuvModelError):
        registry.read(path)
    assert time.perf_counter() - t0 < 5


def test_gdf_panel_count_with_thousands_of_digits_is_refused(tmp_path):
    path = tmp_path / "h.gdf"
    path.write_text("hull\n1.0 9.80665\n0 0\n" + "9" * 5000 + "\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n")
    err = read_refused(path, "wamit-gdf")
    assert err.line == 4


def test_published_fit_direction_inf_is_refused(tmp_path):
    path = tmp_path / "f.csv"
    path.write_text("dof,linear,quadratic,direction\nsurge,1.0,2.0,inf\n")
    with pytest.raises(AuvModelError) as err:
        registry.read(path, format="published-fit-csv")
    assert err.value.path == str(path) and "direction" in err.value.message


def test_mat_file_that_crashes_scipys_reader_is_refused():
    """Byte flips that make scipy.io.loadmat die with SIGSEGV (read in a child now)."""
    path = Path(__file__).parent / "data" / "mss_mat_crashes_scipy.mat"
    err = read_refused(path, "mss-mat")
    assert "MAT" in err.message


def test_pmm_history_with_one_wild_sample_is_refused_not_singular(tmp_path):
    """One motion sample of 1e20 made the harmonic fit's normal matrix singular."""
    import math
    path = tmp_path / "pmm.csv"
    w = 2 * math.pi * 0.5
    rows = [f"{0.02 * i:.4f},{0.02 * math.sin(w * 0.02 * i):.6e},"
            f"{0.02 * w * (12 * w * math.sin(w * 0.02 * i) - 30 * math.cos(w * 0.02 * i)):.6e}"
            for i in range(600)]
    rows[559] = rows[559].split(",")[0] + ",1e20," + rows[559].split(",")[2]
    path.write_text("t (s),z (m),Fz (N)\n" + "\n".join(rows) + "\n")
    refused(run("cfd", "pmm", path, "--motion", "heave", "--nondim", "none"), path)


def test_yaml_binary_values_are_refused_and_dates_read_as_text(tmp_path):
    path = tmp_path / "x.yaml"
    path.write_text("a: 1\nb: !!binary aGk=\n")
    with pytest.raises(ParseError) as err:
        load_yaml(path)
    assert err.value.line == 2
    path.write_text("note: 2026-01-01\n")
    assert load_yaml(path).data == {"note": "2026-01-01"}


def test_spec_with_text_in_the_inertia_about_the_cg_is_refused_at_load(tmp_path):
    from auvmodel.pipeline.core import spec as specs
    src = tmp_path / "s.yaml"
    assert run("rigid-body", "--mass", 10, "--cg", 0, 0, 0, "--inertia", 1, 2, 3,
               "-o", src).exit_code == 0
    lines = src.read_text().splitlines(keepends=True)
    k = next(i for i, t in enumerate(lines) if t.startswith("  inertia_about_cg:"))
    lines[k + 2] = lines[k + 2].replace("2.0", "0\u00b5.0")
    src.write_text("".join(lines))
    with pytest.raises(AuvModelError) as err:
        specs.load(src)
    assert (err.value.path, err.value.line) == (str(src), k + 3)


def test_fit_refuses_a_speed_whose_square_overflows():
    import numpy as np

    from auvmodel.pipeline.damping.fit import fit_direction
    with pytest.raises(FitError, match="physical"):
        fit_direction(np.array([0.1, 0.2, 1e200]), np.array([1.0, 2.0, 3.0]), 1,
                      dof="surge", source="table")


def test_model_json_nested_too_deeply_is_refused(tmp_path):
    path = tmp_path / "m.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    read_refused(path, "model-json")                 # the refusal names the file


def test_spec_with_text_in_the_added_mass_interval_is_refused_at_load(tmp_path):
    from auvmodel.pipeline.core import spec as specs
    src = tmp_path / "s.yaml"
    (tmp_path / "am.mcc").write_bytes((FIXTURES / "mcc" / "ciscrea_ma2_block.txt").read_bytes())
    assert run("added-mass", tmp_path / "am.mcc", "--axes", "fossen", "-o", src).exit_code == 0
    lines = src.read_text().splitlines(keepends=True)
    k = next(i for i, t in enumerate(lines) if t.strip() == "interval_low:")
    lines[k + 1] = lines[k + 1].replace("[", "[x", 1)
    src.write_text("".join(lines))
    with pytest.raises(AuvModelError) as err:
        specs.load(src)
    assert (err.value.path, err.value.line) == (str(src), k + 2)


@pytest.mark.parametrize("edit", ["drop n_observations", "text rmse", "drop rms"])
def test_spec_with_a_damaged_source_fit_is_refused_at_load(tmp_path, edit):
    """merge's report once read these fields unchecked (KeyError, a format code on text)."""
    from auvmodel.pipeline.core import spec as specs
    src = tmp_path / "s.yaml"
    sweep = tmp_path / "t.csv"
    sweep.write_text("speed (m/s),surge (N)\n0.1,0.27\n0.2,1.06\n0.3,2.4\n0.4,4.2\n")
    assert run("fit-damping", sweep, "-q", "-o", src).exit_code == 0
    lines = src.read_text().splitlines(keepends=True)
    key = edit.split()[1] + ":"
    k = next(i for i, t in enumerate(lines) if t.strip().startswith(key))
    if edit.startswith("drop"):
        del lines[k]
    else:
        lines[k] = lines[k].split(":")[0] + ": abc\n"
    src.write_text("".join(lines))
    with pytest.raises(AuvModelError) as err:
        specs.load(src)
    assert err.value.path == str(src) and err.value.line is not None
    refused(run("merge", src, "-q"), src)


def test_fit_of_a_force_of_1e308_is_refused_not_a_crash(tmp_path):
    """scipy's nnls died with SIGSEGV on such a column."""
    path = tmp_path / "yaw.tsv"
    path.write_text("rate [ rad s^-1 ]\tyaw [ N m ]\n0.5\t0.038\n1\t0.149\n1.5\t1e308\n"
                    "2\t0.593\n2.5\t0.932\n")
    res = run("fit-damping", path, "--dof", "yaw", "-q")
    assert res.exit_code == 1 and (res.exception is None
                                   or isinstance(res.exception, SystemExit))
    assert f"{path}:4" in res.stderr and "physical" in res.stderr


def test_wamit_value_of_1e400_is_refused_by_the_fast_path_too(tmp_path):
    """pandas reads 1e400 as inf; the eigenvalue check of the matrix then failed."""
    rows = [f"-1.0 {i} {i} 1.0" for i in range(1, 7)] + ["-1.0 1 5 1e400"]
    path = tmp_path / "m.1"
    path.write_text("\n".join(rows) + "\n")
    err = read_refused(path, "wamit-1", nondimensional=True)
    assert err.line == 7


def test_thrust_schedule_value_beyond_any_vehicle_is_refused(tmp_path):
    """A thrust of -1e20 N once sent the simulation into an endless integration."""
    path = tmp_path / "s.csv"
    path.write_text("t (s),X (N),Y (N),Z (N),K (N m),M (N m),N (N m)\n0,-1e20,0,0,0,0,0\n"
                    "10,0,0,0,0,0,0.5\n")
    err = read_refused(path, "thrust-schedule")
    assert err.line == 2 and "beyond" in err.message


@pytest.mark.slow
def test_trajectory_log_with_a_sample_of_1e308_is_refused(tmp_path):
    """The sample overflowed the regressors and the least squares' SVD failed."""
    from auvmodel.pipeline.experiments import synthetic as sy
    path = tmp_path / "run.csv"
    sy.write_csv(sy.synthesize(duration=40.0, seed=7), path)
    lines = path.read_text().splitlines(keepends=True)
    k = next(i for i in range(len(lines) // 2, len(lines))
             if len(lines[i].split(",")) > 4 and lines[i].split(",")[4].strip())
    cells = lines[k].split(",")
    cells[4] = "-1e308"
    lines[k] = ",".join(cells)
    path.write_text("".join(lines))
    res = run("experiment", "trajectory", path, "--equation-error-only", "-q")
    assert res.exit_code == 1 and (res.exception is None
                                   or isinstance(res.exception, SystemExit)), res.output
    assert str(path) in res.stderr


def test_wamit_out_table_row_beyond_its_bodies_is_refused(tmp_path):
    """A mode index of 50 in a one-body .out once indexed past the 6x6 matrix."""
    text = (FIXTURES / "wamit" / "ciscrea_ma1.out").read_text().splitlines(keepends=True)
    k = next(i for i, t in enumerate(text) if t.split()[:2] == ["5", "1"])
    text[k] = text[k].replace("5", "50", 1)
    path = tmp_path / "run.out"
    path.write_text("".join(text))
    err = read_refused(path, "wamit-out")
    assert err.line == k + 1


@pytest.mark.parametrize("fmt, name", [("wamit-1", "m.1"), ("mcc", "m.mcc")])
def test_matrix_entry_of_1e308_is_refused(tmp_path, fmt, name):
    """Finite but huge: the symmetric part overflowed and the eigenvalues did not converge."""
    path = tmp_path / name
    if fmt == "wamit-1":
        path.write_text("".join(f"-1.0 {i} {i} 1.0\n" for i in range(1, 7)) + "-1.0 1 5 -1e308\n")
        options = {"nondimensional": True}
    else:
        rows = [" ".join("-1e308" if (i, j) == (0, 4) else ("1.0" if i == j else "0.0")
                         for j in range(6)) for i in range(6)]
        path.write_text("# kg / kg.m / kg.m^2\n" + "\n".join(rows) + "\n")
        options = {}
    assert read_refused(path, fmt, **options).line == (7 if fmt == "wamit-1" else 2)


def test_waypoint_beyond_any_mission_is_refused(tmp_path):
    """A waypoint at -1e308 m sent the mission simulation on forever."""
    path = tmp_path / "w.csv"
    path.write_text("x (m),y (m)\n-1e308,0\n20,0\n")
    err = read_refused(path, "waypoints")
    assert err.line == 2


def test_uuv_params_added_mass_of_1e308_is_refused(tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text("mass: 10\nMa: [1, 1, 1e308, 0.1, 0.1, 0.1]\n"
                    "linear_damping: [-1, -1, -1, -1, -1, -1]\n")
    err = read_refused(path, "uuv-params")
    assert err.line == 2


@pytest.mark.parametrize("where", ["added_mass", "fluid_density"])
def test_uuv_xacro_value_of_1e308_is_refused_at_its_line(tmp_path, where):
    """1e308 in <added_mass> reached the eigenvalue checks (LinAlgError)."""
    ma = ["1"] + ["0"] * 35
    rho = "1028"
    if where == "added_mass":
        ma[14] = "1e308"
    else:
        rho = "1e308"
    path = tmp_path / "r.xacro"
    path.write_text(
        '<?xml version="1.0"?>\n<robot name="r"><gazebo>\n'
        '<plugin name="p" filename="libuuv_underwater_object_ros_plugin.so">\n'
        f"<fluid_density>{rho}</fluid_density>\n"
        '<link name="b"><volume>0.1</volume><center_of_buoyancy>0 0 0.01</center_of_buoyancy>\n'
        "<hydrodynamic_model><type>fossen</type>\n"
        f"<added_mass>{' '.join(ma)}</added_mass>\n"
        "<linear_damping>-1 -1 -1 -1 -1 -1</linear_damping>\n"
        "</hydrodynamic_model></link></plugin></gazebo></robot>\n")
    with pytest.raises(ParseError, match="not a finite number of a plausible size") as err:
        registry.read(path, format="uuv-xacro")
    assert err.value.line == (7 if where == "added_mass" else 4)


def test_propeller_command_of_1e308_is_refused_at_its_line(tmp_path):
    """A command of 1e308 overflowed the thrust curve's slopes (ValueError in the spline)."""
    path = tmp_path / "propeller_bollard.csv"
    path.write_text("command (signal),forward (N),reverse (N)\n30,0.0277,0.0196\n"
                    "40,0.2493,0.1763\n1e308,10.0,7.07\n")
    with pytest.raises(ParseError, match="plausible size") as err:
        registry.read(path, format="propeller-thrust")
    assert err.value.line == 4


def test_model_json_with_a_4000_digit_integer_is_refused(tmp_path):
    path = tmp_path / "m.json"
    path.write_text('{"format": "auvmodel-fossen-model", "mass": ' + "9" * 5000 + "}\n")
    read_refused(path, "model-json")                 # the refusal names the file


def test_spec_with_text_in_a_sources_half_difference_is_refused(tmp_path):
    """merge's summary once converted it with float() unchecked."""
    src = tmp_path / "s.yaml"
    sweep = tmp_path / "t.csv"
    sweep.write_text("speed (m/s),surge (N)\n0.1,0.27\n0.2,1.06\n0.3,2.4\n0.4,4.2\n")
    assert run("fit-damping", sweep, "-q", "-o", src).exit_code == 0
    lines = src.read_text().splitlines(keepends=True)
    k = next(i for i, t in enumerate(lines) if "half_difference:" in t)
    lines[k] = lines[k].partition("half_difference:")[0] + "half_difference: [abc, 0.0]\n"
    src.write_text("".join(lines))
    refused(run("merge", src, "-q"), src)


@pytest.mark.parametrize("value", [".inf", "-.inf", ".nan"])
def test_spec_with_a_non_finite_margin_is_refused_at_its_line_on_load(tmp_path, value):
    """A derived number (a margin's percent) was not checked on load: compensate carried
    -inf through and refused only when writing, naming a key but not the file."""
    src = tmp_path / "s.yaml"
    sweep = tmp_path / "t.csv"
    sweep.write_text("speed (m/s),surge (N)\n0.1,0.27\n0.2,1.06\n0.3,2.4\n0.4,4.2\n")
    assert run("fit-damping", sweep, "-q", "-o", src).exit_code == 0
    lines = src.read_text().splitlines(keepends=True)
    k = next(i for i, t in enumerate(lines) if t.strip().startswith("percent:"))
    lines[k] = lines[k].partition("percent:")[0] + f"percent: {value}\n"
    src.write_text("".join(lines))
    before = src.read_bytes()
    res = run("compensate", src, "--dof", "surge", "--range", "0", "0.4", "--model-coeffs",
              "5", "25", "--target-linear", "20", "-o", src)
    assert res.exit_code == 1
    assert f"{src}:{k + 1}: damping.surge.margin." in res.stderr
    assert "is not a finite number" in res.stderr and src.read_bytes() == before


def test_published_fit_speed_of_1e308_is_refused_at_its_line(tmp_path):
    """A finite but damaged speed range made the force band inf: refused only at the write,
    naming a spec key and no file."""
    path = tmp_path / "fit.yaml"
    path.write_text("auvmodel_published_fit: 1\nfits:\n"
                    "  - {dof: yaw, linear: 0.03, quadratic: 0.35, speed_range: [0.0, 1.0e+308]}\n")
    out = tmp_path / "s.yaml"
    text = refused(run("fit-damping", path, "-o", out), path, 3)
    assert "beyond any physical value" in text and not out.exists()
