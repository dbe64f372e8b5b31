"""Added mass near the free surface: the image-sphere series and the depth study.

A sphere of radius r with its centre h below the free surface (infinite depth): the
rigid-wall image (ω = 0) raises and the pressure-release image (ω = ∞) lowers the added mass,
to first order by 1 ± (3/16)(r/h)³ for motion parallel to the surface and 1 ± (3/8)(r/h)³
normal to it.  The ratios are taken against the unbounded-fluid value of the same panels, so
the mesh error cancels.  The input checks run without capytaine; the solves skip without it.
"""
from __future__ import annotations

import json
import os

import numpy as np
import pytest

from auvmodel.parsers.errors import AuvModelError
from auvmodel.pipeline.added_mass.bem.surface import depth_study, solve_near_surface
from auvmodel.pipeline.added_mass.mesh_shapes import sphere

pytestmark = pytest.mark.bem          # capytaine solves: run in .venv-bem

R, H = 1.0, 2.0
PARALLEL = 3.0 / 16.0 * (R / H) ** 3        # surge, sway
NORMAL = 3.0 / 8.0 * (R / H) ** 3           # heave
SERIES_TOL = 3e-3                           # the series' next term plus the mesh error, 576 panels


def needs_capytaine():
    return pytest.importorskip("capytaine", reason="the bem extra (capytaine) is not installed "
                               "in this environment; `make test` runs it in .venv-bem")


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    """The folder the commands tabulate the Green function in (capytaine's default, under
    $CAPYTAINE_CACHE_DIR): the tabulation takes ~16 s once, so the direct solves and the
    commands share it.  Without CAPYTAINE_CACHE_DIR, a temporary one for this module."""
    needs_capytaine()
    with pytest.MonkeyPatch.context() as mp:
        if not os.environ.get("CAPYTAINE_CACHE_DIR"):
            mp.setenv("CAPYTAINE_CACHE_DIR", str(tmp_path_factory.mktemp("capytaine")))
        from capytaine.tools.cache_on_disk import cache_directory
        yield cache_directory()


@pytest.fixture(scope="module")
def near(cache_dir):
    needs_capytaine()
    return solve_near_surface(sphere(R, 24, 24), 1.0, H, omegas=(1.0,), cache_dir=cache_dir)


@pytest.mark.slow
def test_sphere_2m_below_the_surface_matches_the_image_series(near):
    rel0, rel_inf = near.relative_a0, near.relative_a_inf
    # A(0) above, A(∞) below the unbounded value, for every translation
    assert np.all(rel0[:3] > 0) and np.all(rel_inf[:3] < 0)
    for i, first in ((0, PARALLEL), (1, PARALLEL), (2, NORMAL)):
        assert rel0[i] == pytest.approx(+first, abs=SERIES_TOL)
        assert rel_inf[i] == pytest.approx(-first, abs=SERIES_TOL)
    # normal motion feels the surface twice as much as parallel motion
    assert rel0[2] / rel0[0] == pytest.approx(2.0, rel=0.05)
    # a sphere's rotations carry no added mass: no relative difference is defined
    assert np.isnan(rel0[3]) and np.isnan(rel_inf[3])


@pytest.mark.slow
def test_matrices_are_symmetric_positive_and_damping_is_at_finite_frequency_only(near):
    for a in (near.a0, near.a_inf, near.a_omega[0], near.unbounded):
        assert a.shape == (6, 6)
        assert np.allclose(a, a.T, atol=2e-5 * np.abs(a).max())    # discretisation: ~4e-6
        assert np.all(np.diag(a)[:3] > 0)
    b = near.b_omega[0]
    assert np.all(np.diag(b)[:3] > 0)                       # waves radiated at ω = 1 rad/s
    assert np.diag(b)[2] > np.diag(b)[0]                    # heave radiates more than surge
    assert near.unbounded_symmetry == "none" and near.panels == 576


@pytest.mark.slow
def test_the_block_is_plain_and_records_the_cache(near, cache_dir):
    block = json.loads(json.dumps(near.as_block()))
    for key in ("depth_m", "rho_kg_m3", "rotation_center_m", "axes", "free_surface", "panels",
                "A0", "A_inf", "A_unbounded", "unbounded_symmetry", "relative_difference_A0",
                "relative_difference_A_inf", "frequencies", "green_function_cache_dir",
                "tabulation_computed", "seconds", "warnings"):
        assert key in block
    assert block["depth_m"] == H
    assert block["green_function_cache_dir"] == os.path.abspath(cache_dir)
    assert block["frequencies"][0]["omega_rad_s"] == 1.0
    assert block["relative_difference_A0"]["A44"] is None
    assert any(f.endswith(".npz") for f in os.listdir(cache_dir))


