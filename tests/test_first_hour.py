"""What a new user meets in the first hour: the reference point after --file-origin-at, a
density mismatch in a shapes file, warnings only about what is present, relative measures
that never divide by a zero entry, stdout carrying the report, and rigid-body's W, B, BG."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.vehicle import matrix_checks as mc
from conftest import FIXTURES

WAMIT = FIXTURES / "wamit" / "ciscrea_ma1.1"
SHAPES = FIXTURES / "primitives" / "SHAPES.yaml"


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def test_origin_at_records_the_reference_point_as_moved(tmp_path):
    out = tmp_path / "s.yaml"
    res = run("added-mass", WAMIT, "--rho", 1025, "--length", 0.5, "--file-origin-at", 0.1, 0, 0.05,
              "-o", out)
    assert res.exit_code == 0, res.stderr
    rp = specs.load(out)["frame"]["reference_point"]
    assert rp["assumed"] is False and rp["name"] == specs.DEFAULT_REFERENCE_NAME
    assert "no reference point given" not in rp["note"]
    assert rp["moved"] == [{"source": "ciscrea_ma1", "from": "the origin of the source's file",
                            "file_origin_at": [0.1, 0.0, 0.05], "rule": "H(r)^T M H(r)"}]
    assert "moved from the file's origin at r = [0.1, 0, 0.05] m" in res.stderr
    plain = run("added-mass", WAMIT, "--rho", 1025, "--length", 0.5)
    assert "about the file's origin (assumed: no --file-origin-at)" in plain.stdout


def test_one_default_reference_point_name(tmp_path):
    fit = run("fit-damping", FIXTURES / "ciscrea" / "published" / "experiment_table9.yaml",
              "--reference-point", 0, 0, 0, "-q", "-o", "-")
    assert fit.exit_code == 0, fit.stderr
    assert yaml.safe_load(fit.stdout)["frame"]["reference_point"]["name"] == "origin"
    assert specs.new_spec()["frame"]["reference_point"]["name"] == "origin"


def test_primitives_density_mismatch_is_scaled_with_a_note(tmp_path):
    same = run("added-mass", "--primitives", SHAPES, "-o", "-")                 # rho 1025
    other = run("added-mass", "--primitives", SHAPES, "--rho", 1000, "-o", "-")
    assert same.exit_code == 0 and other.exit_code == 0, other.stderr
    a = np.array(yaml.safe_load(same.stdout)["added_mass"]["matrix"])
    b = np.array(yaml.safe_load(other.stdout)["added_mass"]["matrix"])
    np.testing.assert_allclose(b, a * 1000 / 1025, rtol=1e-12)
    src = yaml.safe_load(other.stdout)["added_mass"]["sources"]["primitives"]
    assert src["rho"] == 1000.0 and src["density_scaling"]["rho_file"] == 1025.0
    assert src["density_scaling"]["factor"] == pytest.approx(1000 / 1025)
    assert "says rho = 1025 kg/m^3, the spec 1000: M_A scaled by rho/rho_file" in other.stderr
    assert "rho/rho_file" not in same.stderr


def test_primitives_warn_only_about_shapes_in_the_file(tmp_path):
    one = tmp_path / "sphere.yaml"
    one.write_text("auvmodel_primitives: 1\nrho: 1025.0\nparts:\n"
                   "  - {name: ball, type: sphere, centre: [0, 0, 0], radius: 0.2}\n")
    res = run("added-mass", "--primitives", one)
    assert res.exit_code == 0, res.stderr
    from auvmodel.pipeline.added_mass.primitives import STATEMENTS
    warned = [l for l in res.stderr.splitlines()
              if l.startswith("warning:") and l[len("warning: "):] in STATEMENTS]
    assert warned == ["warning: spheres: 2/3*pi*rho*r^3 in each translation, no rotational "
                      "added mass"]
    full = run("added-mass", "--primitives", SHAPES)
    text = full.stderr
    assert "cylinders: strip theory" in text and "interaction between parts" in text
    assert "boxes and plates" not in text and "Lamb" not in text


def test_relative_measures_do_not_divide_by_a_zero_entry():
    sphere = np.diag([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    hull = np.diag([1.0, 2.0, 2.0, 0.4, 0.5, 0.5])
    hull[0, 4] = hull[4, 0] = 0.1
    cmp = mc.compare(hull, sphere, ("hull", "sphere"))
    assert cmp["diagonal_percent"]["roll"] is None
    assert cmp["diagonal_zero_entries"]["roll"] == {"absolute_difference": -0.4,
                                                    "zero_in": ["sphere"]}
    assert cmp["diagonal_percent"]["sway"] == pytest.approx(-50.0)
    assert cmp["max_diagonal_deviation"]["dof"] == "sway"
    coupled = sphere.copy()
    coupled[0, 3] = coupled[3, 0] = 0.05               # surge-roll with no roll diagonal
    _, dropped = mc.diagonal_simplification(coupled)
    assert dropped["largest_dropped_pair"] in ([1, 4], [4, 1])
    assert dropped["largest_dropped_measure"].startswith("|a_ij| / ||M||_F")
    assert dropped["largest_dropped_relative"] == pytest.approx(0.05 / np.linalg.norm(coupled))


def test_stdout_carries_the_report_and_the_spec_only_when_asked(tmp_path):
    base = [FIXTURES / "ciscrea" / "published" / "experiment_table9.yaml"]
    fit = tmp_path / "s.yaml"
    assert run("fit-damping", *base, "-o", fit, "-q").exit_code == 0
    args = ["compensate", fit, "--dof", "yaw", "--range", -4, 4, "--target-linear", 1.2,
            "--source", "pool-experiment"]
    report = run(*args)
    assert report.exit_code == 0, report.stderr
    assert "auvmodel_spec" not in report.stdout and "%" in report.stdout
    spec = run(*args, "-o", "-")
    assert yaml.safe_load(spec.stdout)["compensator"]["yaw"]["owner"] == "compensate"
    assert "%" in spec.stderr


def test_rigid_body_reports_weight_buoyancy_and_the_restoring_arm():
    res = run("rigid-body", "--mass", 11.5, "--cg", 0, 0, 0.02, "--inertia", 0.16, 0.16, 0.16,
              "--volume", 0.0112, "--cb", 0, 0, 0, "--rho", 1000, "--g", 9.81)
    assert res.exit_code == 0, res.stderr
    text = res.stdout
    assert "W = m g = 112.815 N" in text and "B = rho g V = 109.872 N" in text
    assert "W - B = 2.943 N (heavy: sinks; 2.61 % of W)" in text
    assert "BG = z_G - z_B = 0.02 m (stable" in text and "GM_T = GM_L = BG" in text


def test_old_option_names_still_work_with_a_note(tmp_path):
    base = tmp_path / "s.yaml"
    assert run("fit-damping", FIXTURES / "ciscrea" / "published" / "experiment_table9.yaml",
               "-o", base, "-q").exit_code == 0
    common = ["compensate", base, "--dof", "yaw", "--range", -4, 4, "--target-linear", 1.2]
    old = run(*common, "--model", "pool-experiment", "--limit", 50)
    now = run(*common, "--source", "pool-experiment", "--torque-limit", 50)
    assert old.exit_code == now.exit_code == 0, old.stderr
    assert old.stdout == now.stdout
    assert "note: --model is now --source" in old.stderr
    assert "note: --limit is now --torque-limit" in old.stderr and "note:" not in now.stderr
    words = run("added-mass", FIXTURES / "mcc" / "ciscrea_ma2_block.txt", "--axes", "fossen")
    letters = run("added-mass", FIXTURES / "mcc" / "ciscrea_ma2_block.txt", "--axes", "FRD")
    assert words.exit_code == letters.exit_code == 0, words.stderr
    assert words.stdout == letters.stdout and "note: --axes fossen is now --axes FRD" in words.stderr
    bad = run("added-mass", FIXTURES / "mcc" / "ciscrea_ma2_block.txt", "--axes", "FLD")
    assert bad.exit_code == 2 and "three letters" in bad.stderr
    for old_name, new_name, cmd in (("--about", "--inertia-about", "rigid-body"),
                                    ("--origin-at", "--file-origin-at", "added-mass"),
                                    ("--spec-rho", "--rho", "fit-damping"),
                                    ("--moment-point", "--moments-about", "fit-damping"),
                                    ("--rho", "--input-rho", "experiment pool")):
        help_text = run(*cmd.split(), "--help").stdout
        assert new_name in help_text and f"{old_name} " not in help_text.replace(new_name, "")


def _star_pmm(path, columns):
    """A STAR-CCM+ monitor export of a forced sway run: M_A = 20 kg, D = 5 N s/m."""
    t = np.arange(0.0, 20.0, 0.01)
    a, w = 0.1, 2 * np.pi * 0.5
    f = 20 * a * w * w * np.sin(w * t) - 5 * a * w * np.cos(w * t)
    head = ",".join(f'"{c}"' for c in ["Physical Time: Physical Time (s)", *columns])
    rows = [head] + [",".join([f"{x:.4f}"] + [f"{y:.9e}"] * len(columns)) for x, y in zip(t, f)]
    path.write_text("\n".join(rows) + "\n")
    return path


def test_cfd_pmm_reads_a_star_ccm_monitor_export(tmp_path):
    path = _star_pmm(tmp_path / "sway.csv", ["Fy Monitor: Force (N)"])
    args = ["cfd", "pmm", path, "--motion", "sway", "--amplitude", 0.1, "--frequency", 0.5,
            "--frequency-unit", "Hz"]
    res = run(*args)
    assert res.exit_code == 0, res.stderr
    c = yaml.safe_load(res.stdout)["runs"][0]["coefficients"]["sway"]
    assert c["added_mass"] == pytest.approx(20.0, rel=1e-6)
    assert c["damping"] == pytest.approx(5.0, rel=1e-6)
    vague = _star_pmm(tmp_path / "vague.csv", ["Side Monitor: Force (N)"])
    bad = run(*args[:2], vague, *args[3:])
    assert bad.exit_code == 1 and "forces=" not in bad.stderr
    assert "--force-column DOF='Side Monitor: Force'" in bad.stderr
    chosen = run(*args[:2], vague, *args[3:], "--force-column", "sway=Side Monitor")
    assert chosen.exit_code == 0, chosen.stderr
    assert yaml.safe_load(chosen.stdout)["runs"][0]["coefficients"]["sway"]["damping"] == \
        pytest.approx(5.0, rel=1e-6)


def test_formats_lists_meshes_and_primitives():
    out = run("formats").stdout
    assert "Hull meshes (added-mass --mesh" in out and "Shapes (added-mass --primitives):" in out
    for row in ("  wamit-gdf ", "  stl ", "  nemoh-dat ", "  meshio ", "  primitives "):
        assert row in out


def test_an_ascii_stl_reads_without_a_bare_numpy_warning():
    pytest.importorskip("capytaine", reason="the bem extra (capytaine) is not installed")
    from auvmodel.pipeline.added_mass.mesh_source import read_mesh
    with warnings.catch_warnings():
        warnings.simplefilter("error")              # any warning fails the read
        mesh, planes, fmt = read_mesh(str(FIXTURES / "meshes" / "spheroid_mm.stl"), "mm")
    assert fmt == "mesh.stl" and len(mesh.faces) == 480
    assert np.max(np.abs(mesh.vertices[:, 0])) == pytest.approx(0.5, rel=1e-6)   # mm → m
