"""The added-mass path: seed goldens, checks, frames, merge, the command."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers.errors import ConventionError
from auvmodel.pipeline.vehicle import matrix_checks as mc
from auvmodel.pipeline.added_mass.sources import AddedMassOptions, source_from_file
from auvmodel.pipeline.vehicle.rigid_body import added_coriolis

from conftest import FIXTURES

WAMIT = FIXTURES / "wamit" / "ciscrea_ma1.1"
MCC = FIXTURES / "mcc" / "ciscrea_ma2_block.txt"
MCC_LIST = FIXTURES / "mcc" / "ciscrea_ma2_list.txt"
RRC = FIXTURES / "mcc" / "rrc_rov_eq11.txt"
EQ12 = np.array([[11.985, -0.091, -0.105, 0.039, 0.308, 0.012],
                 [0.149, 20.261, -0.147, 0.085, -0.013, -0.758],
                 [0.111, -0.129, 67.141, -0.033, 2.530, 0.064],
                 [0.122, 0.319, -0.056, 0.385, 0.003, -0.011],
                 [0.407, -0.001, 2.543, -0.002, 0.791, 0.002],
                 [-0.003, -0.758, 0.064, -0.003, 0.004, 0.138]])
TABLE5 = {"wamit": [11.985, 20.261, 67.142, 0.385, 0.792, 0.138],      # as printed
          "mcc": [11.8, 17.9, 52.7, 0.91, 1.54, 0.0854]}


def test_eq12_from_wamit_and_table5():
    s = source_from_file(str(WAMIT), AddedMassOptions(rho=1025.0, length=0.5))
    np.testing.assert_allclose(s.matrix, EQ12, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(np.diag(s.matrix), TABLE5["wamit"], atol=0.001 + 1e-9)
    sym = s.block["checks"]["symmetry"]
    assert sym["worst_pair"] == [2, 4] and sym["flagged"]
    assert sym["worst_relative_percent"] == pytest.approx(8.38, abs=0.01)
    assert s.block["checks"]["positive_definite"]
    assert s.block["conventions"]["transfer"]["assumed"]


@pytest.mark.parametrize("path", [MCC, MCC_LIST])
def test_eq13_from_mcc_flags_asymmetry_and_indefiniteness(path):
    s = source_from_file(str(path), AddedMassOptions(axes="fossen"))
    np.testing.assert_allclose(np.diag(s.matrix), TABLE5["mcc"])
    c = s.block["checks"]
    assert c["symmetry"]["worst_pair"] == [5, 6]
    assert c["symmetry"]["worst_relative_percent"] == pytest.approx(18.0, abs=0.05)
    assert not c["positive_definite"]
    assert c["eigenvalues_of_symmetric_part"][0] == pytest.approx(-1.128, abs=5e-4)


def test_rrc_rov_eq11_passes_with_its_eigenvalues():
    s = source_from_file(str(RRC), AddedMassOptions(axes="fossen", negative=True, units="si"))
    c = s.block["checks"]
    assert not c["symmetry"]["flagged"] and c["symmetry"]["worst_pair"] == [1, 5]
    assert c["symmetry"]["worst_relative_percent"] == pytest.approx(0.7, abs=0.05)
    np.testing.assert_allclose(c["eigenvalues_of_symmetric_part"],
                               [2.3003, 2.6227, 3.5319, 21.157, 51.791, 92.455], atol=6e-4)
    # close to, but not, the diagonal the paper claims they equal
    assert not np.allclose(sorted(np.diag(s.matrix)), c["eigenvalues_of_symmetric_part"],
                           atol=1e-3)
    diag, dropped = mc.diagonal_simplification(s.matrix)
    np.testing.assert_allclose(np.diag(diag), [21.1403, 51.7012, 92.4510, 3.6191, 2.6427,
                                               2.3033])
    assert dropped["largest_dropped_pair"] in ([2, 4], [4, 2])


def test_c_a_is_the_negative_of_the_printed_matrix():
    ma = np.diag([21.1403, 51.7012, 92.4510, 3.6191, 2.6427, 2.3033])
    u, v, w, p, q, r = 0.3, -0.2, 0.1, 0.05, -0.04, 0.02
    printed = np.array([                       # seed 002, the matrix after eq. 12
        [0, 0, 0, 0, -92.4510 * w, 51.7012 * v],
        [0, 0, 0, 92.4510 * w, 0, -21.1403 * u],
        [0, 0, 0, -51.7012 * v, 21.1403 * u, 0],
        [0, -92.4510 * w, 51.7012 * v, 0, -2.3033 * r, 2.6427 * q],
        [92.4510 * w, 0, -21.1403 * u, 2.3033 * r, 0, -3.6191 * p],
        [-51.7012 * v, 21.1403 * u, 0, -2.6427 * q, 3.6191 * p, 0]])
    np.testing.assert_allclose(added_coriolis(ma, [u, v, w, p, q, r]), -printed, atol=1e-12)
    # Munk moment of a body in surge and heave: (Z_a − X_a)·u·w, destabilising
    munk = -(added_coriolis(ma, [u, 0, w, 0, 0, 0]) @ [u, 0, w, 0, 0, 0])[4]
    assert munk == pytest.approx((92.4510 - 21.1403) * u * w)


def test_similitude_goldens():
    m = np.diag([21.1403, 1.0, 1.0, 3.6191, 1.0, 1.0])
    half = mc.scale(m, 0.5)
    assert half[0, 0] == pytest.approx(2.6425, abs=5e-5)
    assert half[3, 3] == pytest.approx(0.1131, abs=5e-5)
    back = mc.scale(half, 2.0)
    np.testing.assert_allclose(back, m)
    sea = mc.scale(m, 1.0, rho_from=998.0, rho_to=1025.0)
    assert sea[0, 0] / m[0, 0] == pytest.approx(1025 / 998)


def test_frames_and_transfer():
    s = source_from_file(str(WAMIT), AddedMassOptions(rho=1025.0, length=0.5, axes="x-aft"))
    t = np.diag([-1.0, 1.0, -1.0, -1.0, 1.0, -1.0]) @ np.diag([1.0, -1, -1, 1, -1, -1])
    np.testing.assert_allclose(s.matrix, t @ EQ12 @ t, atol=1e-12)
    moved = source_from_file(str(WAMIT), AddedMassOptions(rho=1025.0, length=0.5,
                                                          origin_at=(0.1, 0.0, 0.05)))
    np.testing.assert_allclose(moved.matrix, mc.transfer(EQ12, (0.1, 0.0, 0.05)), atol=1e-12)
    assert moved.block["conventions"]["transfer"]["r"] == [0.1, 0.0, 0.05]
    with pytest.raises(ConventionError, match="which axes"):
        source_from_file(str(MCC), AddedMassOptions())
    with pytest.raises(ConventionError, match="z-up"):
        source_from_file(str(WAMIT), AddedMassOptions(rho=1025.0, length=0.5, axes="fossen"))


def test_command_merges_sources_and_keeps_others(tmp_path):
    out = tmp_path / "s.yaml"
    r1 = CliRunner().invoke(cli, ["added-mass", str(WAMIT), "--rho", "1025", "--length", "0.5",
                                  "-o", str(out)])
    assert r1.exit_code == 0, r1.stderr
    r2 = CliRunner().invoke(cli, ["added-mass", str(MCC), "--axes", "fossen", "-o", str(out)])
    assert r2.exit_code == 0, r2.stderr
    block = yaml.safe_load(out.read_text())["added_mass"]
    assert set(block["sources"]) == {"ciscrea_ma1", "ciscrea_ma2_block"}
    np.testing.assert_allclose(block["matrix"], (EQ12 + np.loadtxt(MCC, skiprows=4,
                                                                   usecols=range(1, 7))) / 2)
    assert block["margin"]["interval_low"][3][3] == pytest.approx(0.385)
    assert block["margin"]["interval_high"][3][3] == pytest.approx(0.91)
    assert block["comparison"]["max_diagonal_deviation"]["dof"] == "roll"
    assert "positive definite: NO" in r2.stderr
    bad = CliRunner().invoke(cli, ["added-mass", str(WAMIT), "--length", "0.5"])
    assert bad.exit_code == 1 and "rho" in bad.stderr


def test_primitives_source_merges_and_compares(tmp_path):
    out = tmp_path / "s.yaml"
    CliRunner().invoke(cli, ["added-mass", str(WAMIT), "--rho", "1025", "--length", "0.5",
                             "-o", str(out)])
    res = CliRunner().invoke(cli, ["added-mass", "--primitives",
                                   str(FIXTURES / "primitives" / "SHAPES.yaml"), "-o", str(out)])
    assert res.exit_code == 0, res.stderr
    block = yaml.safe_load(out.read_text())["added_mass"]
    assert set(block["sources"]) == {"ciscrea_ma1", "primitives"}
    assert block["comparison"]["other"] == "primitives"
    assert block["sources"]["primitives"]["checks"]["symmetry"]["worst_pair"][0] < \
        block["sources"]["primitives"]["checks"]["symmetry"]["worst_pair"][1]
