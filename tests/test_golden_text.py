"""The golden-text comparator: machine-level last digits pass, visible changes do not."""
from __future__ import annotations

import re

import pytest

from conftest import ROOT
from golden_text import NUMBER, RTOL, assert_matches_golden, text_difference

GOLDENS = ROOT / "tests" / "goldens"
NAMES = ["table8_starccm.yaml", "table9_surge.yaml", "plant_decoupled.m"]

# The same fit on two machines (table8_starccm.yaml, sway): the last digits differ and the
# emitter folds the second flow sequence at another place.
ONE_MACHINE = """\
            linear: {value: 0.45117763975154407, state: fitted, stderr: 0.3788584726205849, ci95: [-0.754519106665265,
                1.6568743861683533]}
            quadratic: {value: 48.38925465838511, state: fitted, stderr: 0.8979807005896477, ci95: [45.53147929557751,
                51.247030021192714]}
            n_points: 5
"""
OTHER_MACHINE = """\
            linear: {value: 0.45117763975154646, state: fitted, stderr: 0.3788584726205819, ci95: [-0.7545191066652531,
                1.656874386168346]}
            quadratic: {value: 48.389254658385106, state: fitted, stderr: 0.8979807005896406, ci95: [
                45.531479295577526, 51.247030021192685]}
            n_points: 5
"""


def _text(name):
    return (GOLDENS / name).read_text(encoding="utf-8")


def _change_4th_significant_figure(text):
    """The text with the first number of five or more significant figures changed in its
    4th, and the (1-based) line it is on."""
    for lineno, line in enumerate(text.split("\n"), start=1):
        for m in NUMBER.finditer(line):
            digits = [i for i, c in enumerate(m.group()) if c.isdigit()]
            significant = [i for k, i in enumerate(digits)
                           if any(m.group()[j] != "0" for j in digits[:k + 1])]
            if len(significant) >= 5 and "e" not in m.group().lower():
                i = significant[3]
                token = m.group()
                changed = token[:i] + str((int(token[i]) + 1) % 10) + token[i + 1:]
                new_line = line[:m.start()] + changed + line[m.end():]
                lines = text.split("\n")
                lines[lineno - 1] = new_line
                return "\n".join(lines), lineno
    raise AssertionError("no number with five significant figures")


def test_last_digits_and_a_moved_fold_pass():
    assert text_difference(OTHER_MACHINE, ONE_MACHINE, yaml=True) is None
    # exact text would not: the point of the comparator
    assert OTHER_MACHINE != ONE_MACHINE


@pytest.mark.parametrize("name", NAMES)
def test_each_golden_matches_itself_and_tolerates_rounding(name):
    text = _text(name)
    assert_matches_golden(text, GOLDENS / name)
    nudged = NUMBER.sub(lambda m: repr(float(m.group()) * (1 + 1e-13))
                        if any(c in m.group() for c in ".eE") else m.group(), text)
    assert nudged != text
    assert_matches_golden(nudged, GOLDENS / name)


@pytest.mark.parametrize("name", NAMES)
def test_a_change_in_the_4th_significant_figure_is_caught(name):
    changed, lineno = _change_4th_significant_figure(_text(name))
    with pytest.raises(AssertionError) as err:
        assert_matches_golden(changed, GOLDENS / name)
    message = str(err.value)
    assert f"{name} line {lineno}:" in message and "expected" in message and "got:" in message
    assert f"rtol={RTOL:g}" in message and "make goldens" in message


def test_a_changed_word_key_order_or_type_is_caught():
    text = _text("table8_starccm.yaml")
    line = next(i for i, s in enumerate(text.split("\n"), 1) if "state: fitted" in s)
    why = text_difference(text.replace("state: fitted", "state: fited", 1), text, yaml=True)
    assert why and f"line {line}:" in why and "state: fited" in why
    m = re.search(r"\{linear: ([^,]+), quadratic: ([^}]+)\}", text)
    swapped = text.replace(m.group(), f"{{quadratic: {m.group(2)}, linear: {m.group(1)}}}", 1)
    why = text_difference(swapped, text, yaml=True)
    assert why and "linear" in why and "quadratic" in why
    why = text_difference(text.replace("n_points: 5", "n_points: 5.0", 1), text, yaml=True)
    assert why and "integer and float differ" in why
    why = text_difference(ONE_MACHINE.replace("\n                1.65", " 1.65"), ONE_MACHINE)
    assert why and "line 1:" in why          # outside YAML a line break is text


def test_missing_and_extra_lines_are_caught():
    text = _text("plant_decoupled.m")
    assert "lines expected" in text_difference(text + "x = 1;\n", text)
    assert "final newline is missing" in text_difference(text.rstrip("\n"), text)
    cut = text.replace("C = eye(12);\n", "", 1)
    why = text_difference(cut, text)
    assert why and "C = eye(12);" in why


def test_identifiers_versions_and_hashes_are_text():
    assert NUMBER.findall("table7_starccm.csv:2 v0.1.0 4f1a66bf A0 = [-1.5e-3, 2]") == [
        "2", "-1.5e-3", "2"]
    assert text_difference("sha256: 4f1a66bf", "sha256: 4f1a66be") is not None
