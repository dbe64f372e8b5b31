"""Contracts of the parser layer: the registry, the error classes, the import boundary,
YAML lines, and round trips of the table reader (hypothesis)."""
from __future__ import annotations

import inspect
import json
import multiprocessing
import pickle
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from numpy.testing import assert_array_equal

import auvmodel.parsers.table as table_module
from auvmodel.parsers import errors, registry, yamlfile
from auvmodel.parsers.errors import AuvModelError, FormatDetectionError, ParseError
from auvmodel.parsers.registry import Format

from conftest import BAD, CISCREA, PARSE_REL

from format_samples import BINARY, FAMILIES, READ_OPTIONS, RECORD, SAMPLES, binary_sample


def sample_path(tmp_path, fmt, name="sample"):
    text, suffix = SAMPLES[fmt]
    if text is None:
        return CISCREA / "starccm" / "surge.yaml"
    path = tmp_path / (name + suffix if name == "sample" else name)
    if fmt in BINARY:
        path.write_bytes(binary_sample(fmt))
    else:
        path.write_text(text, encoding="utf-8")
    return path


# --- registry ------------------------------------------------------------------------------

def test_every_format_has_description_family_and_a_good_sample():
    fmts = registry.formats()
    assert set(fmts) == set(SAMPLES)
    for name, fmt in fmts.items():
        assert isinstance(fmt, Format) and fmt.name == name
        assert fmt.description.strip() and fmt.family in FAMILIES
        assert callable(fmt.reader) and all(s == s.lower() for s in fmt.suffixes)


@pytest.mark.parametrize("fmt", sorted(SAMPLES))
def test_detection_by_sniffing_and_by_suffix(tmp_path, fmt):
    path = sample_path(tmp_path, fmt)
    assert registry.detect(path).name == fmt                      # usual suffix
    record = registry.read(path, **READ_OPTIONS.get(fmt, {}))
    assert type(record).__name__ == RECORD[fmt]
    if fmt not in ("sweep-file", "published-fit"):
        assert record.format == fmt
    if SAMPLES[fmt][0] is not None and fmt not in BINARY:         # no suffix at all
        assert registry.detect(sample_path(tmp_path, fmt, "no_suffix")).name == fmt


def test_record_format_is_the_registered_name(tmp_path):
    assert registry.read(sample_path(tmp_path, "published-fit")).format == "published-fit"


def test_explicit_format_wins_over_sniffing(tmp_path):
    path = tmp_path / "q.csv"
    path.write_text('"speed (m/s)","drag"\n0.1,1.0\n')
    assert registry.detect(path).name == "starccm-csv"
    star, plain = registry.read(path), registry.read(path, format="plain-table")
    assert (star.format, plain.format) == ("starccm-csv", "plain-table")
    # STAR-CCM+ writes no unit group for dimensionless quantities; a plain table does not
    assert star.column("drag").unit_source == "file-dimensionless"
    assert plain.column("drag").unit_source == "none"


def test_unique_suffix_without_sniffer_is_decided_without_reading(tmp_path, monkeypatch):
    fake = Format("fake", (".zzq",), lambda path, **kw: "read", None, description="d",
                  family="table")
    monkeypatch.setitem(registry._FORMATS, "fake", fake)
    missing = tmp_path / "never-written.ZZQ"                      # suffixes fold case
    assert registry.detect(missing) is fake
    assert registry.read(missing) == "read"


def test_suffix_candidates_are_asked_first(tmp_path):
    text, _ = SAMPLES["fluent-legacy"]
    for name in ("cd-1-history.txt", "cd-1-history"):
        path = tmp_path / name
        path.write_text(text)
        assert registry.detect(path).name == "fluent-legacy"


@pytest.mark.parametrize("suffix", [".csv", ".txt", ".dat"])
def test_fluent_report_named_like_a_table_is_detected_by_content(tmp_path, suffix):
    path = tmp_path / ("thrust_force-rfile" + suffix)
    path.write_text(SAMPLES["fluent-report"][0])
    assert registry.detect(path).name == "fluent-report"


