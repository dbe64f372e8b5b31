"""Checks on 6×6 mass-like matrices: symmetry, positive definiteness, source comparison,
the diagonal simplification — and the transformations the added-mass path needs.

Symmetry per pair: |a_ij − a_ji| / √|a_ii·a_jj|, which is consistent in units for the mixed
(translation–rotation) entries (against ‖M‖_F where a diagonal entry is negligible); ideal-fluid added mass is symmetric, so a large value means
a numerical or transcription problem (seed 000 eq. 13, MCC: pair 5–6 about 18 %).
Positive definiteness from the eigenvalues of the symmetric part ½(M + Mᵀ) (seed 000 eq. 13:
smallest −1.128 — not positive definite; gz-sim crashes on such a matrix).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvmodel.parsers.records import DOFS

# WAMIT's axes (x forward, y port, z up) → Fossen body axes (x forward, y starboard, z down)
# when the geometry's x points forward: A' = T·A·T (shared reference wamit.md)
T_WAMIT_TO_FOSSEN = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
# the same body axes with x pointing aft (a geometry modelled stern first)
T_WAMIT_XAFT_TO_FOSSEN = np.diag([-1.0, 1.0, -1.0, -1.0, 1.0, -1.0])


@dataclass(frozen=True)
class SymmetryCheck:
    worst_pair: tuple[int, int]           # 1-based DOF numbers
    worst_relative: float                 # |a_ij − a_ji| / √|a_ii a_jj|
    threshold: float
    flagged: bool
    relative: np.ndarray                  # the whole pair table (upper triangle)


@dataclass(frozen=True)
class DefinitenessCheck:
    eigenvalues: np.ndarray               # of the symmetric part, ascending
    positive_definite: bool


#: A diagonal entry below this fraction of the largest of its kind (translation or
#: rotation) is negligible: a body of revolution's roll added mass is zero in theory and a
#: discretisation residue in a panel solution.
NEGLIGIBLE_DIAGONAL = 1e-3


def negligible_diagonal(m) -> np.ndarray:
    """Per DOF: is |a_kk| negligible against the largest diagonal entry of its kind?"""
    d = np.abs(np.diag(np.asarray(m, float)))
    out = np.zeros(len(d), bool)
    for block in (slice(0, 3), slice(3, len(d))):
        top = float(np.max(d[block])) if d[block].size else 0.0
        out[block] = d[block] <= NEGLIGIBLE_DIAGONAL * top if top > 0 else True
    return out


def pair_scale(m) -> tuple[np.ndarray, np.ndarray]:
    """The divisor of each pair's relative measure, and where it is the matrix norm.

    √|a_ii·a_jj| (consistent in units for the mixed entries), except where a_ii or a_jj is
    negligible (:func:`negligible_diagonal`): dividing by it would turn a residue into a
    large percentage, so those pairs are measured against ‖M‖_F and flagged as such."""
    m = np.asarray(m, float)
    d = np.sqrt(np.abs(np.outer(np.diag(m), np.diag(m))))
    small = negligible_diagonal(m)
    by_norm = small[:, None] | small[None, :]
    norm = float(np.linalg.norm(m)) or 1.0
    return np.where(by_norm, norm, np.where(d > 0, d, norm)), by_norm


def symmetry(m, threshold: float = 0.01) -> SymmetryCheck:
    """|a_ij − a_ji| over :func:`pair_scale` per pair; the worst pair i < j."""
    m = np.asarray(m, float)
    scale, _ = pair_scale(m)
    rel = np.abs(m - m.T) / scale
    upper = np.triu(rel, 1)
    search = np.where(np.triu(np.ones_like(rel, bool), 1), upper, -1.0)   # pairs i < j only
    i, j = np.unravel_index(int(np.argmax(search)), upper.shape)
    worst = float(upper[i, j])
    return SymmetryCheck((int(i) + 1, int(j) + 1), worst, threshold, worst > threshold, upper)


def definiteness(m) -> DefinitenessCheck:
    """Eigenvalues of the symmetric part and strict definiteness with the tolerance of
    :func:`classify` (a rounding-level negative eigenvalue is semi-definite, not indefinite)."""
    verdict, eig = classify(m)
    return DefinitenessCheck(eig, verdict == "positive definite")


def symmetrize(m) -> tuple[np.ndarray, float]:
    """½(M + Mᵀ), and what it discarded: the largest antisymmetric entry relative to the
    largest diagonal entry."""
    m = np.asarray(m, float)
    anti = 0.5 * (m - m.T)
    return 0.5 * (m + m.T), float(np.max(np.abs(anti)) / np.max(np.abs(np.diag(m))))


def diagonal_simplification(m) -> tuple[np.ndarray, dict]:
    """diag(M) and the size of what it drops (seed 002 eq. 12 from eq. 11).

    Each dropped entry is measured against :func:`pair_scale`: √|a_ii·a_jj|, or the matrix
    norm ‖M‖_F where one of those diagonal entries is negligible (a body of revolution has
    no roll added mass); the result says which measure the largest one used."""
    m = np.asarray(m, float)
    off = m - np.diag(np.diag(m))
    norm = float(np.linalg.norm(m)) or 1.0
    scale, by_norm = pair_scale(m)
    rel = np.abs(off) / scale
    i, j = np.unravel_index(int(np.argmax(rel)), rel.shape)
    return np.diag(np.diag(m)), {
        "largest_dropped_relative": float(rel[i, j]), "largest_dropped_pair": [int(i) + 1,
                                                                               int(j) + 1],
        "largest_dropped_measure": ("|a_ij| / ||M||_F (a diagonal entry of the pair is "
                                    "negligible)"
                                    if by_norm[i, j] else "|a_ij| / sqrt(|a_ii a_jj|)"),
        "largest_dropped_absolute": float(abs(off[i, j])),
        "dropped_norm_relative": float(np.linalg.norm(off) / norm)}


def compare(a, b, names: tuple[str, str] = ("a", "b")) -> dict:
    """Entry-by-entry comparison of two matrices (seed 000 Table 5: WAMIT vs MCC).

    ``diagonal_percent`` is (b − a)/|a| per DOF where both entries count; where one is zero
    or negligible (:func:`negligible_diagonal`: a model that neglects a term, a sphere's
    roll) a percentage says nothing
    (−100 %, or infinite), so that DOF gets ``null`` there and its absolute difference in
    ``diagonal_zero_entries``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    diff = b - a
    za, zb = negligible_diagonal(a), negligible_diagonal(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        diag_pct = np.where(za | zb, np.nan, 100.0 * np.diag(diff) / np.abs(np.diag(a)))
    zero_entries = {
        DOFS[k]: {"absolute_difference": float(np.diag(diff)[k]),
                  "zero_in": [n for n, z in zip(names, (za[k], zb[k])) if z]}
        for k in range(6) if za[k] or zb[k]}
    pct = {d: (None if np.isnan(p) else float(p)) for d, p in zip(DOFS, diag_pct)}
    finite = [k for k in range(6) if not np.isnan(diag_pct[k])]
    k = max(finite, key=lambda i: abs(diag_pct[i])) if finite else None
    zero_a, zero_b = a == 0, b == 0
    out = {"reference": names[0], "other": names[1], "difference": diff.tolist(),
           "diagonal_percent": pct,
           "max_diagonal_deviation": (None if k is None else
                                      {"dof": DOFS[k], "percent": float(diag_pct[k])}),
           "max_abs_difference": float(np.max(np.abs(diff))),
           "zero_pattern_differs": bool(np.any(zero_a != zero_b))}
    if zero_entries:
        out["diagonal_zero_entries"] = zero_entries
    return out


def to_fossen(m, axes: str = "x-forward") -> np.ndarray:
    """A WAMIT (z up) matrix in Fossen body axes: T·A·T."""
    t = {"x-forward": T_WAMIT_TO_FOSSEN, "x-aft": T_WAMIT_XAFT_TO_FOSSEN}[axes]
    return t @ np.asarray(m, float) @ t


def transfer(m, r) -> np.ndarray:
    """Move a 6×6 matrix from its origin to the point r (in the old origin's axes):
    M' = H(r)ᵀ·M·H(r) (Fossen 2021 eq. 7.18)."""
    from auvmodel.pipeline.vehicle.rigid_body import transform_h
    h = transform_h(r)
    return h.T @ np.asarray(m, float) @ h


# similitude exponents of added mass: translation–translation R³, mixed R⁴, rotation R⁵
def similitude_exponents() -> np.ndarray:
    k = np.full((6, 6), 4)
    k[:3, :3] = 3
    k[3:, 3:] = 5
    return k


def scale(m, ratio: float, rho_from: float | None = None, rho_to: float | None = None
          ) -> np.ndarray:
    """Scale-model → full-scale added mass: A_full = (ρ_full/ρ_model)·R^k·A_model
    (seed 002 Table 7, eq. 14); ``ratio`` = L_full / L_model (below 1 goes the other way)."""
    if ratio <= 0:
        raise ValueError("the length ratio must be positive")
    density = 1.0 if rho_from is None or rho_to is None else rho_to / rho_from
    return density * np.asarray(m, float) * ratio ** similitude_exponents()


# --- positive definiteness that means something -------------------------------------------
#
# One rule for the gate, the spec's checks and every exporter, so they cannot disagree.  A
# simulator needs the *spatial inertia* M_RB + M_A positive definite about the link origin
# (DART: gz-physics dartsim/src/AddedMassFeatures.cc welds M_A to the link; gz-sim PR #3247);
# M_A alone may be only semi-definite: a body of revolution has zero roll added mass, which a
# panel code returns as ±1e-15 (and the Lamb spheroid as exactly 0).  Eigenvalues are
# compared with a tolerance relative to the matrix's scale (its largest |eigenvalue|), so the
# verdict no longer flips with rounding.

PD_RTOL = 1e-9          # far above rounding (~1e-15), far below any physical added mass

Verdict = str           # "positive definite" | "positive semi-definite" | "indefinite"


@dataclass(frozen=True)
class MassCheck:
    """The verdict on M_A and (when M_RB is known) on M_RB + sym(M_A).

    ``refused`` is what an exporter refuses and the gate fails on; ``semi_definite`` is what
    they warn about.  ``message`` says which matrix decided and its smallest eigenvalue.
    """
    added: Verdict
    added_eigenvalues: np.ndarray
    total: Verdict | None
    total_eigenvalues: np.ndarray | None
    rtol: float

    @property
    def refused(self) -> bool:
        return (self.total != "positive definite") if self.total is not None else (
            self.added == "indefinite")

    @property
    def semi_definite(self) -> bool:
        return self.added == "positive semi-definite"

    @property
    def message(self) -> str:
        a = (f"M_A (symmetric part) is {self.added}, smallest eigenvalue "
             f"{self.added_eigenvalues[0]:.4g}")
        if self.total is None:
            return a + " (no rigid body: M_RB + M_A not checked)"
        return (f"M_RB + M_A is {self.total}, smallest eigenvalue "
                f"{self.total_eigenvalues[0]:.4g}; " + a)

    def as_block(self) -> dict:
        return {"rule": "M_RB + sym(M_A) must be positive definite; M_A alone may be "
                        "semi-definite (warned); eigenvalues below rtol * max|eigenvalue| "
                        "count as zero",
                "rtol": self.rtol, "added": self.added,
                "added_smallest_eigenvalue": float(self.added_eigenvalues[0]),
                "total": self.total,
                "total_smallest_eigenvalue": None if self.total_eigenvalues is None
                else float(self.total_eigenvalues[0]),
                "refused": self.refused}


def classify(m, rtol: float = PD_RTOL) -> tuple[Verdict, np.ndarray]:
    """Definiteness of the symmetric part of ``m`` with a tolerance relative to its scale."""
    m = np.asarray(m, float)
    eig = np.linalg.eigvalsh(0.5 * (m + m.T))
    tol = rtol * max(float(np.max(np.abs(eig))), np.finfo(float).tiny)
    if eig[0] > tol:
        return "positive definite", eig
    if eig[0] >= -tol:
        return "positive semi-definite", eig
    return "indefinite", eig


def mass_check(m_a, m_rb=None, rtol: float = PD_RTOL) -> MassCheck:
    """The one positive-definiteness rule (see the comment above :data:`PD_RTOL`).

    Parameters
    ----------
    m_a : array_like, 6×6
        Added mass [kg, kg m, kg m²], positive form; only its symmetric part counts.
    m_rb : array_like, 6×6, optional
        Rigid-body mass matrix about the same point; when given it decides.
    rtol : float
        Eigenvalues within ``rtol`` times the largest |eigenvalue| count as zero.
    """
    added, eig_a = classify(m_a, rtol)
    if m_rb is None:
        return MassCheck(added, eig_a, None, None, rtol)
    total, eig_t = classify(np.asarray(m_rb, float) + np.asarray(m_a, float), rtol)
    return MassCheck(added, eig_a, total, eig_t, rtol)
