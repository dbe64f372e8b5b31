"""Variance-based sensitivity: first-order and total Sobol' indices with bootstrap intervals.

For an output Y = f(X₁ … X_D) of independent inputs, the first-order index S_i = V[E(Y|X_i)]/V(Y)
is the share of the variance X_i causes alone, the total index S_Ti = E[V(Y|X₋ᵢ)]/V(Y) the
share it has a part in (alone or with others).  Estimators (Saltelli et al. 2010,
"Variance based sensitivity analysis of model output. Design and estimator for the total
sensitivity index", Comput. Phys. Commun. 181:259–270, Table 2): with two independent
sample matrices A and B (N × D) and A_B^(i) = A with column i from B,

    S_i  ≈ (1/N) Σ f(B)_j (f(A_B^(i))_j − f(A)_j) / V          (Table 2, (b))
    S_Ti ≈ (1/2N) Σ (f(A)_j − f(A_B^(i))_j)² / V               (Table 2, (f), Jansen 1999)

V the variance of f over A and B together; N(D + 2) model runs.  The 95 % intervals are
bootstrap percentiles over the N rows (the same resampling for every index, as SALib does).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

METHOD = ("Sobol' indices, Saltelli et al. 2010 estimators (first order: Table 2 (b); "
          "total: Jansen, Table 2 (f)); 95 % bootstrap percentile intervals")


def saltelli_design(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The N(D + 2) rows to evaluate: A, B, then A_B^(1) … A_B^(D), shape (N(D+2), D)."""
    n, d = a.shape
    blocks = [a, b]
    for i in range(d):
        ab = a.copy()
        ab[:, i] = b[:, i]
        blocks.append(ab)
    return np.concatenate(blocks)


@dataclass(frozen=True, eq=False)
class Indices:
    """S1 and ST per input (D,), with 95 % intervals (D, 2), for one output."""
    s1: np.ndarray
    st: np.ndarray
    s1_ci: np.ndarray
    st_ci: np.ndarray
    variance: float


def _estimate(fa, fb, fab):
    v = np.var(np.concatenate([fa, fb]), axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        s1 = np.mean(fb[None, :] * (fab - fa[None, :]), axis=-1) / v
        st = 0.5 * np.mean((fa[None, :] - fab) ** 2, axis=-1) / v
    return s1, st, v


def sobol_indices(y: np.ndarray, d: int, n_boot: int = 200, seed: int = 0) -> Indices:
    """Indices of one output from its values on :func:`saltelli_design` rows (N(D+2),).

    A constant output (V = 0) has no variance to share: its indices are 0.
    """
    y = np.asarray(y, float)
    n = y.size // (d + 2)
    fa, fb = y[:n], y[n:2 * n]
    fab = y[2 * n:].reshape(d, n)
    s1, st, v = _estimate(fa, fb, fab)
    if not v > 0:
        z = np.zeros(d)
        return Indices(z, z, np.zeros((d, 2)), np.zeros((d, 2)), 0.0)
    rng = np.random.default_rng(seed)
    rows = rng.integers(0, n, size=(n_boot, n))
    boot1, boott = np.empty((n_boot, d)), np.empty((n_boot, d))
    for k, r in enumerate(rows):
        boot1[k], boott[k], _ = _estimate(fa[r], fb[r], fab[:, r])
    ci = lambda b: np.nanpercentile(b, [2.5, 97.5], axis=0).T  # noqa: E731
    return Indices(s1, st, ci(boot1), ci(boott), float(v))


def ishigami(x: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    """The Ishigami function on [−π, π]³ (Ishigami & Homma 1990), the usual test case:
    S1 = 0.314, 0.442, 0; ST = 0.558, 0.442, 0.244 for a = 7, b = 0.1."""
    x = np.asarray(x, float)
    return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])
