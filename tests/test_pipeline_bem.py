"""The embedded BEM solver and its mesh checks (seed 002 Tables 2–4 style verification).

The solves need the bem extra (capytaine, pandas < 3); `make test` runs this file in both
environments, and the solver tests skip with the reason in the one without capytaine.
"""
from __future__ import annotations

import numpy as np
import pytest

from auvmodel.pipeline.added_mass.mesh_checks import (MeshError, SolverMesh, check, mirror_planes,
                                           open_edges, rotation_order, signed_volume)
from auvmodel.pipeline.added_mass.mesh_shapes import box, lamb_spheroid, sphere, spheroid

pytestmark = pytest.mark.bem          # capytaine solves: run in .venv-bem

SPHERE = 2.0 / 3.0 * np.pi          # 2/3 π ρ r³ for r = 1 m, ρ = 1 kg/m³ (seed 002 Table 2)


def needs_capytaine():
    return pytest.importorskip("capytaine", reason="the bem extra (capytaine) is not installed "
                               "in this environment; `make test` runs it in .venv-bem")


def test_primitive_meshes_are_closed_with_outward_normals():
    b = box((0.525, 0.406, 0.395), (12, 8, 8))
    assert signed_volume(b) == pytest.approx(0.525 * 0.406 * 0.395)
    s = sphere(1.0, 32, 32)
    assert 0.98 * 4 / 3 * np.pi < signed_volume(s) < 4 / 3 * np.pi
    assert open_edges(b) == 0 and open_edges(s) == 0


def test_inverted_normals_and_holes_are_refused():
    s = sphere(1.0, 16, 16)
    inverted = SolverMesh(s.vertices, s.faces[:, ::-1])
    with pytest.raises(MeshError, match="inwards"):
        check(inverted)
    holed = SolverMesh(s.vertices, s.faces[16:])            # the nose cap removed
    with pytest.raises(MeshError, match="not closed"):
        check(holed)
    big = SolverMesh(s.vertices * 1000, s.faces)            # mm read as m
    assert any("units" in w for w in check(big))


def test_symmetry_detection():
    assert mirror_planes(box((1, 0.5, 0.4), (6, 4, 4))) == ("xOz", "yOz")
    shifted = box((1, 0.5, 0.4), (6, 4, 4), center=(0.1, 0, 0))
    assert mirror_planes(shifted) == ("xOz",)
    order, point = rotation_order(spheroid(2, 0.5, 24, 24, axis=(0.3, -0.1)))
    assert order == 24 and point == pytest.approx([0, 0.3, -0.1])
    assert rotation_order(box((1, 0.5, 0.4), (6, 4, 4))) is None


@pytest.mark.parametrize("n,tol", [((24, 40), 0.005)])
def test_sphere_within_half_a_percent(n, tol):
    needs_capytaine()
    from auvmodel.pipeline.added_mass.bem.solver import solve
    mesh = sphere(1.0, *n)                                   # about 1000 panels, poles on x
    r = solve(mesh, 1.0, symmetry="none")
    diag = np.diag(r.added_mass)
    # surge sees the poles; sway and heave do not
    assert abs(diag[1] / SPHERE - 1) < tol and abs(diag[2] / SPHERE - 1) < tol
    assert abs(diag[0] / SPHERE - 1) < 0.01
    assert np.max(np.abs(r.added_mass - np.diag(diag))) < 1e-3


def test_sphere_convergence_table():
    needs_capytaine()
    from auvmodel.pipeline.added_mass.bem.solver import solve
    errors = []
    for n_axial, n_around in ((16, 16), (24, 24), (32, 32), (48, 48)):
        r = solve(sphere(1.0, n_axial, n_around), 1.0)     # symmetry detected
        errors.append(np.abs(np.diag(r.added_mass)[:3] / SPHERE - 1))
    errors = np.array(errors)
    assert np.all(errors[-1] < 0.005)                       # 2304 panels: all three < 0.5 %
    assert np.all(errors[-1] <= errors[0])


def test_spheroid_against_lamb_and_symmetry_paths_agree():
    needs_capytaine()
    from auvmodel.pipeline.added_mass.bem.solver import solve
    mesh = spheroid(2.0, 0.5, 48, 48, axis=(0.3, 0.0))
    centre = (0.0, 0.3, 0.0)
    plain = solve(mesh, 1.0, centre, symmetry="none")
    fast = solve(mesh, 1.0, centre)
    assert fast.symmetry == "rotation-48"
    scale = np.max(np.abs(np.diag(plain.added_mass)))
    assert np.max(np.abs(fast.added_mass - plain.added_mass)) / scale < 1e-5
    lamb = lamb_spheroid(2.0, 0.5, 1.0)
    d = np.diag(fast.added_mass)
    assert d[0] == pytest.approx(lamb["A11"], rel=0.02)
    assert d[1] == pytest.approx(lamb["A22"], rel=0.005) and d[2] == pytest.approx(lamb["A22"], rel=0.005)
    assert d[4] == pytest.approx(lamb["A55"], rel=0.01) and d[5] == pytest.approx(lamb["A55"], rel=0.01)


def test_box_two_planes_match_the_plain_solve():
    needs_capytaine()
    from auvmodel.pipeline.added_mass.bem.solver import solve
    mesh = box((0.525, 0.406, 0.395), (12, 10, 10))
    plain = solve(mesh, 1025.0, symmetry="none")
    fast = solve(mesh, 1025.0)
    assert fast.symmetry == "xOz+yOz"
    scale = np.max(np.abs(np.diag(plain.added_mass)))
    assert np.max(np.abs(fast.added_mass - plain.added_mass)) / scale < 1e-10


