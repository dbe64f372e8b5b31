"""``added-mass``: options → sources (files and/or a mesh) → the spec, and a report."""
from __future__ import annotations

import numpy as np

from auvmodel.parsers.errors import AuvModelError
from auvmodel.parsers.plausibility import check_density
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.added_mass.sources import AddedMassOptions, source_from_file
from auvmodel.pipeline.stages.added_mass_spec import update_spec


def _line_of_key(path: str, key: str) -> int | None:
    """The line of a top-level ``key:`` of a small YAML file, for a message."""
    from auvmodel.parsers.textfile import read_text
    for number, line in enumerate(read_text(path).splitlines(), start=1):
        if line.startswith(f"{key}:"):
            return number
    return None


def primitives_source(path: str, name: str | None, threshold: float,
                      rho: float | None = None):
    """A first-guess source from primitive shapes (parts placed about the reference point).

    ``rho``: the spec's density (``--rho`` or the spec's fluid).  When the shapes file says
    another, the matrix is scaled by ρ/ρ_file — every entry of a primitive is ρ times a
    geometric factor, so this is exact — and the scaling is recorded and reported (the rule
    ``merge`` applies to damping sources computed at another density)."""
    from auvmodel.pipeline.added_mass.sources import AddedMassSource, checks_block
    from auvmodel.pipeline.core.provenance import display_path
    from auvmodel.pipeline.added_mass.primitives import primitives_added_mass
    from auvmodel.pipeline.core.provenance import InputFile
    est = primitives_added_mass(path)
    check_density(est.rho, "rho", path, _line_of_key(path, "rho"))   # the shapes file's
    notes = list(est.assumptions)
    scaled = None
    if rho is not None and not np.isclose(rho, est.rho, rtol=1e-12, atol=0.0):
        scaled = {"rho_file": est.rho, "rho": float(rho), "factor": float(rho / est.rho),
                  "note": f"M_A scaled by rho/rho_file = {rho:g}/{est.rho:g} "
                          f"(the file's rho at line {_line_of_key(path, 'rho')})"}
        est = est.at_density(rho)
        notes.append(f"added-mass source {name or 'primitives'}: {path} says rho = "
                     f"{scaled['rho_file']:g} kg/m^3, the spec {rho:g}: {scaled['note']}")
    block = dict(est.as_block())
    if scaled is not None:
        block["density_scaling"] = scaled
    block.update({"format": "primitives", "matrix": est.matrix.tolist(),
                  "conventions": {"axes": "fossen", "transfer": {
                      "r": [0.0, 0.0, 0.0], "assumed": False,
                      "rule": "each part moved to the reference point with H(r)^T A H(r)"}},
                  "checks": checks_block(est.matrix, threshold),
                  "inputs": [{"path": display_path(path), "sha256": InputFile.of(path, "").sha256,
                              "read_as": "primitives"}]})
    return AddedMassSource(name or "primitives", est.matrix, block, tuple(notes))


def run_added_mass(files: list[str], mesh: str | None, spec: dict | None, command: str,
                   mesh_units=None, mesh_axes="x-forward", symmetry="detect",
                   write_wamit=None, progress=None, primitives=None,
                   **options) -> tuple[dict, str]:
    opts = AddedMassOptions(**options)
    if not files and not mesh and not primitives:
        raise AuvModelError("no added-mass source",
                            hint="give WAMIT/MCC files, --mesh or --primitives")
    if opts.source and len(files) + bool(mesh) + bool(primitives) > 1:
        raise AuvModelError("--source names one source; give one input with it")
    if spec is not None and opts.rho is not None and spec["fluid"].get("rho") not in (
            None, opts.rho):
        raise AuvModelError(f"--rho {opts.rho:g} disagrees with the spec's rho = "
                            f"{spec['fluid']['rho']:g} kg/m^3",
                            hint="drop --rho (the spec's is used) or start a new spec")
    if spec is not None and opts.rho is None:
        opts = AddedMassOptions(**{**options, "rho": spec["fluid"].get("rho")})
    sources = [source_from_file(f, opts) for f in files]
    if mesh:
        from auvmodel.pipeline.added_mass.mesh_source import source_from_mesh
        sources.append(source_from_mesh(mesh, opts, mesh_units, mesh_axes, symmetry,
                                        write_wamit, progress))
    if primitives:
        sources.append(primitives_source(primitives, opts.source, opts.pair_threshold,
                                         opts.rho))
    names = [s.name for s in sources]
    if len(set(names)) != len(names):
        raise AuvModelError(f"two inputs give the source name {names}",
                            hint="rename the files or use --source with one input")
    spec = update_spec(spec, sources, command, opts.pair_threshold, opts.rho)
    return spec, report(spec["added_mass"])


def report(block: dict) -> str:
    lines = []
    for name, src in block["sources"].items():
        if "checks" not in src:          # a partial source (one PMM term): nothing to check
            lines.append(f"{name} ({src.get('kind')}): entries {src.get('entries')}")
            continue
        c = src["checks"]
        sym = c["symmetry"]
        lines.append(f"{name} ({src['format']}): diagonal "
                     + ", ".join(f"{d} {v:.5g}" for d, v in zip(DOFS, np.diag(src['matrix']))))
        lines.append(f"  symmetry: worst pair {sym['worst_pair'][0]}-{sym['worst_pair'][1]} "
                     f"{sym['worst_relative_percent']:.3g} %"
                     + (" (flagged)" if sym["flagged"] else ""))
        eig = c["eigenvalues_of_symmetric_part"]
        lines.append(f"  positive definite: {'yes' if c['positive_definite'] else 'NO'} "
                     f"(smallest eigenvalue of the symmetric part {eig[0]:.4g})")
        if src.get("density_scaling"):
            ds = src["density_scaling"]
            lines.append(f"  density: {ds['note']}")
        transfer = (src.get("conventions") or {}).get("transfer") or {}
        if src.get("format") != "primitives" and transfer.get("r") is not None:
            lines.append("  reference point: " + (
                "about the file's origin (assumed: no --file-origin-at)" if transfer.get("assumed")
                else "moved from the file's origin at r = [" + ", ".join(
                    f"{x:.6g}" for x in transfer["r"]) + "] m (H(r)^T M H(r))"))
        if "zero_vs_infinite_max_percent" in src:
            lines.append(f"  A(0) vs A(inf): diagonals differ by up to "
                         f"{src['zero_vs_infinite_max_percent']:.3g} %")
    if "comparison" in block:
        cmp = block["comparison"]
        zeros = cmp.get("diagonal_zero_entries") or {}
        lines.append(f"{cmp['other']} vs {cmp['reference']}: diagonal " + ", ".join(
            f"{d} {p:+.3g} %" if p is not None else
            f"{d} {zeros[d]['absolute_difference']:+.4g} (absolute: zero in "
            f"{' and '.join(zeros[d]['zero_in'])})"
            for d, p in cmp["diagonal_percent"].items()))
    m = block["checks"]
    lines.append(f"merged ({block['margin']['n_sources']} source(s)): positive definite "
                 f"{'yes' if m['positive_definite'] else 'NO'}")
    return "\n".join(lines) + "\n"
