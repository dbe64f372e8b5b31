"""``build``: a vehicle manifest → the spec, its plots, exports and a report, in one run."""
from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path


from auvmodel.parsers.errors import AuvModelError

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.stages import damping_merge
from auvmodel.pipeline.core.atomic import write_atomic
from auvmodel.pipeline.build.manifest import Manifest, read_manifest
from auvmodel.pipeline.build.manifest_schema import AM_FILE

AM_KEYS = set(AM_FILE.allowed) - {"file"}      # a file source's AddedMassOptions


@dataclass(frozen=True)
class BuildResult:
    spec_path: str
    report_path: str
    files: tuple[str, ...]
    gates: tuple[dict, ...]
    warnings: tuple[str, ...] = field(default_factory=tuple)

    @property
    def gates_passed(self) -> bool:
        return all(g["passed"] for g in self.gates)


def _rigid_body(m: Manifest, spec: dict, command: str) -> dict:
    from auvmodel.pipeline.stages.rigid_body import put_rigid_body
    rb = m.data.get("rigid_body")
    if not rb:
        return spec
    spec_f = m.data.get("fluid") or {}
    with m.stage("rigid_body"):
        return put_rigid_body(
            spec, command, rho=None if spec["fluid"].get("rho") else spec_f.get("rho"),
            g=None if spec["fluid"].get("g") else spec_f.get("g"),
            mass=rb["mass"], r_g=rb.get("cg", [0.0, 0.0, 0.0]),
            moments=rb["inertia"], products=rb.get("products", [0.0, 0.0, 0.0]),
            products_sign=rb.get("products_sign", "fossen"),
            about=rb.get("about", "cg"), volume=rb.get("volume"), r_b=rb.get("cb"))


def _added_mass(m: Manifest, spec: dict, command: str) -> dict:
    from auvmodel.pipeline.added_mass.sources import AddedMassOptions, source_from_file
    from auvmodel.pipeline.stages.added_mass_spec import update_spec
    from auvmodel.pipeline.stages.added_mass import primitives_source
    sources = []
    for i, item in enumerate(m.data.get("added_mass") or []):
        opts = {k: v for k, v in item.items() if k in AM_KEYS}
        if "origin_at" in opts:
            opts["origin_at"] = tuple(opts["origin_at"])
        if "out" in opts:
            opts["out"] = m.file(opts["out"], "added_mass", i, "out")
        with m.stage("added_mass", i):
            if "primitives" in item:
                sources.append(primitives_source(m.file(item["primitives"], "added_mass", i),
                                                 item.get("source"), 0.01))
            elif "mesh" in item:            # the source's rho, else the manifest's fluid
                from auvmodel.pipeline.added_mass.mesh_source import source_from_mesh
                rho = item.get("rho", (m.data.get("fluid") or {}).get("rho"))
                mesh_opts = AddedMassOptions(rho=rho, origin_at=opts.get("origin_at"),
                                             source=item.get("source"))
                sources.append(source_from_mesh(m.file(item["mesh"], "added_mass", i),
                                                mesh_opts, item.get("mesh_units"),
                                                item.get("mesh_axes", "x-forward"),
                                                item.get("symmetry", "detect")))
            else:
                sources.append(source_from_file(m.file(item["file"], "added_mass", i, "file"),
                                                AddedMassOptions(**opts)))
    with m.stage("added_mass"):
        return update_spec(spec, sources, command) if sources else spec


