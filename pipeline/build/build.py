"""``build``: a vehicle manifest → the spec, its plots, exports and a report, in one run."""
from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path


from auvmodel.parsers.plausibility import allowing
from auvmodel.parsers.errors import AuvModelError

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.core.progress import Reporter, Task
from auvmodel.pipeline.stages import damping_merge
from auvmodel.pipeline.core.atomic import write_atomic
from auvmodel.pipeline.build.manifest import Manifest, read_manifest
from auvmodel.pipeline.build import build_thrusters
from auvmodel.pipeline.build.manifest_schema import AM_FILE
from auvmodel.pipeline.build.outdir import StagedFolder, refuse_input_inside, staged_folder

AM_KEYS = set(AM_FILE.allowed) - {"file", "uncertainty_percent"}   # AddedMassOptions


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
            about=rb.get("about", "cg"), volume=rb.get("volume"), r_b=rb.get("cb"),
            dimensions=rb.get("dimensions"), tolerances=rb.get("tolerances"))


def _added_mass(m: Manifest, spec: dict, command: str, progress=None) -> dict:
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
                                                item.get("symmetry", "detect"),
                                                progress=progress))
            else:
                sources.append(source_from_file(m.file(item["file"], "added_mass", i, "file"),
                                                AddedMassOptions(**opts)))
            if item.get("uncertainty_percent"):     # widens this source's entries (merge)
                sources[-1].block["uncertainty_percent"] = float(item["uncertainty_percent"])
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
    merge = m.data.get("merge") or {}
    for dof in spec["damping"] if merge else ():      # the manifest's method per DOF
        with m.stage("merge"):
            damping_merge.remerge(spec, dof, None,
                                  (merge.get("methods") or {}).get(dof, merge.get("method")),
                                  merge.get("floor_percent"))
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
    from auvmodel.pipeline.build.quality import margin_gates
    out += margin_gates(spec, gates)        # linear, quadratic, spread, disagreement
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
    am = spec.get("added_mass") or {}
    if gates.get("positive_definite") and am.get("matrix") is not None:
        # the exporters' rule (matrix_checks.mass_check), so the gate cannot pass what an
        # export refuses, nor fail what it writes
        import numpy as np

        from auvmodel.pipeline.vehicle.matrix_checks import mass_check
        m_rb = (spec.get("rigid_body") or {}).get("mass_matrix")
        c = mass_check(np.array(am["matrix"], float),
                       None if m_rb is None else np.array(m_rb, float))
        out.append({"name": "added mass positive definite", "passed": not c.refused,
                    "detail": c.message})
    return out


# what the progress names as each part of a build ends
BUILD_STAGES = ("rigid body", "added mass", "damping", "coupling, thrusters, compensator",
                "plots, study, exports, report")


def build(manifest_path: str, outdir: str, command: str, force_exports: bool = False,
          progress: Reporter | None = None) -> BuildResult:
    """Every stage of a manifest; the exports only when every gate passed (or
    ``force_exports``: then they are written beside the failing report, which says so).
    ``progress`` is told each stage as it ends, and follows the BEM solves inside them.

    The outputs replace ``outdir`` as one set, all or nothing, with the folder's other
    files carried over (``outdir.staged_folder``)."""
    refuse_input_inside(manifest_path, Path(outdir))
    m = read_manifest(manifest_path)
    fluid = m.data.get("fluid") or {}
    rp = m.data.get("reference_point")
    ref = None if rp is None else {"name": rp.get("name", specs.DEFAULT_REFERENCE_NAME),
                                   "position": list(map(float, rp.get("position", [0, 0, 0]))),
                                   "assumed": False, "note": f"from {m.path}"}
    spec = specs.new_spec(m.name, fluid.get("rho"), fluid.get("g"), ref)
    caught = []
    with warnings.catch_warnings(record=True) as record, allowing(     # the manifest's words
            density=bool(fluid.get("allow_density")),
            negative=bool(m.data.get("allow_negative"))):
        warnings.simplefilter("always")
        tracker = Task(progress, f"build {m.name}", total=len(BUILD_STAGES))
        spec = _rigid_body(m, spec, command)
        tracker.advance(note=BUILD_STAGES[0])
        spec = _added_mass(m, spec, command, progress)
        tracker.advance(note=BUILD_STAGES[1])
        spec = _damping(m, spec, command)
        tracker.advance(note=BUILD_STAGES[2])
        spec = _coupling(m, spec, command)
        spec = build_thrusters.put(m, spec, command)      # before the compensator's limit
        spec = _compensator(m, spec, command)
        tracker.advance(note=BUILD_STAGES[3])
    caught = [str(w.message) for w in record]
    # every re-merge of a stage warns about the sources it had then; the report and the
    # terminal keep the verdict on the final sources only
    caught = [c for c in caught if not (c.startswith("damping ") and "disagree" in c)]
    caught += [f"damping {dof}: {e['margin']['disagreement']['note']}"
               for dof, e in spec.get("damping", {}).items()
               if ((e.get("margin") or {}).get("disagreement") or {}).get("flagged")]
    for p in m.inputs:                     # before any output: the swap would replace them
        refuse_input_inside(p, Path(outdir))
    with staged_folder(outdir, [manifest_path, *m.inputs]) as folder:
        result = _write_outputs(m, spec, folder, caught, force_exports, progress)
    tracker.advance(note=BUILD_STAGES[4])
    tracker.finish("built")
    return result