def test_tied_sniffers_are_an_error_not_a_guess(tmp_path, monkeypatch):
    for name in ("tie-a", "tie-b"):
        monkeypatch.setitem(registry._FORMATS, name, Format(
            name, (".tie",), lambda p, **kw: None, lambda lines: 2.0, description="d",
            family="table"))
    path = tmp_path / "x.tie"
    path.write_text("anything\n")
    with pytest.raises(FormatDetectionError, match="could be any of tie-a, tie-b|"
                       "could be any of tie-b, tie-a") as err:
        registry.detect(path)
    assert "--format" in err.value.hint


def test_no_matching_format_lists_the_candidates(tmp_path):
    path = tmp_path / "notes.log"
    path.write_text("hello\nworld\n")
    with pytest.raises(FormatDetectionError, match="no known format matches") as err:
        registry.detect(path, families=("residuals",))
    assert (err.value.line, err.value.text) == (1, "hello")
    assert err.value.hint == "name one with --format: fluent-transcript"


def test_family_restriction(tmp_path):
    with pytest.raises(FormatDetectionError, match="holds sweep-file, not table"):
        registry.read(CISCREA / "starccm" / "surge.yaml", format="sweep-file",
                      families=("table",))
    assert registry.detect(CISCREA / "published" / "cfx_table8.yaml",
                           families=("published-fit",)).name == "published-fit"


def test_unknown_format_name_lists_the_known_ones():
    with pytest.raises(FormatDetectionError, match="unknown format 'starccm'") as err:
        registry.read("whatever.csv", format="starccm")
    assert err.value.hint == "known formats: " + ", ".join(sorted(SAMPLES))
    assert str(err.value).startswith("unknown format 'starccm'; known formats: cfx-mondata")


def test_registering_a_name_twice_is_refused():
    with pytest.raises(RuntimeError, match="registered twice"):
        registry.register_format("plain-table", (".csv",), lambda p: None,
                                 description="d", family="table")


# --- errors --------------------------------------------------------------------------------

ERRORS = sorted((c for c in vars(errors).values() if inspect.isclass(c)
                 and issubclass(c, AuvModelError)), key=lambda c: c.__name__)


def test_error_classes_are_the_expected_set():
    assert {c.__name__ for c in ERRORS} == {
        "AuvModelError", "ParseError", "FormatDetectionError", "UnitError", "ConventionError",
        "FitError", "ConvergenceError", "SpecError"}
    assert all(issubclass(c, ValueError) for c in ERRORS if c is not AuvModelError)


@pytest.mark.parametrize("cls", ERRORS, ids=lambda c: c.__name__)
def test_error_pickles_with_its_fields(cls):
    err = cls("3 fields where the header has 2", Path("/runs/a.csv"), 12, text="1,2,3",
              hint="repair the row")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is cls
    assert (back.message, back.path, back.line, back.text, back.hint) == (
        "3 fields where the header has 2", "/runs/a.csv", 12, "1,2,3", "repair the row")
    assert str(back) == str(err) == ("/runs/a.csv:12: 3 fields where the header has 2; "
                                     "repair the row\n    1,2,3")
    back.line = 13                                                # never frozen
    assert back.line == 13


@pytest.mark.parametrize("kwargs, text", [
    ({"path": "a.csv", "line": 4, "hint": "fix it"}, "a.csv:4: bad; fix it"),
    ({"path": "a.csv", "line": 4}, "a.csv:4: bad"),
    ({"path": "a.csv", "hint": "fix it"}, "a.csv: bad; fix it"),
    ({"hint": "fix it"}, "bad; fix it"), ({}, "bad")])
def test_error_str_is_path_line_message_hint(kwargs, text):
    assert str(ParseError("bad", **kwargs)) == text


def test_errors_cross_a_process_boundary():
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(1, mp_context=ctx) as pool:
        future = pool.submit(registry.read, BAD / "starccm-non-numeric.csv")
        with pytest.raises(ParseError) as err:
            future.result(timeout=120)
    assert (err.value.line, err.value.text) == (57, "56,0.27x3")
    assert err.value.path == str(BAD / "starccm-non-numeric.csv")


