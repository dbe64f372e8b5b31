"""The spec's added-mass section: sources put under the ownership rule, the merged matrix
and the totals recomputed, and nothing else touched.

``added_mass`` holds owned blocks (``sources.<name>``, ``experiments.<name>``) and numbers
derived from them (``DERIVED``: the mean matrix, its interval, checks, comparison, M_RB + M_A).
A re-merge replaces exactly the derived keys; owned blocks and any other key stay as they were
(an earlier version rebuilt the section from its sources and lost the experiments).
"""
from __future__ import annotations

import warnings

import numpy as np

from auvmodel.parsers.errors import AssumptionWarning, MatrixWarning

from auvmodel.pipeline.added_mass.sources import OWNER, AddedMassSource, merged_block
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.core.ownership import put_block
from auvmodel.pipeline.vehicle.matrix_checks import mass_check

DERIVED = ("matrix", "diagonal", "units", "convention", "margin", "checks", "comparison",
           "total_mass_matrix", "effective_inertia")


def remerge_added_mass(spec: dict, threshold: float = 0.01) -> None:
    """Recompute the derived keys of ``spec['added_mass']`` from its sources (in place)."""
    am = spec.get("added_mass")
    if not am or not am.get("sources"):
        return
    merged = merged_block(am["sources"], threshold)
    owned = {k: v for k, v in am.items() if k not in DERIVED}
    am.clear()
    am.update(merged)           # derived keys first, as the spec has always been laid out
    am.update(owned)
    refresh_totals(spec)


def refresh_totals(spec: dict) -> None:
    """M = M_RB + M_A and the effective inertia per DOF, when the spec has both blocks."""
    rb, am = spec.get("rigid_body"), spec.get("added_mass")
    if not rb or not am or rb.get("mass_matrix") is None or am.get("matrix") is None:
        return
    total = np.array(rb["mass_matrix"]) + np.array(am["matrix"])
    am["total_mass_matrix"] = total.tolist()
    am["effective_inertia"] = dict(zip(("surge", "sway", "heave", "roll", "pitch", "yaw"),
                                       np.diag(total).tolist()))


def update_spec(spec: dict | None, sources: list[AddedMassSource], command: str,
                threshold: float = 0.01, rho: float | None = None) -> dict:
    """A new spec with the sources in its added-mass section (owner per source), re-merged."""
    out = spec if spec is not None else specs.new_spec(rho=rho)
    record_moves(out, sources, created=spec is None)
    for s in sources:
        out = put_block(out, "added_mass", s.name, s.block, OWNER)
    remerge_added_mass(out, threshold)
    for n in (n for s in sources for n in s.notes):
        warnings.warn(n, AssumptionWarning, stacklevel=2)
    for s in sources:
        c = s.block["checks"]
        if c["symmetry"]["flagged"]:
            i, j = c["symmetry"]["worst_pair"]
            warnings.warn(f"added-mass source {s.name}: pair {i}-{j} is asymmetric by "
                          f"{c['symmetry']['worst_relative_percent']:.3g} %", MatrixWarning,
                          stacklevel=2)
        # the exporters' rule (matrix_checks.mass_check), with the spec's M_RB when known,
        # so this warning, the build gate and the export can never disagree
        m_rb = (out.get("rigid_body") or {}).get("mass_matrix")
        verdict = mass_check(s.matrix, None if m_rb is None else np.array(m_rb, float))
        if verdict.refused:
            warnings.warn(f"added-mass source {s.name} alone would be refused by a simulator "
                          f"export ({verdict.message})", MatrixWarning, stacklevel=2)
        elif verdict.semi_definite:
            warnings.warn(f"added-mass source {s.name} is only positive semi-definite "
                          f"({verdict.message}); exports keep it", MatrixWarning,
                          stacklevel=2)
    assumed = [f"added-mass source {s.name}: matrix about the file's origin (no --file-origin-at)"
               for s in sources if s.block["conventions"]["transfer"]["assumed"]]
    specs.record_command(out, command, assumed)
    return out


def record_moves(spec: dict, sources: list[AddedMassSource], created: bool) -> None:
    """Say in ``frame.reference_point`` which matrices were moved to it, from where.

    ``--file-origin-at r`` places the file's origin at r from the reference point and moves the
    matrix there (H(r)ᵀ·M·H(r)); the point is then the user's choice, not an assumption: a
    spec created by this command records it as given (named as every command names an
    unnamed point, :data:`spec.DEFAULT_REFERENCE_NAME`), an existing spec keeps its point
    and gains the record of the move."""
    moves = [{"source": s.name, "from": "the origin of the source's file",
              "file_origin_at": list(map(float, s.block["conventions"]["transfer"]["r"])),
              "rule": "H(r)^T M H(r)"}
             for s in sources
             if not s.block["conventions"]["transfer"].get("assumed", True)
             and s.block.get("format") != "primitives"]
    if not moves:
        return
    rp = spec.setdefault("frame", {}).setdefault("reference_point", {})
    if created:
        rp.update({"name": rp.get("name") or specs.DEFAULT_REFERENCE_NAME,
                   "position": [0.0, 0.0, 0.0], "assumed": False,
                   "note": "the point the added-mass matrices were moved to (--file-origin-at: "
                           "the file's origin at r from it)"})
    previous = [m for m in rp.get("moved") or [] if m["source"] not in {x["source"] for x in moves}]
    rp["moved"] = previous + moves
