"""Steady straight-line and drift runs: SNAME derivatives by least squares (seed 001,
Li et al. 2024, Tables 7 and 9: X_u|u|, Z_w|w|, Y_uv, Z_uw …).

One table row per run: the velocity columns u, v, w [m/s], p, q, r [rad/s] and one force
column; the force is fitted as Σ c_k · term_k, each term a product of one or two velocity
factors (``|x|`` for an absolute value) or the constant ``1``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import FitError, ParseError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.cfd.sname import FORCE_DIMENSIONS, FORCE_LETTER, column_dof, rotational
from auvmodel.pipeline.core.provenance import file_sha256

_FACTOR = {"u": "surge", "v": "sway", "w": "heave", "p": "roll", "q": "pitch", "r": "yaw"}


def _parse_term(term: str, path: str) -> list[tuple[str, bool]]:
    """'u|u|' → [('u', False), ('u', True)]; '1' → [] (a constant)."""
    s, out, i = term.replace(" ", ""), [], 0
    if s == "1":
        return out
    while i < len(s):
        if s[i] == "|" and i + 2 < len(s) and s[i + 2] == "|" and s[i + 1] in _FACTOR:
            out.append((s[i + 1], True))
            i += 3
        elif s[i] in _FACTOR:
            out.append((s[i], False))
            i += 1
        else:
            raise FitError(f"cannot read regression term '{term}'", path,
                           hint="write products of u v w p q r, |x| for an absolute value, "
                                "e.g. 'u|u|', 'uv', 'w', '1'")
    if not 1 <= len(out) <= 2:
        raise FitError(f"term '{term}' has {len(out)} factors; 1 or 2 are supported", path)
    return out


@dataclass(frozen=True)
class SteadyFit:
    """Force = Σ c_k · term_k over steady straight-line or drift runs (SNAME derivatives)."""
    path: str
    sha256: str
    force: str
    force_dof: str
    terms: tuple[str, ...]
    values: tuple[float, ...]
    std: tuple[float, ...]
    rmse: float                   # sqrt(SSE / (n − p))
    n_points: int
    nondimensional: tuple[float | None, ...]
    nondim_note: str

    def value(self, term: str) -> float:
        return self.values[self.terms.index(term)]

    def as_block(self) -> dict:
        F = FORCE_LETTER[self.force_dof]
        name = (lambda t: f"{F}_{t.replace(' ', '')}" if t != "1" else f"{F}_0")
        return {"conventions": {"model": "F = sum of coefficient * term (SNAME derivatives, "
                                         "least squares); positive D entries are their "
                                         "negatives",
                                "units": "SI", "nondimensional": self.nondim_note,
                                "rmse": "sqrt(SSE / (n - p))"},
                "force": {"column": self.force, "dof": self.force_dof},
                "coefficients": {name(t): {"value": v, "std": s, "nondimensional": nd}
                                 for t, v, s, nd in zip(self.terms, self.values, self.std,
                                                        self.nondimensional)},
                "rmse": self.rmse, "n_points": self.n_points,
                "provenance": [{"file": self.path, "sha256": self.sha256, "read_as": "table"}]}


def steady_coefficients(path: str | Path, *, force: str, terms: Sequence[str],
                        force_dof: str | None = None, rho: float | None = None,
                        length: float | None = None, speed: float | None = None,
                        units=None) -> SteadyFit:
    """Least-squares derivatives from steady straight-line and drift runs (seed 001 Table 7,
    9: X_u|u|, Z_w|w|, Y_uv, Z_uw …).

    The table has one row per run: velocity columns named u, v, w [m/s] and p, q, r
    [rad/s] (the first one first), and the force column.  Prime values divide by
    ½ρL^(2+k)U^(2−n), k the rotational indices (force and factors), n the number of
    velocity factors (X_u|u| over ½ρL², Z_w over ½ρL²U, N_r|r| over ½ρL⁵); a term with
    fewer than two factors needs the reference ``speed`` U ≠ 0, else it stays dimensional.
    """
    path = str(path)
    table = registry.read(path, units=units) if units is not None else registry.read(path)
    fcol = table.column(force)
    dof = force_dof or column_dof(fcol)
    if dof not in DOFS:
        raise ParseError(f"cannot tell which DOF force column '{fcol.name}' is", path,
                         fcol.line, hint="name it Fx … Mz or give force_dof")
    y = fcol.si(path, FORCE_DIMENSIONS)
    parsed = [_parse_term(t, path) for t in terms]
    vel = {}
    for c in table.columns:
        key = c.name.strip().lower()
        if key in _FACTOR:
            vel[key] = c.si(path, ("velocity", "angular_velocity"))
    cols = []
    for term, factors in zip(terms, parsed):
        col = np.ones(table.n_rows)
        for letter, absolute in factors:
            if letter not in vel:
                raise ParseError(f"term '{term}' needs a velocity column '{letter}'", path,
                                 table.header_line, hint="add it, e.g. 'w (m/s)'")
            col = col * (np.abs(vel[letter]) if absolute else vel[letter])
        cols.append(col)
    A = np.column_stack(cols)
    for values, what in ((y, f"force '{fcol.name}'"), *((A[:, k], f"term '{t}'")
                                                        for k, t in enumerate(terms))):
        bad = ~np.isfinite(values)
        if bad.any():
            i = int(np.argmax(bad))
            raise ParseError(f"{what} is {values[i]:g} in this run; the fit needs every value",
                             path, table.line_of_row(i),
                             hint="repair the row or delete the run")
    n, p = A.shape
    if n <= p:
        raise FitError(f"{n} runs cannot fit {p} terms with a residual", path,
                       table.header_line, hint="add runs or drop terms")
    if np.linalg.matrix_rank(A) < p:
        raise FitError(f"the terms {', '.join(terms)} are not independent over these runs",
                       path, table.header_line, hint="drop a term or add runs that separate them")
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    s2 = float(resid @ resid) / (n - p)
    std = np.sqrt(np.diag(s2 * np.linalg.inv(A.T @ A)))
    nd, note = [], "prime not computed: rho and length are needed"
    if rho is not None and length is not None:
        note = ("SNAME prime: 1/2 rho L^(2+k) U^(2-n), k rotational indices, n velocity "
                "factors; a term needing U at U = 0 stays dimensional")
    for c, factors in zip(coef, parsed):
        k = rotational(dof) + sum(rotational(_FACTOR[f]) for f, _ in factors)
        nf = len(factors)
        if rho is None or length is None or (nf < 2 and not speed):
            nd.append(None)
        else:
            nd.append(float(c / (0.5 * rho * length ** (2 + k) * speed ** (2 - nf))))
    return SteadyFit(path, file_sha256(path), fcol.name, dof, tuple(terms),
                     tuple(float(c) for c in coef), tuple(float(s) for s in std),
                     float(np.sqrt(s2)), n, tuple(nd), note)
