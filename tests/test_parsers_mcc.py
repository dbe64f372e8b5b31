"""MCC added-mass matrices (parsers/mcc.py): both pasted layouts, units never assumed, the
derivative (negative) form, and the seed goldens of fixtures/mcc/README.md."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from auvmodel.parsers import mcc, registry
from auvmodel.parsers.errors import ConventionError, ParseError, UnitError
from auvmodel.parsers.matrix import (
    ADDED_MASS, FOSSEN_BODY, FRAME_UNSTATED, POINT_UNSTATED, SI, SIGN_DERIVATIVE,
    SIGN_POSITIVE)
from auvmodel.parsers.textfile import head_lines

from conftest import BAD, FIXTURES



MCC = FIXTURES / "mcc"
# seed 000 eq. 13 (MA2, MCC) [kg, kg m, kg m^2]
MA2 = np.array([[11.8, 4.08, 9.41, 0.326, 0.349, -0.267],
                [4.53, 17.9, -10.3, 0.492, -0.913, 0.233],
                [8.6, -12.3, 52.7, -2.88, -7.94, 1.49],
                [0.256, 0.676, -2.74, 0.91, 0.573, 0.0087],
                [-0.067, -0.628, -9.17, 0.655, 1.54, 0.04],
                [-0.184, 0.162, 1.29, -0.0289, -0.0252, 0.0854]])
# seed 002 eq. 11: M_A = -[X_udot ...] (Fossen's positive form)
RRC = np.array([[21.1403, 0, 0.0619, 0, -0.5748, 0], [0, 51.7012, 0, -2.0928, 0, -0.3767],
                [0.0917, 0, 92.4510, 0, 0.5871, 0], [0, -2.0090, 0, 3.6191, 0, 0.0235],
                [-0.5237, 0, 0.5594, 0, 2.6427, 0], [0, -0.3783, 0, 0.0275, 0, 2.3033]])


def write(tmp_path, text, name="m.txt"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def block(m=MA2, sep=" ", fmt="{:g}") -> str:
    return "".join(sep.join(fmt.format(x) for x in row) + "\n" for row in m)


# --- seed goldens --------------------------------------------------------------------------

def test_eq13_labelled_block_with_units_comment():
    path = MCC / "ciscrea_ma2_block.txt"
    m = mcc.read_mcc(path)
    assert_array_equal(m.values, MA2)                              # exact, as printed
    assert (m.quantity, m.units, m.sign, m.sign_in_file, m.format) == (
        ADDED_MASS, SI, SIGN_POSITIVE, SIGN_POSITIVE, "mcc")
    assert (m.frame, m.reference_point) == (FRAME_UNSTATED, POINT_UNSTATED)
    assert m.provenance == {"layout": "block", "units": f"kg / kg.m / kg.m^2 ({path}:2)"}
    assert m.lines[:, 0].tolist() == [5, 6, 7, 8, 9, 10] and m.present.all()
    # seeds README: the MCC matrix is not positive definite; the parser keeps it as printed
    assert np.linalg.eigvalsh((m.values + m.values.T) / 2).min() == pytest.approx(-1.128,
                                                                                  abs=5e-4)


def test_eq13_as_an_i_j_value_list_with_fortran_exponents():
    path = MCC / "ciscrea_ma2_list.txt"
    m = mcc.read_mcc(path)
    assert_array_equal(m.values, MA2)
    assert m.provenance["layout"] == "list" and m.provenance["units"].endswith(f"{path}:2)")
    assert (m.line(0, 0), m.line(5, 5)) == (4, 39)
    assert m.isclose(mcc.read_mcc(MCC / "ciscrea_ma2_block.txt"), rtol=0.0)


def test_seed002_eq11_derivative_form_semicolons_and_decimal_commas():
    path = MCC / "rrc_rov_eq11.txt"
    assert b"\r\n" in path.read_bytes()
    m = mcc.read_mcc(path, negative=True)
    assert_array_equal(m.values, RRC)
    assert not np.signbit(m.values).any() or (m.values[np.signbit(m.values)] < 0).all()
    assert (m.sign, m.sign_in_file) == (SIGN_POSITIVE, SIGN_DERIVATIVE)
    assert_array_equal(np.diag(m.values), [21.1403, 51.7012, 92.4510, 3.6191, 2.6427, 2.3033])
    # seeds README: eigenvalues of the symmetric part
    assert_allclose(np.linalg.eigvalsh((m.values + m.values.T) / 2),
                    [2.3003, 2.6227, 3.5319, 21.157, 51.791, 92.455], atol=6e-4)
    with pytest.raises(ConventionError, match=r"\(1,1\) = -21.1403 gives a negative") as err:
        mcc.read_mcc(path)
    assert err.value.line == 3 and "negative=True" in err.value.hint


# --- layouts -------------------------------------------------------------------------------

@pytest.mark.parametrize("text", [
    "# kg / kg.m / kg.m^2\n" + block(sep=", "),
    "# kg / kg.m / kg.m^2\n" + block(sep=";").replace(".", ","),     # European Excel
    "# kg / kg.m / kg.m^2\n" + block(sep="\t", fmt="{:.6E}").replace("E", "D"),
    "# kg, kg m, kg m^2\n  1 2 3 4 5 6\n" + "".join(
        f"{i} " + " ".join(f"{x:g}" for x in r) + "\n" for i, r in enumerate(MA2, start=1)),
    "Added mass (kg, kg.m, kg.m^2)\nMA  X Y Z K M N\n" + "".join(
        f"{d} " + " ".join(f"{x:g}" for x in r) + "  ! row\n" for d, r in zip("XYZKMN", MA2)),
    "% units: kg / kg*m / kg*m^2\n\n" + block() + "\n\n% end\nComputed 2015, mesh 3000\n"])
def test_pasted_block_variants(tmp_path, text):
    m = mcc.read_mcc(write(tmp_path, text))
    assert_allclose(m.values, MA2, rtol=1e-15)
    assert m.provenance["layout"] == "block"


def test_density_normalised_values_are_multiplied_by_rho(tmp_path):
    path = write(tmp_path, "# A/rho [m^3, m^4, m^5]\n" + block(MA2 / 1025.0, fmt="{:.17g}"))
    m = mcc.read_mcc(path, rho=1025.0)
    assert_allclose(m.values, MA2, rtol=1e-15)
    assert m.provenance["rho"] == "1025.0 kg/m^3 (user)"
    assert "A / rho" in m.provenance["units"]
    with pytest.raises(ConventionError, match="density-normalised") as err:
        mcc.read_mcc(path)
    assert "rho=1025" in err.value.hint
    bare = write(tmp_path, block(MA2 / 1000.0, fmt="{:.17g}"), "bare.txt")
    assert_allclose(mcc.read_mcc(bare, units="per-rho", rho=1000.0).values, MA2, rtol=1e-15)


def test_units_option_and_its_conflicts(tmp_path):
    bare = write(tmp_path, "# rho = 1025 kg/m^3 (not a unit of the matrix)\n" + block())
    with pytest.raises(UnitError, match="units of the matrix are unknown") as err:
        mcc.read_mcc(bare)
    assert err.value.line == 2 and "units='si'" in err.value.hint
    m = mcc.read_mcc(bare, units="si")
    assert m.provenance["units"] == "kg / kg.m / kg.m^2 (user)"
    stated = write(tmp_path, "# kg / kg.m / kg.m^2\n" + block(), "s.txt")
    assert mcc.read_mcc(stated, units="si").isclose(m)
    cases = [(stated, {"units": "per-rho", "rho": 1.0}, 1, "states kg / kg.m / kg.m\\^2 but"),
             (write(tmp_path, "# kg\n# m^3 / m^4 / m^5\n" + block(), "two.txt"), {}, 2,
              "two different unit systems"),
             (write(tmp_path, "# kg per rho\n" + block(), "amb.txt"), {}, 1, "ambiguous"),
             (write(tmp_path, "# nondimensional (rho L^k)\n" + block(), "nd.txt"), {}, 1,
              "nondimensional"),
             (bare, {"units": "slug"}, None, "units 'slug' is not one of si, per-rho")]
    for path, options, line, words in cases:
        with pytest.raises(UnitError, match=words) as err:
            mcc.read_mcc(path, **options)
        assert err.value.line == line


def test_two_bodies_and_the_bodies_option(tmp_path):
    big = np.kron(np.eye(2), MA2)
    path = write(tmp_path, "# kg / kg.m / kg.m^2\n" + block(big))
    m = mcc.read_mcc(path, frame=FOSSEN_BODY, reference_point="CO")
    assert (m.n_bodies, m.frame, m.reference_point) == (2, FOSSEN_BODY, "CO")
    assert_array_equal(m.values, big)
    with pytest.raises(ParseError, match=r"12x12 matrix.*\(N = 1\)"):
        mcc.read_mcc(path, bodies=1)
    with pytest.raises(ConventionError, match="frame 'NED'"):
        mcc.read_mcc(path, frame="NED")


def test_i_j_value_list_details(tmp_path):
    rows = "".join(f"{i} {i} {d}\n" for i, d in enumerate(np.diag(MA2), start=1))
    m = mcc.read_mcc(write(tmp_path, "# kg / kg.m / kg.m^2\nI J value\n" + rows + "1 5 0.3\n"))
    assert m.values[0, 4] == 0.3 and not m.present[0, 1] and m.values[0, 1] == 0.0
    assert m.line(0, 4) == 9 and m.provenance["layout"] == "list"
    cases = [(rows + "1 1 2.0\n", 8, r"\(1,1\) is given twice \(first at line 2\)", {}),
             (rows + "0 2 1.0\n", 8, r"index \(0,2\) is outside 1 ... 6N", {}),
             (rows + "7 7 1.0\n", 8, r"index \(7,7\) is outside 1 ... 6", {"bodies": 1}),
             (rows.replace("3 3 52.7\n", ""), 6, r"no diagonal entry \(3,3\)", {})]
    for text, line, words, options in cases:
        with pytest.raises(ParseError, match=words) as err:
            mcc.read_mcc(write(tmp_path, "# kg\n" + text, "bad.txt"), **options)
        assert err.value.line == line


@pytest.mark.parametrize("text, line, words", [
    ("# kg\n" + block().replace("4.53 17.9", "4.53"), 3, "5 values where the first row has 6"),
    ("# kg\n" + block(MA2[:3, :3]), 4, r"a 3x3 matrix: an added-mass matrix is 6N x 6N"),
    ("# kg\n" + block()[:-1].replace("\n", "\nyaw row again\n", 1) + "\n", 3,
     "text inside the matrix"),
    ("# kg\nsurge heave sway roll pitch yaw\n" + block(), 2, "labels are in the order"),
    ("# kg\n", 1, "no matrix rows"),
    ("# kg\n" + block(MA2[:6, :5]), 7, r"not square: 6 rows of 5")])
def test_malformed_pastes(tmp_path, text, line, words):
    with pytest.raises(ParseError, match=words) as err:
        mcc.read_mcc(write(tmp_path, text))
    assert err.value.line == line and err.value.hint


def test_negative_option_on_positive_values_is_refused(tmp_path):
    with pytest.raises(ConventionError, match=r"\(1,1\) = 11.8 gives a negative") as err:
        mcc.read_mcc(MCC / "ciscrea_ma2_block.txt", negative=True)
    assert err.value.line == 5 and err.value.hint.startswith("drop negative")


# --- malformed fixtures (fixtures/bad/README_added_mass.md) --------------------------------

BAD_MCC = [("mcc-no-units.txt", UnitError, 2, "units of the matrix are unknown"),
           ("mcc-nan.txt", ParseError, 5, "'nan' is not a finite number"),
           ("mcc-non-square.txt", ParseError, 6, "not square: 5 rows of 6 values"),
           ("mcc-wrong-sign.txt", ConventionError, 2, r"\(1,1\) = -21.1403 gives a negative")]


@pytest.mark.parametrize("name, error, line, words", BAD_MCC, ids=[r[0] for r in BAD_MCC])
def test_bad_mcc_fixture_refused_with_type_and_line(name, error, line, words):
    path = BAD / name
    with pytest.raises(error, match=words) as err:
        registry.read(path, format="mcc")
    assert (err.value.path, err.value.line) == (str(path), line)
    assert str(err.value).startswith(f"{path}:{line}: ") and err.value.hint


def test_wrong_sign_fixture_reads_with_negative():
    m = mcc.read_mcc(BAD / "mcc-wrong-sign.txt", negative=True)
    assert_allclose(m.values, RRC, rtol=1e-15)


# --- detection -----------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["ciscrea_ma2_block.txt", "ciscrea_ma2_list.txt",
                                  "rrc_rov_eq11.txt"])
def test_fixtures_are_detected_as_mcc(name):
    assert registry.detect(MCC / name).name == "mcc"
    assert registry.detect(MCC / name, families=("added-mass",)).name == "mcc"


def test_sniffer_scores(tmp_path):
    assert mcc._sniff(head_lines(MCC / "ciscrea_ma2_block.txt")) == pytest.approx(0.7)
    assert mcc._sniff(head_lines(MCC / "ciscrea_ma2_list.txt")) == pytest.approx(0.6)
    sweep = write(tmp_path, "speed (m/s),surge (N),sway (N),heave (N),roll (N.m),pitch (N.m)\n"
                  + block(sep=","), "sweep.csv")
    assert mcc._sniff(head_lines(sweep)) == 0.0                 # a table header, not labels
    assert mcc._sniff(head_lines(FIXTURES / "wamit" / "ciscrea_ma1.1")) == 0.0
    hst = write(tmp_path, "".join(f"{i} {j} 0.0\n" for i in range(1, 7) for j in range(1, 7)),
                "x.txt")
    assert registry.detect(hst).name == "mcc"                   # .txt: mcc wins the tie
    assert registry.detect(hst.rename(tmp_path / "x.hst")).name == "wamit-hst"