def test_rho_is_required():
    needs_capytaine()
    from auvmodel.parsers.errors import AuvModelError
    from auvmodel.pipeline.added_mass.bem.solver import solve
    with pytest.raises(AuvModelError, match="density"):
        solve(sphere(1.0, 8, 8), None)


def _write_gdf(path, mesh, isx=0, isy=0, grav=9.80665):
    rows = ["auvmodel test mesh", f"1.0 {grav}", f"{isx} {isy}", str(len(mesh.faces))]
    for face in mesh.faces:
        rows += [" ".join(f"{c:.12g}" for c in mesh.vertices[k]) for k in face]
    path.write_text("\n".join(rows) + "\n")
    return path


def test_stl_without_units_is_refused(tmp_path):
    from click.testing import CliRunner
    from auvmodel.cli.main import cli
    stl = tmp_path / "hull.stl"
    stl.write_text("solid x\nendsolid x\n")
    res = CliRunner().invoke(cli, ["added-mass", "--mesh", str(stl), "--rho", "1025"])
    assert res.exit_code == 1 and "--mesh-units" in res.stderr


def test_mesh_command_end_to_end(tmp_path):
    needs_capytaine()
    import yaml
    from click.testing import CliRunner
    from auvmodel.cli.main import cli
    from auvmodel.parsers.wamit import read_wamit_1
    gdf = _write_gdf(tmp_path / "sphere.gdf", sphere(1.0, 24, 40))
    out, one = tmp_path / "s.yaml", tmp_path / "sphere.1"
    res = CliRunner().invoke(cli, ["added-mass", "--mesh", str(gdf), "--rho", "1.0", "--allow-density",
                                   "--write-wamit", str(one), "-o", str(out)])
    assert res.exit_code == 0, res.stderr
    block = yaml.safe_load(out.read_text())["added_mass"]
    src = block["sources"]["bem"]
    assert src["symmetry"] != "none" and src["panels"] == 24 * 40
    assert block["diagonal"][1] == pytest.approx(SPHERE, rel=0.005)
    coef = read_wamit_1(one, rho=1.0, length=1.0)
    a0 = coef.added_mass("zero").values
    # the .1 file is in WAMIT's z-up axes: T·A·T gives the spec's matrix back
    np.testing.assert_allclose(np.diag(a0), block["diagonal"], rtol=1e-8)


def test_declared_half_mesh(tmp_path):
    needs_capytaine()
    from auvmodel.pipeline.added_mass.sources import AddedMassOptions
    from auvmodel.pipeline.added_mass.mesh_source import source_from_mesh
    full = box((0.5, 0.4, 0.3), (10, 8, 6))
    centres = full.vertices[full.faces].mean(axis=1)
    half = SolverMesh(full.vertices, full.faces[centres[:, 1] > 0])
    gdf = _write_gdf(tmp_path / "half.gdf", half, isy=1)
    s = source_from_mesh(str(gdf), AddedMassOptions(rho=1000.0), None)
    assert s.block["symmetry"] == "xOz"
    from auvmodel.pipeline.added_mass.bem.solver import solve
    plain = solve(full, 1000.0, symmetry="none")
    ref = np.diag(plain.added_mass)
    t = np.diag([1.0, -1, -1, 1, -1, -1])
    # the same panels solved as a declared half: equal to the 1e-5 the issue sets
    np.testing.assert_allclose(np.diag(s.matrix), np.diag(t @ plain.added_mass @ t),
                               rtol=1e-5)
    assert np.all(ref[:3] > 0)


def test_stl_in_millimetres(tmp_path):
    needs_capytaine()
    pytest.importorskip("meshio", reason="meshio (bem extra) reads STL")
    from click.testing import CliRunner
    import yaml
    from auvmodel.cli.main import cli
    mesh = sphere(1.0, 24, 40)
    tris = []
    for f in mesh.faces:                       # quads → two triangles, poles → one
        a, b, c, d = f
        tris.append((a, b, c))
        if c != d:
            tris.append((a, c, d))
    rows = ["solid s"]
    for t in tris:
        p = mesh.vertices[list(t)] * 1000.0     # written in mm, as CAD exports are
        n = np.cross(p[1] - p[0], p[2] - p[0])
        rows += [f"facet normal {n[0]:.9g} {n[1]:.9g} {n[2]:.9g}", "outer loop"]
        rows += [f"vertex {x:.9g} {y:.9g} {z:.9g}" for x, y, z in p]
        rows += ["endloop", "endfacet"]
    stl = tmp_path / "sphere.stl"
    stl.write_text("\n".join(rows + ["endsolid s"]) + "\n")
    res = CliRunner().invoke(cli, ["added-mass", "--mesh", str(stl), "--mesh-units", "mm",
                                   "--rho", "1.0", "--allow-density", "-o", "-"])
    assert res.exit_code == 0, res.stderr
    diag = yaml.safe_load(res.stdout)["added_mass"]["diagonal"]
    assert diag[1] == pytest.approx(SPHERE, rel=0.01)      # triangulated: within 1 %


@pytest.mark.parametrize("name,extra,match", [
    ("mesh-inverted.gdf", [], "normals point inwards"),
    ("mesh-hole.gdf", [], "12 edge(s) belong to one panel only"),
    ("mesh-no-units.stl", [], "--mesh-units")])
def test_bad_mesh_fixtures(name, extra, match):
    from click.testing import CliRunner
    from auvmodel.cli.main import cli
    from conftest import BAD
    res = CliRunner().invoke(cli, ["added-mass", "--mesh", str(BAD / name), "--rho", "1025",
                                   *extra])
    assert res.exit_code == 1 and match in res.stderr and name in res.stderr
