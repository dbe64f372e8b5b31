"""One positive-definiteness rule (matrix_checks.mass_check) in the spec's checks, the build
gate and every exporter; exports not written when a gate fails (unless --force-exports)."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from auvmodel.cli.main import cli
from auvmodel.parsers.errors import AuvModelWarning
from auvmodel.pipeline.added_mass.mesh_shapes import lamb_spheroid
from auvmodel.pipeline.exports.common import ExportError, export
from auvmodel.pipeline.vehicle.matrix_checks import classify, mass_check

RIGID = """rigid_body: {mass: 35.0, cg: [0.0, 0.0, 0.02], inertia: [0.2, 6.0, 6.0], volume: 0.035,
             cb: [0.0, 0.0, 0.0]}
"""


def manifest(tmp_path: Path, added_mass: str, gates="{positive_definite: true}") -> Path:
    p = tmp_path / "m.yaml"
    p.write_text("auvmodel_manifest: 1\nname: torpedo\nfluid: {rho: 1000.0, g: 9.81}\n"
                 "reference_point: {name: CB, position: [0.0, 0.0, 0.0]}\n" + RIGID +
                 f"added_mass:\n{added_mass}exports: [gz-sim, json]\ngates: {gates}\n"
                 "plots: false\n")
    return p


def build(p: Path, *extra):
    res = CliRunner().invoke(cli, ["build", str(p), "--outdir", str(p.parent / "out"), *extra])
    return res, p.parent / "out"


def test_tolerance_relative_to_the_scale():
    # a REMUS-like hull: roll added mass at rounding level either side of zero
    for roll in (-1.9e-15, 0.0, 3e-15):
        a = np.diag([5.0, 120.0, 120.0, roll, 30.0, 30.0])
        assert classify(a)[0] == "positive semi-definite"
        c = mass_check(a, np.diag([35.0] * 3 + [0.2, 6.0, 6.0]))
        assert not c.refused and c.semi_definite
    assert classify(np.diag([5.0, 120, 120, -1e-3, 30, 30]))[0] == "indefinite"
    assert mass_check(np.diag([5.0, 120, 120, -1.0, 30, 30]),
                      np.diag([35.0] * 3 + [0.2, 6.0, 6.0])).refused


def test_spheroid_primitives_export_and_the_gate_agrees(tmp_path):
    shapes = tmp_path / "shapes.yaml"
    shapes.write_text("auvmodel_primitives: 1\nrho: 1000.0\nparts:\n  - {name: hull, type: "
                      "spheroid, centre: [0, 0, 0], axis: x, half_length: 0.8, radius: 0.12}\n")
    assert lamb_spheroid(0.8, 0.12, 1000.0)["A22"] > 0           # roll is exactly 0 (Lamb)
    res, out = build(manifest(tmp_path, f"  - {{primitives: {shapes}}}\n"))
    assert res.exit_code == 0, res.stderr
    assert "gate pass: added mass positive definite: M_RB + M_A is positive definite" in res.stderr
    assert "M_A (symmetric part) is positive semi-definite" in res.stderr
    assert (out / "torpedo.sdf").exists() and (out / "torpedo.json").exists()


@pytest.mark.bem
def test_spheroid_mesh_exports(tmp_path):
    pytest.importorskip("capytaine", reason="the bem extra (capytaine) is not installed in "
                        "this environment; `make test` runs it in .venv-bem")
    from auvmodel.pipeline.added_mass.mesh_shapes import spheroid
    from test_pipeline_bem import _write_gdf
    gdf = _write_gdf(tmp_path / "hull.gdf", spheroid(0.8, 0.12, 24, 24))
    res, out = build(manifest(tmp_path, f"  - {{mesh: {gdf}, rho: 1000.0}}\n"))
    assert res.exit_code == 0, res.stderr
    assert "gate pass: added mass positive definite" in res.stderr
    assert (out / "torpedo.sdf").exists()


def _indefinite_mcc(tmp_path) -> Path:
    p = tmp_path / "bad.mcc"
    rows = np.diag([5.0, 120.0, 120.0, 0.1, 30.0, 30.0])
    rows[3, 4] = rows[4, 3] = 5.0             # roll-pitch: 0.3 * 36 < 5^2 even with M_RB
    p.write_text("# units: kg / kg.m / kg.m^2\n" + "".join(
        " ".join(f"{x:g}" for x in r) + "\n" for r in rows))
    return p


def test_truly_indefinite_refused_by_gate_and_exporter_and_nothing_written(tmp_path):
    mcc = _indefinite_mcc(tmp_path)
    p = manifest(tmp_path, f"  - {{file: {mcc}, axes: fossen}}\n")
    out = p.parent / "out"
    out.mkdir()
    (out / "torpedo.sdf").write_text("an earlier export")
    res, out = build(p)
    assert res.exit_code == 3
    assert "would be refused by a simulator export" in (out / "torpedo_report.md").read_text()
    assert "gate FAIL: added mass positive definite: M_RB + M_A is indefinite" in res.stderr
    assert not (out / "torpedo.sdf").exists() and not (out / "torpedo.json").exists()
    assert "exports not written" in (out / "torpedo_report.md").read_text()
    # the exporter, on the spec the build wrote, refuses it the same way
    from auvmodel.pipeline.core import spec as specs
    spec = specs.load(out / "torpedo.yaml")
    with pytest.raises(ExportError, match="M_RB \\+ M_A is indefinite"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AuvModelWarning)
            export(spec, "gz-sim", tmp_path / "x.sdf")


def test_force_exports_writes_them_beside_the_failing_report(tmp_path):
    p = manifest(tmp_path, f"  - {{primitives: {tmp_path / 's.yaml'}}}\n",
                 gates="{operating_range: {surge: [0.0, 5.0]}, positive_definite: true}")
    (tmp_path / "s.yaml").write_text(
        "auvmodel_primitives: 1\nrho: 1000.0\nparts:\n  - {name: hull, type: spheroid, "
        "centre: [0, 0, 0], axis: x, half_length: 0.8, radius: 0.12}\n")
    p.write_text(p.read_text() + "damping:\n  - {file: " + str(
        Path(__file__).parent.parent / "fixtures/ciscrea/published/cfx_table8.yaml") + "}\n"
        "  - {file: " + str(Path(__file__).parent.parent /
                            "fixtures/ciscrea/published/starccm_table8_yaw.yaml") + "}\n")
    res, out = build(p)
    assert res.exit_code == 3 and not (out / "torpedo.sdf").exists()
    res, out = build(p, "--force-exports")
    assert res.exit_code == 3 and (out / "torpedo.sdf").exists()
    assert "exports written although a quality gate failed" in (
        out / "torpedo_report.md").read_text()