def _damping(m: Manifest, spec: dict, command: str) -> dict:
    from auvmodel.pipeline.stages.fit_damping import FitDampingOptions, fit_damping
    weights: dict[str, dict[str, float]] = {}
    for i, item in enumerate(m.data.get("damping") or []):
        if "pool" in item:
            from auvmodel.pipeline.stages.experiment_pool import experiment_pool
            table = item.get("thrust_table")
            with m.stage("damping", i):
                spec, results = experiment_pool(
                    m.file(item["pool"], "damping", i, "pool"),
                    None if table is None else m.file(table, "damping", i, "thrust_table"),
                    spec, command, item.get("source", "pool"), item.get("model", "both"),
                    bool(item.get("deduction", False)), bool(item.get("transient", False)),
                    item.get("inertia") or {}, float(item.get("tether_quadratic", 0.0)),
                    rho=item.get("rho"))
            if "weight" in item:
                for r in results:
                    weights.setdefault(r.dof, {})[r.name] = float(item["weight"])
            continue
        conv = {k: item.get(k) for k in ("velocity", "force", "axes", "moment_point")}
        opts = FitDampingOptions(dof=item.get("dof"), source=item.get("source"),
                                 format=item.get("format"), units=item.get("units"),
                                 column=item.get("column"), model=item.get("model", "both"),
                                 conventions=conv, rho=item.get("rho"), kind=item.get("kind"),
                                 x_kind=item.get("x_kind"))
        with m.stage("damping", i):
            spec, results = fit_damping([m.file(item["file"], "damping", i, "file")], opts,
                                        spec, command)
        if "weight" in item:
            for r in results:
                weights.setdefault(r.dof, {})[r.name] = float(item["weight"])
    for dof, w in weights.items():
        with m.stage("damping"):
            damping_merge.remerge(spec, dof, w)
    for dof, o in ((m.data.get("overrides") or {}).get("damping") or {}).items():
        if dof not in spec["damping"]:
            raise m.doc.error(f"override for {dof}, which has no damping source",
                              "overrides", "damping", dof)
        with m.stage("overrides", "damping", dof):
            damping_merge.put_override(spec, dof, o["linear"], o["quadratic"],
                                       str(o.get("reason", "manifest")),
                                       f"{m.path}:{m.line('overrides', 'damping', dof)}")
        specs.record_command(spec, command, [f"damping.{dof} nominal overridden by the "
                                             f"manifest: {o.get('reason', '')}"])
    return spec


def _compensator(m: Manifest, spec: dict, command: str) -> dict:
    from auvmodel.pipeline.stages.compensate import compensate
    c = m.data.get("compensator")
    if not c:
        return spec
    coeffs = c.get("model_coeffs")
    with m.stage("compensator"):
        spec, _ = compensate(spec, c["dof"], tuple(c["range"]), c.get("target_linear"),
                             c.get("target_margin"), None, c.get("model"),
                             None if coeffs is None else tuple(coeffs), c.get("limit"),
                             c.get("x0", 0.0), not c.get("warn_limits", False), command,
                             c.get("use_intervals", True))
    return spec


def evaluate_gates(spec: dict, gates: dict) -> list[dict]:
    out = []
    if "max_margin_percent" in gates:
        limit = float(gates["max_margin_percent"])
        for dof, e in spec.get("damping", {}).items():
            pct = ((e.get("margin") or {}).get("quadratic") or {}).get("percent")
            out.append({"name": f"margin {dof}", "passed": pct is None or pct <= limit,
                        "detail": f"quadratic margin {pct if pct is None else round(pct, 3)} % "
                                  f"(limit {limit:g} %)"})
    if "max_rmse" in gates:
        limit = float(gates["max_rmse"])
        for dof, e in spec.get("damping", {}).items():
            for name, src in e["sources"].items():
                for key, d in (src.get("directions") or {}).items():
                    rmse = d.get("rmse")
                    if rmse is not None:
                        out.append({"name": f"rmse {dof}/{name}/{key}", "passed": rmse <= limit,
                                    "detail": f"{rmse:.4g} (limit {limit:g})"})
    for dof, (lo, hi) in (gates.get("operating_range") or {}).items():
        fitted = ((spec.get("damping", {}).get(dof) or {}).get("margin") or {}).get("speed_range")
        ok = fitted is not None and abs(lo) <= fitted[1] and abs(hi) <= fitted[1]
        out.append({"name": f"operating range {dof}", "passed": ok,
                    "detail": f"[{lo:g}, {hi:g}] against the fitted |v| <= "
                              f"{'none' if fitted is None else f'{fitted[1]:g}'}"})
    if gates.get("positive_definite") and spec.get("added_mass", {}).get("checks"):
        ok = spec["added_mass"]["checks"]["positive_definite"]
        out.append({"name": "added mass positive definite", "passed": bool(ok),
                    "detail": "smallest eigenvalue "
                              f"{spec['added_mass']['checks']['eigenvalues_of_symmetric_part'][0]:.4g}"})
    return out


