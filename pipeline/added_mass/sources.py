"""The added-mass path: WAMIT, MCC or a mesh → Fossen-frame M_A at the spec's reference
point, checked and merged across sources (``stages/added_mass_spec.py`` writes the spec's
added-mass section).

Conventions: every matrix in the spec is positive added mass (M_A = −[X_u̇ …]) in Fossen body
axes (x forward, y starboard, z down) about ``frame.reference_point``, SI (kg, kg·m, kg·m²).
WAMIT's axes are z up: A' = T·A·T with T = diag(1, −1, −1, 1, −1, −1) when the geometry's x
points forward (``axes="x-aft"`` otherwise).  WAMIT's modes 4–6 are about the body-axis
origin: the matrix is moved to the reference point with M' = H(r)ᵀ·M·H(r), r the position of
the file's origin relative to the reference point (Fossen 2021 eq. 7.18), and r is recorded.
The control model uses the zero-frequency limit A(0) by default (manoeuvring convention).
"""
from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, field

import numpy as np

from auvmodel.parsers import registry
from auvmodel.parsers.errors import AuvModelError, ConventionError
from auvmodel.parsers.matrix import FOSSEN_BODY, WAMIT_ZUP, Matrix6
from auvmodel.parsers.plausibility import check_not_negative
from auvmodel.parsers.records import DOFS
from auvmodel.parsers.wamit_records import HydroCoefficients

from auvmodel.pipeline.vehicle import matrix_checks as mc
from auvmodel.pipeline.core.provenance import display_path
from auvmodel.pipeline.core.provenance import InputFile

OWNER = "added-mass"
AXES = ("x-forward", "x-aft", "fossen")
LIMIT_TOLERANCE = 0.01          # A(0) vs A(∞) diagonals: beyond 1 % the depth matters


@dataclass(frozen=True)
class AddedMassOptions:
    """Settings of ``added-mass`` (none is a result)."""
    rho: float | None = None
    length: float | None = None
    format: str | None = None
    units: str | None = None               # MCC: si | per-rho
    negative: bool = False                 # MCC: hydrodynamic-derivative form
    axes: str | None = None                # x-forward | x-aft (z-up files) | fossen
    limit: str = "zero"                    # zero | infinite
    period: float | None = None            # [s], instead of a limit
    column1: str = "period"
    bodies: int | None = None
    body: int = 1
    origin_at: tuple[float, float, float] | None = None   # file origin rel. to the ref. point
    symmetrize: bool = False
    pair_threshold: float = 0.01
    source: str | None = None
    out: str | None = None                 # WAMIT .out of the run (rho, ULEN, bodies)
    gdf: str | None = None                 # WAMIT geometry (ULEN)


@dataclass(frozen=True, eq=False)
class AddedMassSource:
    name: str
    matrix: np.ndarray                     # 6×6, Fossen, reference point, SI, positive
    block: dict
    notes: tuple[str, ...] = field(default_factory=tuple)


def _body_block(values: np.ndarray, body: int, path: str) -> np.ndarray:
    n = values.shape[0] // 6
    if not 1 <= body <= n:
        raise ConventionError(f"body {body} asked for, the file has {n}", path,
                              hint=f"--body 1..{n}")
    k = 6 * (body - 1)
    return np.array(values[k:k + 6, k:k + 6], float)


#: the command line's letters for the axes names used here
AXES_LETTERS = {"fossen": "FRD", "x-forward": "FLU", "x-aft": "BRU"}


def _axes_for(frame: str, opts: AddedMassOptions, path: str) -> str:
    if frame == FOSSEN_BODY:
        if opts.axes not in (None, "fossen"):
            raise ConventionError(f"the file is in Fossen axes (FRD) but --axes says "
                                  f"{AXES_LETTERS.get(opts.axes, opts.axes)}", path)
        return "fossen"
    if frame == WAMIT_ZUP:
        if opts.axes == "fossen":
            raise ConventionError("a WAMIT file is in z-up axes, not Fossen's", path,
                                  hint="use --axes FLU or BRU for it (add MCC "
                                       "files of another frame in a second command)")
        return opts.axes or "x-forward"
    if opts.axes is None:
        raise ConventionError("the file does not say which axes its matrix is in", path,
                              hint="state them with --axes FRD | FLU | BRU (Fossen's; "
                                   "x forward, z up, as WAMIT; x aft, z up)")
    return opts.axes


