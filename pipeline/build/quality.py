"""The build's uncertainty checks: margin, spread and disagreement gates, the uncertainty
study of a manifest, and their sections of the Markdown report.

Margin gates and a compensated DOF: the controller of a compensated DOF (seed 000 eq. 23)
sees the linear plant D_LA + δ, and the raw damping's linear and quadratic margins reach it
only through δ = (D_N − D_ND)|x| + (D_L − D_LD).  Its gate therefore checks max|δ|/D_LA with
δ over the operating range *and* over the damping intervals (the paper's 23.7 % uses the
nominal alone), and the detail line gives the raw margins beside it.  CISCREA's yaw linear
margin of 204 % is such a case: it enters the compensated plant as part of a 51 % δ margin.
"""
from __future__ import annotations

from pathlib import Path

from auvmodel.pipeline.vehicle.uncertain import delta_over_intervals

NOT_MEASURED = "one source: spread not measured"


def _pct(x) -> str:
    return "not measured" if x is None else f"{x:.4g} %"


def margin_gates(spec: dict, gates: dict) -> list[dict]:
    """Gates on the linear and quadratic margins, the force spread, the disagreement test
    and the number of sources (manifest ``gates``; see the module docstring)."""
    limits = {"linear": gates.get("max_linear_margin_percent", gates.get("max_margin_percent")),
              "quadratic": gates.get("max_quadratic_margin_percent",
                                     gates.get("max_margin_percent"))}
    out = []
    for dof, e in (spec.get("damping") or {}).items():
        mg = e.get("margin") or {}
        single = mg.get("n_sources") == 1
        comp = (spec.get("compensator") or {}).get(dof)
        raw = {t: (mg.get(t) or {}).get("percent") for t in ("linear", "quadratic")}
        if any(v is not None for v in limits.values()) and comp:
            lim = min(v for v in limits.values() if v is not None)
            lo, hi = delta_over_intervals(spec, dof)
            pct = 100.0 * max(abs(lo), abs(hi)) / comp["d_la"]
            out.append({"name": f"margin {dof} (compensated)", "passed": pct <= lim,
                        "detail": f"the controller sees D_LA + delta: max abs(delta) over the "
                                  f"range and the sources' intervals = {pct:.4g} % of D_LA "
                                  f"(limit {lim:g} %); raw linear {_pct(raw['linear'])}, "
                                  f"quadratic {_pct(raw['quadratic'])} enter through delta"})
            continue
        for term, lim in limits.items():
            if lim is None:
                continue
            p = raw[term]
            status = "not measured" if single else None
            out.append({"name": f"margin {dof} {term}", "passed": p is None or p <= lim,
                        **({"status": status} if status else {}),
                        "detail": f"{term} margin {NOT_MEASURED if single else _pct(p)} "
                                  f"(limit {lim:g} %)"})
        if "max_force_spread_percent" in gates:
            lim = float(gates["max_force_spread_percent"])
            p = mg.get("force_spread_percent")
            out.append({"name": f"force spread {dof}", "passed": p is None or p <= lim,
                        "detail": f"sources' force spread {_pct(p) if not single else NOT_MEASURED} "
                                  f"(limit {lim:g} %)"})
        if "max_birge_ratio" in gates:
            lim = float(gates["max_birge_ratio"])
            d = mg.get("disagreement") or {}
            r = d.get("birge_ratio")
            out.append({"name": f"disagreement {dof}", "passed": r is None or r <= lim,
                        "detail": d.get("note", "not tested") + f" (limit {lim:g})"})
        if "min_sources" in gates:
            n = mg.get("n_sources", 0)
            out.append({"name": f"sources {dof}", "passed": n >= gates["min_sources"],
                        "detail": f"{n} source(s) (at least {gates['min_sources']:g})"})
    return out


def run_manifest_study(m, spec: dict, out: Path, slug: str, progress=None):
    """The manifest's ``uncertainty`` section as a study: (document, plot files);
    ``progress`` follows the sampling."""
    from auvmodel.pipeline.stages.uncertainty import UncertaintyOptions, run, write_plots
    u = m.data.get("uncertainty")
    opts = UncertaintyOptions(
        samples=int(u.get("samples", 200)), design=u.get("design", "lhs"),
        seed=int(u.get("seed", 0)), duration=float(u.get("duration", 10.0)),
        dt=float(u.get("dt", 0.05)), steps=dict(u.get("steps") or {}),
        pid={d: list(g) for d, g in (u.get("pid") or {}).items()},
        sensitivity_samples=int(u.get("sensitivity_samples", 32)),
        measure_next=int(u.get("measure_next", 3)), added_mass=u.get("added_mass", "all"),
        progress=progress)
    with m.stage("uncertainty"):
        doc, res = run(spec, opts)
    files = []
    if m.data.get("plots", True):
        files = write_plots(res, out / f"{slug}_uncertainty")
    return doc, files