def build(manifest_path: str, outdir: str, command: str) -> BuildResult:
    m = read_manifest(manifest_path)
    fluid = m.data.get("fluid") or {}
    rp = m.data.get("reference_point")
    ref = None if rp is None else {"name": rp.get("name", "CO"),
                                   "position": list(map(float, rp.get("position", [0, 0, 0]))),
                                   "assumed": False, "note": f"from {m.path}"}
    spec = specs.new_spec(m.name, fluid.get("rho"), fluid.get("g"), ref)
    caught = []
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        spec = _rigid_body(m, spec, command)
        spec = _added_mass(m, spec, command)
        spec = _damping(m, spec, command)
        spec = _compensator(m, spec, command)
    caught = [str(w.message) for w in record]
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    spec_path = out / f"{_slug(m.name)}.yaml"
    for i, kind in enumerate(m.data.get("exports") or []):
        from auvmodel.pipeline.exports.common import export
        suffix = {"gz-sim": ".sdf", "uuv": "_uuv.urdf.xacro", "mss-mat": ".mat",
                  "json": ".json"}[kind]
        path = out / f"{_slug(m.name)}{suffix}"
        with m.stage("exports", i):
            export(spec, kind, str(path))
        files.append(str(path))
    plots = []
    if spec.get("damping") and m.data.get("plots", True):
        try:
            from auvmodel.pipeline.damping.plot import plot_damping
            png = out / f"{_slug(m.name)}_damping.png"
            plot_damping(spec, png)
            plots.append(str(png))
        except AuvModelError as exc:         # no matplotlib: the report says so
            caught.append(str(exc))
    gates = evaluate_gates(spec, m.data.get("gates") or {})
    write_atomic(spec_path, specs.dump(spec))
    report = out / f"{_slug(m.name)}_report.md"
    write_atomic(report, markdown_report(spec, gates, plots, caught, m))
    return BuildResult(str(spec_path), str(report), tuple(files + plots), tuple(gates),
                       tuple(caught))


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name).strip("_") or "vehicle"


def markdown_report(spec: dict, gates, plots, notes, m: Manifest) -> str:
    lines = [f"# {m.name}: vehicle model", "",
             f"Built from `{os.path.relpath(m.path)}` by `{spec['tool']['name']} "
             f"{spec['tool']['version']}`. Fossen body axes (x forward, y starboard, z down) at "
             f"{spec['frame']['reference_point']['name']}; SI units; damping as positive D "
             "entries, tau = -(D_L + D_Q|nu|) nu.", "", "## Damping", "",
             "| DOF | linear | quadratic | linear margin | quadratic margin | sources |",
             "|---|---|---|---|---|---|"]
    for dof, e in spec.get("damping", {}).items():
        nom, mg = e["nominal"], e.get("margin") or {}
        def pct(term):
            p = (mg.get(term) or {}).get("percent")
            return "-" if p is None else f"{p:.3g} %"
        over = " (override)" if e.get("override") else ""
        lines.append(f"| {dof} | {nom['linear']:.5g}{over} | {nom['quadratic']:.5g}{over} | "
                     f"{pct('linear')} | {pct('quadratic')} | {', '.join(e['sources'])} |")
    am = spec.get("added_mass")
    if am and am.get("matrix") is not None:
        c = am["checks"]
        lines += ["", "## Added mass", "",
                  "Diagonal: " + ", ".join(f"{v:.5g}" for v in am["diagonal"]) + ".",
                  f"Positive definite: {'yes' if c['positive_definite'] else 'NO'}; worst "
                  f"asymmetric pair {c['symmetry']['worst_pair']} "
                  f"({c['symmetry']['worst_relative_percent']:.3g} %).",
                  "Sources: " + ", ".join(am["sources"]) + "."]
    for dof, c in (spec.get("compensator") or {}).items():
        lines += ["", f"## Compensator ({dof})", "",
                  f"D_LA = {c['d_la']:.4g}, delta in [{c['delta']['range'][0]:.4g}, "
                  f"{c['delta']['range'][1]:.4g}], margin "
                  f"{c['margins']['compensated']['percent']:.3g} % (recentred "
                  f"{c['margins']['recentred']['percent']:.3g} %)."]
    if gates:
        lines += ["", "## Quality gates", "", "| gate | result | detail |", "|---|---|---|"]
        lines += [f"| {g['name']} | {'pass' if g['passed'] else 'FAIL'} | {g['detail']} |"
                  for g in gates]
    if plots:
        lines += ["", "## Plots", ""] + [f"![{Path(p).stem}]({Path(p).name})" for p in plots]
    if notes:
        lines += ["", "## Warnings", ""] + [f"* {n}" for n in dict.fromkeys(notes)]
    return "\n".join(lines) + "\n"


__all__ = ["build", "BuildResult", "evaluate_gates"]


def build_job(manifest: str, outdir: str) -> dict:
    """One batch job: build a manifest; the summary carries its gates (pipeline/build/batch.py)."""
    result = build(manifest, outdir, f"auvmodel batch ({manifest})")
    return {"spec": result.spec_path, "report": result.report_path,
            "gates": [dict(g) for g in result.gates]}