def _to_spec_frame(a: np.ndarray, axes: str, origin_at) -> tuple[np.ndarray, dict]:
    conv = {"axes": axes}
    if axes != "fossen":
        a = mc.to_fossen(a, axes)
        conv["axes_conversion"] = ("T A T, T = diag(" + ", ".join(
            f"{x:g}" for x in np.diag(mc.T_WAMIT_TO_FOSSEN if axes == "x-forward"
                                      else mc.T_WAMIT_XAFT_TO_FOSSEN)) + ")")
    if origin_at is not None and np.any(np.asarray(origin_at) != 0):
        a = mc.transfer(a, origin_at)
        conv["transfer"] = {"r": list(map(float, origin_at)), "assumed": False,
                            "rule": "H(r)^T M H(r), r = file origin relative to the "
                                    "reference point (Fossen 2021 eq. 7.18)"}
    else:
        conv["transfer"] = {"r": [0.0, 0.0, 0.0], "assumed": origin_at is None,
                            "rule": "none: the matrix is about the file's origin"}
    return a, conv


def checks_block(a: np.ndarray, threshold: float) -> dict:
    sym = mc.symmetry(a, threshold)
    pd = mc.definiteness(a)
    _, dropped = mc.diagonal_simplification(a)
    return {"symmetry": {"worst_pair": list(sym.worst_pair),
                         "worst_relative_percent": 100 * sym.worst_relative,
                         "threshold_percent": 100 * threshold, "flagged": sym.flagged,
                         "measure": "|a_ij - a_ji| / sqrt(|a_ii a_jj|), or / ||M||_F where "
                                    "a_ii or a_jj is negligible (below 1e-3 of the largest "
                                    "diagonal entry of its kind)"},
            "positive_definite": pd.positive_definite,
            # the verdict with the tolerance of matrix_checks.mass_check (exports' rule)
            "definiteness": mc.classify(a)[0], "definiteness_rtol": mc.PD_RTOL,
            "eigenvalues_of_symmetric_part": pd.eigenvalues.tolist(),
            "diagonal_simplification": dropped}


def _limits_note(coef: HydroCoefficients, body: int, path: str) -> tuple[dict, list[str]]:
    if coef.zero is None or coef.infinite is None:
        return {}, []
    a0 = np.diag(_body_block(coef.zero.a, body, path))
    ai = np.diag(_body_block(coef.infinite.a, body, path))
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(a0 != 0, np.abs(ai - a0) / np.abs(a0), 0.0)
    worst = float(np.max(rel))
    notes = []
    if worst > LIMIT_TOLERANCE:
        notes.append(f"{path}: the diagonals of A(0) and A(inf) differ by up to "
                     f"{100 * worst:.3g} %: the body is near the free surface and its depth "
                     "matters")
    return {"zero_vs_infinite_max_percent": 100 * worst}, notes


