"""The BEM solve's thread rule, its FFT/Walsh block products and its progress."""
from __future__ import annotations

import numpy as np
import pytest

from auvmodel.pipeline.added_mass.bem.threads import circulant_matvec, nested_matvec, solve_threads


def _dense(blocks, index):
    n, m = blocks.shape[0], blocks.shape[1]
    full = np.zeros((n * m, n * m), dtype=blocks.dtype)
    for k in range(n):
        for i in range(n):
            full[k * m:(k + 1) * m, i * m:(i + 1) * m] = blocks[index(k, i, n)]
    return full


@pytest.mark.parametrize("n", [4, 7, 48])
@pytest.mark.parametrize("dtype", [float, complex])
def test_circulant_product_equals_the_dense_matrix(n, dtype):
    rng = np.random.default_rng(n)
    blocks = rng.normal(size=(n, 5, 5)).astype(dtype)
    if dtype is complex:
        blocks = blocks + 1j * rng.normal(size=blocks.shape)
    x = rng.normal(size=n * 5)
    want = _dense(blocks, lambda k, i, n: (k - i) % n) @ x
    got = circulant_matvec(blocks, x)
    assert got.dtype == want.dtype
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_nested_product_equals_the_dense_matrix():
    rng = np.random.default_rng(2)
    blocks = rng.normal(size=(4, 6, 6))
    x = rng.normal(size=24)
    want = _dense(blocks, lambda k, i, n: k ^ i) @ x
    np.testing.assert_allclose(nested_matvec(blocks, x), want, rtol=1e-12, atol=1e-12)


def test_blas_is_held_at_one_thread_during_a_solve_only():
    threadpoolctl = pytest.importorskip("threadpoolctl")
    before = [p["num_threads"] for p in threadpoolctl.threadpool_info()
              if p["user_api"] == "blas"]
    with solve_threads():
        inside = [p["num_threads"] for p in threadpoolctl.threadpool_info()
                  if p["user_api"] == "blas"]
    after = [p["num_threads"] for p in threadpoolctl.threadpool_info()
             if p["user_api"] == "blas"]
    assert inside and all(k == 1 for k in inside)
    assert after == before


@pytest.mark.bem
def test_capytaine_products_patched_and_restored():
    pytest.importorskip("capytaine", reason="the bem extra (capytaine) is not installed "
                        "in this environment; `make test` runs it in .venv-bem")
    from capytaine.tools.block_circulant_matrices import (BlockCirculantMatrix,
                                                          NestedBlockCirculantMatrix)
    from auvmodel.pipeline.added_mass.bem.threads import fast_circulant_product
    rng = np.random.default_rng(5)
    plain, nested = BlockCirculantMatrix(rng.normal(size=(6, 4, 4))), \
        NestedBlockCirculantMatrix(rng.normal(size=(4, 3, 3)))
    xp, xn = rng.normal(size=24), rng.normal(size=12)
    want = plain @ xp, nested @ xn
    original = BlockCirculantMatrix.__matmul__
    with fast_circulant_product():
        assert BlockCirculantMatrix.__matmul__ is not original
        got = plain @ xp, nested @ xn
    assert BlockCirculantMatrix.__matmul__ is original
    for g, w in zip(got, want):
        np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12)


@pytest.mark.bem
def test_rotation_solve_reports_progress_and_matches_the_plain_solve():
    pytest.importorskip("capytaine", reason="the bem extra (capytaine) is not installed "
                        "in this environment; `make test` runs it in .venv-bem")
    from auvmodel.pipeline.added_mass.bem import solver as bem
    from auvmodel.pipeline.added_mass.mesh_shapes import revolution
    mesh = revolution(lambda x: 0.1 * np.sqrt(max(0.0, 1 - (x - 0.5) ** 2 / 0.25)),
                      0.0, 1.0, 12, 12)
    seen = []
    sym = bem.solve(mesh, 1000.0, progress=seen.append, label="hull")
    plain = bem.solve(mesh, 1000.0, symmetry="none")
    assert sym.symmetry == "rotation-12" and plain.symmetry == "none"
    scale = np.max(np.abs(np.diag(plain.added_mass)))
    np.testing.assert_allclose(sym.added_mass, plain.added_mass, atol=1e-8 * scale)
    assert [u.done for u in seen] == [0, 1, 2, 3, 4, 5, 6, 6]
    assert seen[0].task == f"hull: {len(mesh.faces)} panels" and seen[0].total == 6
    assert seen[-1].finished and seen[-1].note == "solved, symmetry rotation-12"
