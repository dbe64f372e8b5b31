"""The spec's coupling damping (``damping_matrix``): sources put under the ownership rule and
merged into the off-diagonal D_L and D_Q that ``simulate``, ``linearize`` and the exporters use.

Convention: positive D entries, τ_damp = −(D_L ν + D_Q(|ν|∘ν)), D_Q(i, j) multiplying
|ν_j|ν_j; Fossen body axes at the reference point; only i ≠ j (a DOF's own damping is the
merge of ``damping.<dof>``).  A source informs the entries it lists in ``entries`` (1-based
[row, column] pairs, per term), or its non-zero ones; the merged entry is the mean of the
sources that inform it, zero where none does.

Writers: ``cfd steady --into`` (cross derivatives: Y_r = −D_L(sway, yaw), Y_r|r| =
−D_Q(sway, yaw)), the manifest's ``damping_matrix`` list, ``import``.
"""
from __future__ import annotations

import numpy as np

from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.core.ownership import put_block

CONVENTION = ("tau = -(D_L nu + D_Q (|nu| nu)); positive D entries; D_Q(i, j) multiplies "
              "|nu_j| nu_j; off-diagonal only (the diagonal is damping.<dof>)")
TERMS = ("linear", "quadratic")
_LETTER = dict(zip("uvwpqr", DOFS))


def _informed(src: dict, term: str) -> np.ndarray:
    m = src.get(term)
    if m is None:
        return np.zeros((6, 6), bool)
    entries = (src.get("entries") or {}).get(term)
    if entries is None:
        return np.asarray(m, float) != 0
    mask = np.zeros((6, 6), bool)
    for i, j in entries:
        mask[int(i) - 1, int(j) - 1] = True
    return mask


def remerge_coupling(spec: dict) -> None:
    """Recompute ``damping_matrix.linear`` / ``quadratic`` from its sources (in place)."""
    block = spec.get("damping_matrix")
    if not block or not block.get("sources"):
        return
    for term in TERMS:
        total, count = np.zeros((6, 6)), np.zeros((6, 6))
        for src in block["sources"].values():
            mask = _informed(src, term)
            if mask.any():
                total += np.where(mask, np.asarray(src[term], float), 0.0)
                count += mask
        block[term] = np.where(count > 0, total / np.maximum(count, 1), 0.0).tolist()
    block["convention"] = CONVENTION
    block["units"] = {"linear": "N s/m, N s/rad, N m s/m, N m s/rad",
                      "quadratic": "N s^2/m^2 ... N m s^2/rad^2 (by row and column)"}


def put_coupling(spec: dict, name: str, linear=None, quadratic=None, owner: str = "",
                 kind: str = "cfd", extra: dict | None = None) -> dict:
    """A new spec with one coupling source (``put_block``) and the coupling re-merged."""
    block = {"kind": kind, **(extra or {})}
    for term, m in (("linear", linear), ("quadratic", quadratic)):
        if m is not None:
            m = np.asarray(m, float)
            if np.any(np.diag(m) != 0):
                raise AuvModelError(f"coupling source '{name}' has a diagonal {term} term",
                                    hint="a DOF's own damping is a damping source of that "
                                         "DOF (fit-damping, cfd pmm --into)")
            block[term] = m.tolist()
    out = put_block(spec, "damping_matrix", name, block, owner)
    remerge_coupling(out)
    return out


def from_entries(items: list[dict]) -> tuple[np.ndarray, np.ndarray, dict]:
    """The manifest's ``damping_matrix`` list ({force, velocity, linear, quadratic}) as
    matrices and the entries each informs."""
    lin, quad = np.zeros((6, 6)), np.zeros((6, 6))
    entries: dict[str, list] = {"linear": [], "quadratic": []}
    for item in items:
        i, j = DOFS.index(item["force"]), DOFS.index(item["velocity"])
        if i == j:
            raise AuvModelError(f"damping_matrix entry {item['force']}-{item['velocity']} "
                                "is a diagonal term", hint="give it as a damping source or "
                                "an override of that DOF")
        for term, m in (("linear", lin), ("quadratic", quad)):
            if item.get(term) is not None:
                m[i, j] = float(item[term])
                entries[term].append([i + 1, j + 1])
    return lin, quad, entries


def from_steady(block: dict) -> tuple[np.ndarray, np.ndarray, dict, list[str]]:
    """Coupling terms of a ``cfd steady`` result: a term of one velocity factor x_j ≠ the
    force's DOF is −D_L(i, j); 'x|x|' with x_j ≠ i is −D_Q(i, j).  Everything else (the
    force's own DOF, products of two velocities, constants) is listed as not written."""
    i = DOFS.index(block["force"]["dof"])
    lin, quad = np.zeros((6, 6)), np.zeros((6, 6))
    entries: dict[str, list] = {"linear": [], "quadratic": []}
    skipped = []
    for name, c in block["coefficients"].items():
        term = name.split("_", 1)[1] if "_" in name else name
        j = None
        if len(term) == 1 and term in _LETTER:
            j, m, t = DOFS.index(_LETTER[term]), lin, "linear"
        elif len(term) == 4 and term[0] in _LETTER and term[1:] == f"|{term[0]}|":
            j, m, t = DOFS.index(_LETTER[term[0]]), quad, "quadratic"
        if j is None or j == i:
            why = (f"the DOF itself: a damping source of {DOFS[i]}" if j == i
                   else "not a D_L or D_Q coupling term")
            skipped.append(f"{name} ({why})")
            continue
        m[i, j] = -float(c["value"])           # SNAME derivative → positive D entry
        entries[t].append([i + 1, j + 1])
    return lin, quad, entries, skipped


def put_steady_coupling(spec: dict | None, block: dict, name: str, command: str) -> dict:
    """``cfd steady --into SPEC``: the result's coupling terms as a source (owner
    ``cfd steady``); the terms it cannot hold are warned about, none silently dropped."""
    import warnings

    from auvmodel.parsers.errors import AssumptionWarning

    from auvmodel.pipeline.core import spec as specs
    lin, quad, entries, skipped = from_steady(block)
    if not entries["linear"] and not entries["quadratic"]:
        raise AuvModelError("the fit has no coupling term to write",
                            hint="a coupling term is one velocity factor of another DOF "
                                 "('r' in a sway force) or its x|x| form ('r|r|')")
    for s in skipped:
        warnings.warn(f"cfd steady --into: {s} not written into damping_matrix",
                      AssumptionWarning, stacklevel=2)
    out = spec if spec is not None else specs.new_spec()
    out = put_coupling(out, name, lin if entries["linear"] else None,
                       quad if entries["quadratic"] else None, "cfd steady", "cfd",
                       {"entries": {k: v for k, v in entries.items() if v},
                        "inputs": [{"path": p["file"], "sha256": p["sha256"],
                                    "read_as": p["read_as"]} for p in block["provenance"]],
                        "not_written": skipped})
    specs.record_command(out, command, [])
    return out
