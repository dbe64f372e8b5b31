"""Sampling designs over a box of intervals: Latin hypercube, Sobol sequence, corners.

All designs are in the unit cube [0, 1]^D (``ParameterSet.scale`` maps them onto the
intervals) and seeded, so a study is reproducible: the same seed gives the same samples on
every machine (scipy's ``qmc`` generators, McKay, Beckman & Conover 1979 for the Latin
hypercube; Sobol' 1967 with Owen scrambling for the low-discrepancy sequence).
"""
from __future__ import annotations

from itertools import product
from typing import Literal

import numpy as np
from scipy.stats import qmc

Design = Literal["lhs", "sobol"]
DESIGNS = ("lhs", "sobol")


def _engine(cls, d: int, seed: int):
    try:                                   # scipy >= 1.15 names the seed `rng`
        return cls(d, rng=seed)
    except TypeError:
        return cls(d, seed=seed)


def unit_samples(design: Design, d: int, n: int, seed: int = 0) -> np.ndarray:
    """``n`` points of a ``design`` in [0, 1]^d, shape (n, d).

    A Sobol sequence is drawn as the first ``n`` points of a scrambled sequence of 2^m ≥ n
    points (its balance holds for powers of two; other ``n`` are allowed but less even).
    """
    if d == 0:
        return np.zeros((n, 0))
    if design == "lhs":
        return _engine(qmc.LatinHypercube, d, seed).random(n)
    if design == "sobol":
        m = int(np.ceil(np.log2(max(n, 2))))
        return _engine(qmc.Sobol, d, seed).random_base2(m)[:n]
    raise ValueError(f"unknown design {design!r}; use one of {', '.join(DESIGNS)}")


def sobol_pair(d: int, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Two independent (n, d) matrices A and B for Saltelli's scheme: the two halves of one
    2d-dimensional scrambled Sobol sequence (Saltelli et al. 2010, §3)."""
    m = int(np.ceil(np.log2(max(n, 2))))
    x = _engine(qmc.Sobol, 2 * d, seed).random_base2(m)[:n]
    return x[:, :d], x[:, d:]


def grouped_corners(groups: list[list[int]], d: int, limit: int = 64) -> np.ndarray:
    """Corners of the box where the parameters of each group move together (all at their
    low or all at their high end) and every other parameter sits at 0.5 of its interval;
    ``2^len(groups)`` rows, refused beyond ``limit``.

    With one group per DOF's damping terms these are ``linearize``'s corners (the tangent
    damping D_L + 2 D_Q|ν₀| is extreme when both terms are).
    """
    if 2 ** len(groups) > limit:
        raise ValueError(f"{2 ** len(groups)} corners exceed the limit of {limit}")
    rows = []
    for ends in product((0.0, 1.0), repeat=len(groups)):
        row = np.full(d, np.nan)
        for g, e in zip(groups, ends):
            row[g] = e
        rows.append(row)
    return np.array(rows).reshape(len(rows), d)