def disagreement_lines(spec: dict) -> list[str]:
    """The disagreement test per DOF (a table) for the report."""
    lines = ["", "## Do the sources agree?", "",
             "Cochran's Q of the sources' predicted forces at the middle and the top of their "
             "common speed range, against each source's own 95 % uncertainty (at least ±"
             "floor % of its force); Birge ratio ≈ 1 when they agree.", "",
             "| DOF | sources | Birge ratio | p | result |", "|---|---|---|---|---|"]
    for dof, e in (spec.get("damping") or {}).items():
        d = (e.get("margin") or {}).get("disagreement") or {}
        r, p = d.get("birge_ratio"), d.get("p_value")
        flag = {True: "**disagree**", False: "agree", None: "not tested"}[d.get("flagged")]
        lines.append(f"| {dof} | {d.get('n_sources', '-')} | "
                     f"{'-' if r is None else f'{r:.3g}'} | {'-' if p is None else f'{p:.2g}'}"
                     f" | {flag}: {d.get('note', '')} |")
    return lines


def uncertainty_lines(doc: dict, plots: list[str]) -> list[str]:
    """The study's envelopes, loops and sensitivity ranking for the report."""
    d = doc["design"]
    lines = ["", "## Uncertainty", "",
             f"{d['samples']} vehicles ({d['kind']}, seed {d['seed']}) and {d['corners']} "
             f"corners over {len(doc['parameters'])} intervals ({d['model_runs']} model runs, "
             f"{d['failed_samples']} failed); each interval sampled uniformly. Exact: "
             + ", ".join(f"{q['quantity']} ({q['why']})" for q in doc["exact"]) + "."]
    if doc["held_dofs"]:
        lines.append("Held at zero in the simulations (no damping, no restoring): "
                     + ", ".join(doc["held_dofs"]) + ".")
    lines += ["", "| output | nominal | 5 % | median | 95 % | envelope | unit |",
              "|---|---|---|---|---|---|---|"]
    g = lambda x: "-" if x is None else f"{x:.4g}"  # noqa: E731
    for name, s in doc["outputs"].items():
        if "stable_fraction" in s:
            lines.append(f"| {name} | {'stable' if s['nominal'] else 'UNSTABLE'} | "
                         f"stable in {100 * s['stable_fraction']:.1f} % of the samples | | | "
                         f"| - |")
            continue
        env = s.get("envelope") or [None, None]
        if s.get("n") == 0 and s["nominal"] == float("inf"):
            lines.append(f"| {name} | no crossover: infinite | | | | | {s['unit']} |")
            continue
        lines.append(f"| {name} | {g(s['nominal'])} | {g(s.get('p5'))} | {g(s.get('p50'))} | "
                     f"{g(s.get('p95'))} | [{g(env[0])}, {g(env[1])}] | {s['unit']} |")
    sens = doc.get("sensitivity")
    if sens:
        lines += ["", f"Sensitivity ({sens['method']}; {sens['base_samples']} base samples, "
                      f"{sens['model_runs']} runs): the largest total indices.", "",
                  "| output | 1st | 2nd | 3rd |", "|---|---|---|---|"]
        for name, rows in sens["outputs"].items():
            cells = [f"{r['parameter']} {r['ST']:.2f} [{r['ST_ci95'][0]:.2f}, "
                     f"{r['ST_ci95'][1]:.2f}]" for r in rows[:3]]
            lines.append(f"| {name} | " + " | ".join(cells + [""] * (3 - len(cells))) + " |")
    if doc.get("measure_next"):
        lines += ["", "Measure next: halving one interval (about its nominal) shrinks an "
                      "output's 5–95 % spread by", ""]
        for r in doc["measure_next"][:8]:
            lines.append(f"* {r['parameter']} → {r['output']}: −{r['reduction_percent']:.0f} % "
                         f"({r['spread']:.4g} → {r['spread_halved']:.4g} {r['unit']})")
    if plots:
        lines += [""] + [f"![{Path(p).stem}]({Path(p).name})" for p in plots]
    return lines
