"""Fast path of the WAMIT ``.1`` reader: pandas' C parser and array assembly.

Used when the file is clean; anything unusual (a Fortran ``D`` exponent, a short row, a
blank line, a duplicate entry, an index out of range, a missing diagonal) returns ``None``
so that the line-by-line reader in ``wamit.py`` finds it and names ``path:line``.
"""
from __future__ import annotations

import math

import numpy as np

from .matrix import NONDIMENSIONAL
from .table import parse_number
from .plausibility import LARGEST
from .wamit_common import MAX_MODE
from .textfile import head_lines
from .wamit_records import Block, HydroCoefficients


def _header_lines(path: str) -> tuple[int, str | None]:
    lines = head_lines(path, 4096)
    if not lines:
        return 0, None
    first = lines[0].split()
    try:
        parse_number(first[0]) if first else None
    except ValueError:
        return 1, lines[0].strip()
    return 0, None


def read_fast(path: str, column1: str, n_dof: int | None, require) -> HydroCoefficients | None:
    import pandas as pd

    # pandas' default float converter, as in the table reader (see ``table._fast_path``):
    # WAMIT prints 7 significant digits, which it converts exactly under pandas 2 and 3
    skip, header = _header_lines(path)
    try:
        frame = pd.read_csv(path, sep=r"\s+", header=None, skiprows=skip, names=range(5),
                            dtype=np.float64, engine="c", skip_blank_lines=False,
                            index_col=False)
    except Exception:           # the line-by-line reader gives the cause and the line
        return None
    data = frame.to_numpy(dtype=np.float64, copy=False)
    if len(data) == 0 or not (np.abs(data[:, :4]) <= LARGEST).all() \
            or (np.abs(data[:, 4]) > LARGEST).any():
        return None                # the line-by-line reader names the damaged value
    per, ii, jj, a, b = data.T
    # range-checked before the int64 cast: a mode index of 1e20 would overflow it
    if np.any(ii != np.round(ii)) or np.any(jj != np.round(jj)) or ii.min() < 1 or jj.min() < 1 \
            or max(ii.max(), jj.max()) > MAX_MODE or not np.isfinite(per).all():
        return None
    ii, jj = ii.astype(np.int64), jj.astype(np.int64)
    limit = per <= 0
    if np.any(np.isnan(b) & ~limit):
        return None                              # a period row without its damping
    n = n_dof or 6 * math.ceil(max(ii.max(), jj.max()) / 6)
    if ii.max() > n or jj.max() > n:
        return None
    lines = np.arange(skip + 1, skip + 1 + len(data))
    # WAMIT writes each period's rows together: work on the runs of equal PER, not on rows
    change = np.empty(len(per), bool)
    change[0], change[1:] = True, per[1:] != per[:-1]
    run_of = np.cumsum(change) - 1
    run_per = per[change]
    run_omega = np.array([0.0 if x < 0 else math.inf if x == 0 else
                          (2 * math.pi / x if column1 == "period" else x) for x in run_per])
    keys, run_block = np.unique(run_omega, return_inverse=True)
    block_of = run_block[run_of]
    nb = len(keys)
    flat = (block_of * n + (ii - 1)) * n + (jj - 1)
    if np.bincount(flat, minlength=nb * n * n).max() > 1:
        return None                              # a repeated entry: the slow path names it
    # every block in one (blocks, n, n) array, filled at once
    av, bv = np.zeros(nb * n * n), np.full(nb * n * n, np.nan)
    present, ln = np.zeros(nb * n * n, bool), np.zeros(nb * n * n, np.int64)
    av[flat], bv[flat], present[flat], ln[flat] = a, b, True, lines
    av, bv = av.reshape(nb, n, n), bv.reshape(nb, n, n)
    present, ln = present.reshape(nb, n, n), ln.reshape(nb, n, n)
    if not np.all(present[:, np.arange(n), np.arange(n)]):
        return None                              # a missing diagonal: named by the slow path
    blocks = []
    for k, w in enumerate(keys):
        written = bv[k][present[k]]
        with_b = not np.any(np.isnan(written))
        blocks.append(Block(float(w), av[k], np.where(present[k], bv[k], 0.0) if with_b
                            else None, present[k], ln[k]))
    rec = HydroCoefficients(path, "wamit-1", n, NONDIMENSIONAL, None, None, (),
                            column1=column1, header=header)._with_blocks(tuple(blocks))
    wanted = ("zero", "infinite") if require == "both" else (
        (require,) if isinstance(require, str) else tuple(require))
    if any(getattr(rec, w) is None for w in wanted):
        return None
    return rec