def _write_outputs(m: Manifest, spec: dict, folder: StagedFolder, caught: list[str],
                   force_exports: bool, progress=None) -> BuildResult:
    """Plots, study, exports, spec and report into the staging folder; the paths returned
    are where they will be once the folder is swapped in."""
    out = folder.stage
    files = []
    spec_path = out / f"{_slug(m.name)}.yaml"
    plots = []
    if spec.get("damping") and m.data.get("plots", True):
        try:
            from auvmodel.pipeline.damping.plot import plot_damping
            png = out / f"{_slug(m.name)}_damping.png"
            plot_damping(spec, png)
            plots.append(str(png))
        except AuvModelError as exc:         # no matplotlib: the report says so
            caught.append(str(exc))
    plots += build_thrusters.plot(m, spec, out, _slug(m.name), caught)
    study = None
    if m.data.get("uncertainty"):
        from auvmodel.pipeline.build.quality import run_manifest_study
        study = run_manifest_study(m, spec, out, _slug(m.name), progress)
        files += study[1]
    gates = evaluate_gates(spec, m.data.get("gates") or {})
    gates += build_thrusters.gates(m, spec)
    passed = all(g["passed"] for g in gates)
    folder.claims.update(p.name for p in _export_paths(m, folder.final))
    if m.data.get("exports") and not (passed or force_exports):
        # an earlier run's export would look like this model's: the new set has none
        stale = [p for p in _export_paths(m, folder.final)
                 if p.exists() and folder.replaced(p.name)]
        caught.append("exports not written: a quality gate failed (build --force-exports "
                      "writes them anyway)" + (f"; removed the earlier "
                      f"{', '.join(p.name for p in stale)}" if stale else ""))
    elif m.data.get("exports"):
        if not passed:
            caught.append("exports written although a quality gate failed (--force-exports)")
        with warnings.catch_warnings(record=True) as record:
            warnings.simplefilter("always")
            files += _exports(m, spec, out)
        caught += [str(w.message) for w in record]
    write_atomic(spec_path, specs.dump(spec))
    report = out / f"{_slug(m.name)}_report.md"
    write_atomic(report, markdown_report(spec, gates, plots, caught, m, study))
    final = folder.final_path
    return BuildResult(final(spec_path), final(report), tuple(map(final, files + plots)),
                       tuple(gates), tuple(caught))


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name).strip("_") or "vehicle"