def source_from_file(path: str, opts: AddedMassOptions) -> AddedMassSource:
    """One panel-code or MCC file → its matrix in the spec's frame, checked."""
    fmt = registry.get_format(opts.format) if opts.format else registry.detect(
        path, ("added-mass",))
    notes: list[str] = []
    extra: dict = {}
    if fmt.name == "wamit-1":
        coef = fmt.reader(path, rho=opts.rho, length=opts.length, column1=opts.column1,
                          bodies=opts.bodies, out=opts.out, gdf=opts.gdf,
                          require=() if opts.period else (opts.limit,))
        at = (2 * math.pi / opts.period) if opts.period else opts.limit
        matrix6: Matrix6 = coef.added_mass(at)
        extra, notes = _limits_note(coef, opts.body, path)
        axes = _axes_for(matrix6.frame, opts, path)
        for label, blk in (("zero", coef.zero), ("infinite", coef.infinite)):
            if blk is not None:          # both limits are kept, in the spec's frame
                extra.setdefault("limits", {})[label] = _to_spec_frame(
                    _body_block(blk.a, opts.body, path), axes, opts.origin_at)[0].tolist()
        extra.update({"rho": coef.rho, "length": coef.length,
                      "limit": opts.limit if not opts.period else None,
                      "period": opts.period})
    elif fmt.name == "mcc":
        matrix6 = fmt.reader(path, units=opts.units, negative=opts.negative, rho=opts.rho,
                             bodies=opts.bodies)
        extra = {"rho": opts.rho, "sign_in_file": matrix6.sign_in_file}
    else:
        raise AuvModelError(f"format '{fmt.name}' holds no added-mass matrix", path)
    raw = _body_block(matrix6.values, opts.body, path)
    for k in range(6):            # a diagonal added mass below zero is not a deep hull's
        check_not_negative(raw[k, k], f"{opts.source or os.path.splitext(os.path.basename(path))[0]} "
                           f"A{k + 1}{k + 1} ({DOFS[k]})", path,
                           hint="check the file's sign convention (MCC derivative form: "
                                "--negative), the frequency used (a hull near the free "
                                "surface can have negative values at some periods)")
    axes = _axes_for(matrix6.frame, opts, path)
    a, conv = _to_spec_frame(raw, axes, opts.origin_at)
    discarded = None
    if opts.symmetrize:
        a, discarded = mc.symmetrize(a)
    checks = checks_block(a, opts.pair_threshold)
    name = opts.source or os.path.splitext(os.path.basename(path))[0]
    block = {"kind": "panel-code" if fmt.name == "wamit-1" else "matrix", "format": fmt.name,
             "matrix": a.tolist(), "body": opts.body, **extra, "conventions": conv,
             "checks": checks,
             "inputs": [{"path": display_path(path), "sha256": InputFile.of(path, "").sha256,
                         "read_as": fmt.name}]}
    if discarded is not None:
        block["symmetrized"] = {"discarded_relative": discarded}
    return AddedMassSource(name, a, block, tuple(notes))


def _stacked(sources: dict[str, dict]) -> np.ndarray:
    """The sources' matrices, NaN where a source informs no value: a source with
    ``entries`` (1-based pairs, e.g. one PMM run's heave-heave term) informs only those."""
    mats = []
    for s in sources.values():
        m = np.array(s["matrix"], float)
        if s.get("entries") is not None:
            mask = np.zeros((6, 6), bool)
            for i, j in s["entries"]:
                mask[i - 1, j - 1] = True
            m = np.where(mask, m, np.nan)
        mats.append(m)
    return np.array(mats)


def merged_block(sources: dict[str, dict], threshold: float) -> dict:
    """The spec's merged matrix (mean of the sources per entry), the per-entry interval,
    the checks.  An entry no source informs is zero."""
    mats = _stacked(sources)
    informed = ~np.all(np.isnan(mats), axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)      # all-NaN entries → 0 below
        mean = np.where(informed, np.nanmean(mats, axis=0), 0.0)
        # a source's stated uncertainty (± percent of each entry) widens the span
        pct = np.array([float(s.get("uncertainty_percent") or 0.0)
                        for s in sources.values()])[:, None, None] / 100.0
        low = np.where(informed, np.nanmin(mats - pct * np.abs(mats), axis=0), 0.0)
        high = np.where(informed, np.nanmax(mats + pct * np.abs(mats), axis=0), 0.0)
    out = {"matrix": mean.tolist(), "diagonal": np.diag(mean).tolist(),
           "units": {"translational": "kg", "mixed": "kg m", "rotational": "kg m^2"},
           "convention": "positive M_A = -[X_udot ...], Fossen body axes at "
                         "frame.reference_point",
           "margin": {"interval_low": low.tolist(),
                      "interval_high": high.tolist(), "n_sources": len(mats),
                      "method": "matrix = mean of the sources; interval = their span per "
                                "entry, each source widened by its stated "
                                "uncertainty_percent"},
           "checks": checks_block(mean, threshold)}
    full = [n for n, s in sources.items() if s.get("entries") is None]
    if len(full) >= 2:
        out["comparison"] = mc.compare(np.array(sources[full[0]]["matrix"]),
                                       np.array(sources[full[1]]["matrix"]), (full[0], full[1]))
    return out