def test_parsers_import_without_pipeline_or_cli():
    code = ("import sys, json\n"
            "import auvmodel.parsers\n"
            "light = 'pandas' in sys.modules\n"
            "from auvmodel.parsers import registry\n"
            "registry.formats()\n"
            "after_registry = 'pandas' in sys.modules\n"
            f"registry.read({str(CISCREA / 'starccm' / 'surge' / 'run_0.1ms.csv')!r})\n"
            "bad = sorted(m for m in sys.modules if m.startswith(('auvmodel.pipeline', "
            "'auvmodel.cli')))\n"
            "print(json.dumps([bad, light, after_registry]))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    bad, light, after_registry = json.loads(out.stdout)
    assert bad == []
    assert (light, after_registry) == (False, False)        # pandas only when a table is read


# --- YAML with lines -----------------------------------------------------------------------

YAML = "# comment\n\na: 1\nb:\n  c: [1, 2]\n  d:\n    - x\n    - y\n"


def test_yaml_lines_are_one_based():
    doc = yamlfile.load("s.yaml", text=YAML)
    assert doc.data == {"a": 1, "b": {"c": [1, 2], "d": ["x", "y"]}}
    assert [doc.line(*k) for k in [("a",), ("b",), ("b", "c"), ("b", "d"), ("b", "d", 0),
                                   ("b", "d", 1)]] == [3, 4, 5, 6, 7, 8]
    assert doc.line("b", "nope", 3) == 4                          # deepest known key
    err = doc.error("bad value", "b", "d", 1, hint="fix it")
    assert isinstance(err, ParseError) and str(err) == "s.yaml:8: bad value; fix it"


@pytest.mark.parametrize("text, line, words", [
    ("a: 1\nb: 2\na: 3\n", 3, "key 'a' is given twice"),
    ("top:\n  b: 1\n  c: 2\n  b: 2\n", 4, "key 'b' is given twice"),
    ("runs:\n  - {speed: 0.1, speed: 0.2}\n", 2, "key 'speed' is given twice"),
    ("a: [1, 2\nb: 3\n", 2, "not valid YAML"),
    ("a: 1\n  b: 2\n", 2, "not valid YAML: mapping values are not allowed")])
def test_yaml_duplicate_keys_and_syntax_errors_name_the_line(text, line, words):
    with pytest.raises(ParseError, match=words) as err:
        yamlfile.load("s.yaml", text=text)
    assert (err.value.path, err.value.line) == ("s.yaml", line)


def test_yaml_merge_key_is_a_parse_error_with_line():
    with pytest.raises(ParseError) as err:
        yamlfile.load("s.yaml", text="base: &b {x: 1}\nc:\n  <<: *b\n  y: 2\n")
    assert err.value.line == 3


def test_yaml_file_with_bom_and_crlf(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_bytes(b"\xef\xbb\xbf" + YAML.replace("\n", "\r\n").encode())
    doc = yamlfile.load(path)
    assert doc.path == str(path) and doc.line("b", "d", 1) == 8
    assert yamlfile.load("e.yaml", text="").data is None


def test_sweep_file_runs_remember_their_lines():
    sweep = registry.read(CISCREA / "starccm" / "surge.yaml")
    assert [r.line for r in sweep.runs] == [14, 15, 16, 17, 18]
    assert [r.speed for r in sweep.runs] == pytest.approx([0.1, 0.2, 0.3, 0.4, 0.5], rel=1e-15)
    assert (sweep.conventions.axes, sweep.rho, sweep.column) == ("BRU", 1023.0, "Drag Monitor")


# --- round trips (hypothesis) --------------------------------------------------------------

FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)



def assert_same_numbers(actual, expected):
    """Bit for bit (the sign of zero too) where the converter is exact (pandas 3), else
    within PARSE_REL of each other (pandas 2's converter on the fast path)."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    if PARSE_REL == 0.0:
        assert_array_equal(actual, expected)
    else:
        np.testing.assert_allclose(actual, expected, rtol=PARSE_REL, atol=0)
    assert np.array_equal(np.signbit(actual), np.signbit(expected))


@st.composite
def tables(draw):
    n_cols = draw(st.integers(2, 5))
    n_rows = draw(st.integers(2, 30))
    return draw(st.lists(st.lists(FINITE, min_size=n_cols, max_size=n_cols),
                         min_size=n_rows, max_size=n_rows))


def render(dialect: str, rows: list[list[float]]) -> list[str]:
    n = len(rows[0])
    if dialect == "plain-table":
        head = ["speed (m/s)," + ",".join(f"f{j} (N)" for j in range(1, n))]
        return head + [",".join(repr(v) for v in row) for row in rows]
    if dialect == "starccm-csv":
        head = ['"Physical Time: Physical Time (s)",' + ",".join(
            f'"M{j} Monitor: Force: Magnitude (N)"' for j in range(1, n))]
        return head + [",".join(repr(v) for v in row) for row in rows]
    names = " ".join(f'"r{j}"' for j in range(1, n))
    head = ['"r-rfile"', '"Iteration" "r1 etc.."', f'("Iteration" {names})']
    return head + [" ".join(repr(v) for v in row) for row in rows]


def read_counting_scans(path):
    calls = []
    original = table_module._scan
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(table_module, "_scan", lambda *a: calls.append(1) or original(*a))
        return registry.read(path), len(calls)


@pytest.mark.parametrize("dialect", ["plain-table", "starccm-csv", "fluent-report"])
@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rows=tables())
def test_written_table_reads_back_and_both_paths_agree(tmp_path_factory, dialect, rows):
    folder = tmp_path_factory.mktemp(dialect)
    lines = render(dialect, rows)
    header = len(lines) - len(rows)
    suffix = ".out" if dialect == "fluent-report" else ".csv"
    fast_path = folder / ("fast" + suffix)
    fast_path.write_text("\n".join(lines) + "\n")
    fast, scans = read_counting_scans(fast_path)
    assert (fast.format, scans) == (dialect, 0)                # pandas read it
    expected = np.array(rows)
    for j, column in enumerate(fast.columns):
        assert_same_numbers(column.values, expected[:, j])
    assert fast.row_lines.tolist() == list(range(header + 1, header + 1 + len(rows)))

    k = header + len(rows) // 2                                # a blank line mid-data
    slow_path = folder / ("slow" + suffix)
    slow_path.write_text("\n".join(lines[:k] + [""] + lines[k:]) + "\n")
    slow, scans = read_counting_scans(slow_path)
    assert scans == 1                                          # the line-by-line scan did
    assert [c.header for c in slow.columns] == [c.header for c in fast.columns]
    for a, b in zip(slow.columns, fast.columns):
        assert_same_numbers(b.values, a.values)                # the re-scan is float()
    shifted = [n + (n > k) for n in fast.row_lines.tolist()]
    assert slow.row_lines.tolist() == shifted
    assert slow.x_kind == fast.x_kind


def test_fast_and_slow_path_agree_on_a_final_all_nan_row(tmp_path):
    fast_file, slow_file = tmp_path / "fast.csv", tmp_path / "slow.csv"
    fast_file.write_text("speed (m/s),drag (N)\n0.1,1\n0.2,2\nNaN,NaN\n")
    slow_file.write_text("speed (m/s),drag (N)\n0.1,1\n\n0.2,2\nNaN,NaN\n")
    (fast, _), (slow, scans) = read_counting_scans(fast_file), read_counting_scans(slow_file)
    assert scans == 1 and slow.n_rows == 3 and slow.row_lines.tolist() == [2, 4, 5]
    assert fast.n_rows == slow.n_rows and fast.row_lines.tolist() == [2, 3, 4]


def test_fast_and_slow_path_agree_on_a_real_fixture(tmp_path):
    source = CISCREA / "starccm" / "surge" / "run_0.4ms.csv"   # CRLF variant
    raw = source.read_bytes()
    lines = raw.split(b"\r\n")
    slow_file = tmp_path / "run.csv"
    slow_file.write_bytes(b"\r\n".join(lines[:400] + [b""] + lines[400:]))
    fast, n_fast = read_counting_scans(source)
    slow, n_slow = read_counting_scans(slow_file)
    assert (n_fast, n_slow) == (0, 1)
    for a, b in zip(fast.columns, slow.columns):
        assert_same_numbers(a.values, b.values)
    assert slow.line_of_row(398) == 400 and slow.line_of_row(399) == 402