@pytest.mark.slow
def test_the_depth_study_converges(cache_dir):
    needs_capytaine()
    study = depth_study(sphere(R, 24, 24), 1.0, [20.0, 2.0, 5.0, 10.0, 3.0], tolerance=0.01,
                        cache_dir=cache_dir)
    assert study.depths == (2.0, 3.0, 5.0, 10.0, 20.0)
    assert study.within() == [False, False, True, True, True]
    assert study.converged_depth == 5.0                     # by 10 m (seed 002 Table 4)
    heave0 = [r.relative_a0[2] for r in study.results]
    assert all(x > y > 0 for x, y in zip(heave0, heave0[1:]))    # decays with submergence
    # (r/h)³: from 5 m to 10 m the excess drops eightfold
    assert heave0[2] / heave0[3] == pytest.approx(8.0, rel=0.1)
    block = json.loads(json.dumps(study.as_block()))
    assert block["converged_depth_m"] == 5.0
    assert [d["depth_m"] for d in block["depths"]] == list(study.depths)
    assert set(block["depths"][0]) == {"depth_m", "A0_diagonal", "A_inf_diagonal",
                                       "relative_difference_A0", "relative_difference_A_inf",
                                       "within_tolerance"}
    strict = depth_study(sphere(R, 24, 24), 1.0, [2.0, 3.0], tolerance=0.001,
                         cache_dir=cache_dir)
    assert strict.converged_depth is None


@pytest.mark.parametrize("depth", [0.0, -3.0, float("nan")])
def test_a_depth_that_is_not_positive_is_refused(depth):
    with pytest.raises(AuvModelError, match="depth must be positive"):
        solve_near_surface(sphere(R, 8, 8), 1000.0, depth)


@pytest.mark.parametrize("depth", [0.5, 1.0])
def test_a_mesh_reaching_the_surface_is_refused(depth):
    with pytest.raises(AuvModelError, match="above the free surface"):
        solve_near_surface(sphere(R, 8, 8), 1000.0, depth)
    with pytest.raises(AuvModelError, match="above the free surface"):
        depth_study(sphere(R, 8, 8), 1000.0, [5.0, depth])      # refused before any solve


def test_bad_frequencies_and_study_arguments_are_refused():
    with pytest.raises(AuvModelError, match="frequency"):
        solve_near_surface(sphere(R, 8, 8), 1000.0, 2.0, omegas=(-1.0,))
    with pytest.raises(AuvModelError, match="at least one depth"):
        depth_study(sphere(R, 8, 8), 1000.0, [])
    with pytest.raises(AuvModelError, match="tolerance"):
        depth_study(sphere(R, 8, 8), 1000.0, [2.0], tolerance=0.0)


@pytest.mark.slow
def test_depth_commands(tmp_path, cache_dir):
    pytest.importorskip("capytaine", reason="the bem extra (capytaine) is not installed in "
                        "this environment; `make test` runs it in .venv-bem")
    import yaml
    from click.testing import CliRunner
    from auvmodel.cli.main import cli
    from auvmodel.pipeline.added_mass.mesh_shapes import sphere
    mesh = sphere(1.0, 8, 8)        # plumbing only: 64 panels (the physics is tested above)
    rows = ["sphere", "1.0 9.80665", "0 0", str(len(mesh.faces))]
    for face in mesh.faces:
        rows += [" ".join(f"{c:.12g}" for c in mesh.vertices[k]) for k in face]
    gdf = tmp_path / "s.gdf"
    gdf.write_text("\n".join(rows) + "\n")
    res = CliRunner().invoke(cli, ["added-mass", "--mesh", str(gdf), "--rho", "1", "--allow-density",
                                   "--depth", "2"])
    assert res.exit_code == 0, res.stderr
    block = yaml.safe_load(res.stdout)
    assert block["relative_difference_A0"]["A33"] > 0 > block["relative_difference_A_inf"]["A33"]
    study = CliRunner().invoke(cli, ["added-mass", "--mesh", str(gdf), "--rho", "1", "--allow-density",
                                     "--depth-study", "2", "5", "10"])
    assert study.exit_code == 0, study.stderr
    assert yaml.safe_load(study.stdout)["converged_depth_m"] in (5.0, 10.0)
    usage = CliRunner().invoke(cli, ["added-mass", "--depth", "2", "--rho", "1", "--allow-density"])
    assert usage.exit_code == 2