def markdown_report(spec: dict, gates, plots, notes, m: Manifest, study=None) -> str:
    lines = [f"# {m.name}: vehicle model", "",
             f"Built from `{os.path.relpath(m.path)}` by `{spec['tool']['name']} "
             f"{spec['tool']['version']}`. Fossen body axes (x forward, y starboard, z down) at "
             f"{spec['frame']['reference_point']['name']}; SI units; damping as positive D "
             "entries, tau = -(D_L + D_Q|nu|) nu.", "", "## Damping", "",
             "| DOF | linear | quadratic | linear margin | quadratic margin | sources |",
             "|---|---|---|---|---|---|"]
    if spec.get("damping"):
        from auvmodel.pipeline.build.quality import disagreement_lines, uncertainty_lines
        tail = disagreement_lines(spec) + ([] if study is None else uncertainty_lines(*study))
    else:
        tail = []
    for dof, e in spec.get("damping", {}).items():
        nom, mg = e["nominal"], e.get("margin") or {}
        def pct(term):
            p = (mg.get(term) or {}).get("percent")
            if mg.get("n_sources") == 1:
                return "not measured (one source)"
            return "-" if p is None else f"{p:.3g} %"
        over = " (override)" if e.get("override") else ""
        lines.append(f"| {dof} | {nom['linear']:.5g}{over} | {nom['quadratic']:.5g}{over} | "
                     f"{pct('linear')} | {pct('quadratic')} | {', '.join(e['sources'])} |")
    am = spec.get("added_mass")
    if am and am.get("matrix") is not None:
        c = am["checks"]
        lines += ["", "## Added mass", "",
                  "Diagonal: " + ", ".join(f"{v:.5g}" for v in am["diagonal"]) + ".",
                  f"M_A: {c.get('definiteness', 'positive definite' if c['positive_definite'] else 'NOT positive definite')}; worst "
                  f"asymmetric pair {c['symmetry']['worst_pair']} "
                  f"({c['symmetry']['worst_relative_percent']:.3g} %).",
                  "Sources: " + ", ".join(am["sources"]) + "."]
    for dof, c in (spec.get("compensator") or {}).items():
        lines += ["", f"## Compensator ({dof})", "",
                  f"D_LA = {c['d_la']:.4g}, delta in [{c['delta']['range'][0]:.4g}, "
                  f"{c['delta']['range'][1]:.4g}], margin "
                  f"{c['margins']['compensated']['percent']:.3g} % (recentred "
                  f"{c['margins']['recentred']['percent']:.3g} %)."]
    lines += tail
    lines += build_thrusters.report_lines(spec)
    if gates:
        lines += ["", "## Quality gates", "", "| gate | result | detail |", "|---|---|---|"]
        lines += [f"| {g['name']} | {g.get('status') or ('pass' if g['passed'] else 'FAIL')} "
                  f"| {g['detail']} |" for g in gates]
    if plots:
        lines += ["", "## Plots", ""] + [f"![{Path(p).stem}]({Path(p).name})" for p in plots]
    if notes:
        lines += ["", "## Warnings", ""] + [f"* {n}" for n in dict.fromkeys(notes)]
    return "\n".join(lines) + "\n"


__all__ = ["build", "BuildResult", "evaluate_gates"]


SUFFIX = {"gz-sim": ".sdf", "uuv": "_uuv.urdf.xacro", "mss-mat": ".mat", "json": ".json"}


def _export_paths(m: Manifest, out: Path) -> list[Path]:
    paths = []
    for i, item in enumerate(m.data.get("exports") or []):
        kind = item if isinstance(item, str) else item["kind"]
        name = item.get("file") if isinstance(item, dict) else None
        if name is not None and (Path(str(name)).name != str(name) or name in (".", "..")):
            raise m.doc.error(f"export file {name!r} is not a plain file name: the exports "
                              "go into --outdir, which build writes as one set",
                              "exports", i, "file", hint="give a name such as vehicle.sdf")
        paths.append(out / (name or f"{_slug(m.name)}{SUFFIX[kind]}"))
        if kind == "uuv":
            from auvmodel.pipeline.exports.uuv import default_params_path
            paths.append(default_params_path(paths[-1]))
    return paths


def _exports(m: Manifest, spec: dict, out: Path) -> list[str]:
    """The manifest's exports: a kind, or {kind: KIND, OPTION: value ...}."""
    from auvmodel.pipeline.exports.common import export
    files = []
    for i, item in enumerate(m.data.get("exports") or []):
        kind, options = (item, {}) if isinstance(item, str) else (
            item["kind"], {k: v for k, v in item.items() if k not in ("kind", "file")})
        if "link_at" in options:
            options["link_origin"] = options.pop("link_at")
        for key in ("link_origin", "dimensions"):
            if isinstance(options.get(key), list):
                options[key] = tuple(options[key])
        path = [p for p in _export_paths(m, out) if not p.name.endswith("_params.yaml")][i]
        with m.stage("exports", i):
            rep = export(spec, kind, str(path), **options)
        files += rep.files
    return files


def _coupling(m: Manifest, spec: dict, command: str) -> dict:
    """The manifest's ``damping_matrix`` entries as one coupling source, 'manifest'."""
    items = m.data.get("damping_matrix")
    if not items:
        return spec
    from auvmodel.pipeline.stages.damping_matrix import from_entries, put_coupling
    with m.stage("damping_matrix"):
        lin, quad, entries = from_entries(items)
        return put_coupling(spec, "manifest", lin if entries["linear"] else None,
                            quad if entries["quadratic"] else None, "build", "manifest",
                            {"entries": {k: v for k, v in entries.items() if v},
                             "inputs": [{"path": m.path, "read_as": "manifest"}]})


def build_job(manifest: str, outdir: str) -> dict:
    """One batch job: build a manifest; the summary carries its gates (pipeline/build/batch.py)."""
    result = build(manifest, outdir, f"auvmodel batch ({manifest})")
    return {"spec": result.spec_path, "report": result.report_path,
            "gates": [dict(g) for g in result.gates]}
