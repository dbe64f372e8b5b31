"""Plain-text damping report (what ``fit-damping`` and ``merge`` show a person)."""
from __future__ import annotations

from auvmodel.pipeline.damping.merge import term_statistics


def _num(v, fmt=".4g") -> str:
    return "-" if v is None else format(v, fmt)


def _coef_text(c: dict) -> str:
    if c["state"] == "dropped":
        return f"dropped (LS {_num(c.get('unconstrained'))})"
    if c["state"] == "excluded":
        return "not in model"
    text = _num(c["value"], ".6g")
    if c.get("ci95"):
        lo, hi = c["ci95"]
        text += f" ± {_num(c.get('stderr'), '.3g')} [{lo:.4g}, {hi:.4g}]"
    return text


def damping_report(spec: dict, dofs: list[str] | None = None) -> str:
    """Coefficients, RMSE, intervals and residuals per source; nominal and margins per DOF."""
    out = []
    for dof, entry in spec["damping"].items():
        if dofs and dof not in dofs:
            continue
        out.append(f"{dof}")
        for name, src in entry["sources"].items():
            dirs = src.get("directions") or {}
            if not dirs:
                sym = src["symmetric"]
                out.append(f"  {name} ({src.get('kind')}, {src.get('model')}): linear "
                           f"{sym['linear']:.6g}, quadratic {sym['quadratic']:.6g}")
            for key, d in dirs.items():
                out.append(f"  {name} {key} ({src.get('kind')}, {d.get('model', src.get('model'))})")
                out.append(f"    linear    {_coef_text(d['linear'])}")
                out.append(f"    quadratic {_coef_text(d['quadratic'])}")
                if "n_points" in d:
                    out.append(f"    RMSE {_num(d['rmse'])} (sqrt(SSE/(n-p)), n = "
                               f"{d['n_observations']} with the zero point, p = {d['p']}); "
                               f"RMS residual {_num(d['rms'])}; valid for |v| up to "
                               f"{d['speed_range'][1]:.4g}")
                    binned = d.get("points_binned")
                    pts = d.get("points") or (binned or {}).get("bins") or []
                    res = ", ".join(f"{p['speed']:.3g}: {p['residual']:+.3g}" for p in pts)
                    if binned:
                        out.append(f"    {binned['rows']} points, kept as "
                                   f"{len(binned['bins'])} speed bins; mean residual per bin")
                    out.append(f"    residuals  {res}")
                elif d.get("rmse") is not None:
                    out.append(f"    RMSE {_num(d['rmse'])} (published)")
        nom, margin = entry.get("nominal"), entry.get("margin") or {}
        if nom:
            out.append(f"  nominal: linear {nom['linear']:.6g}, quadratic {nom['quadratic']:.6g}"
                       f"  ({margin.get('n_sources')} source(s))")
            for term in ("linear", "quadratic"):
                m = margin.get(term) or {}
                if m:
                    lo, hi = m["interval"]
                    out.append(f"    {term:9s} interval [{lo:.4g}, {hi:.4g}], margin "
                               f"{_num(m.get('percent'), '.3g')} %")
            if margin.get("force_spread_percent") is not None:
                out.append(f"    predicted force spread up to "
                           f"{margin['force_spread_percent']:.3g} % of nominal")
            for note in margin.get("rho_scaling") or []:
                out.append(f"    {note}")
            if margin.get("spread", "").startswith("one source"):
                out.append(f"    {margin['spread']}")
            for term in ("linear", "quadratic"):
                stats = term_statistics(margin.get(term) or {})
                ci = stats.get("nominal_ci95")
                if ci:
                    out.append(f"    {term:9s} 95 % interval of the nominal [{ci[0]:.4g}, "
                               f"{ci[1]:.4g}] ({stats['nominal_ci95_is']})")
            dis = margin.get("disagreement") or {}
            if dis.get("flagged") is not None:
                out.append(f"    {'DISAGREE' if dis['flagged'] else 'agree'}: {dis['note']}")
    return "\n".join(out) + "\n"


def compensator_report(c) -> str:
    """The compensator's numbers, the paper's margin and ours side by side."""
    lo, hi = c.delta_range
    ilo, ihi = c.delta_range_intervals
    lines = [f"{c.dof}: compensator with D_LA = {c.d_la:.6g} over x in "
             f"[{c.speed_range[0]:g}, {c.speed_range[1]:g}]",
             f"  delta(x) = ({c.nominal.quadratic:g} - {c.model.quadratic:g})|x| + "
             f"({c.nominal.linear:g} - {c.model.linear:g}) in [{lo:.4g}, {hi:.4g}]"]
    if (ilo, ihi) != (lo, hi):
        lines.append(f"  over the nominal's intervals: [{ilo:.4g}, {ihi:.4g}]")
    lines += [f"  compensated (eq. 23):  D_LA {c.d_la:.4g}, max|delta| {c.delta_bound:.4g}, "
              f"margin {c.margin_percent:.3g} %",
              f"  recentred (ours):      {c.recentred_nominal:.5g} ± "
              f"{c.recentred_half_width:.4g}, margin {c.recentred_margin_percent:.3g} %",
              f"  absorbed (ours, eq. 20): nominal {c.absorbed_nominal:.4g}, margin "
              f"{c.absorbed_margin_percent:.3g} %",
              f"  linearised at x0 = {c.linearised_x0:g} (ours, eq. 19): nominal "
              f"{c.linearised_nominal:.4g}, margin {c.linearised_margin_percent:.4g} %"]
    if c.limits is not None:
        lim = c.limits
        lines += [f"  limit {lim.tau_max:g}: largest D_LA by compensation torque "
                  f"{lim.compensation_max_d_la:.4g}, by reach {lim.reach_nominal_max_d_la:.4g} "
                  f"(nominal) / {lim.reach_worst_max_d_la:.4g} (worst delta)",
                  f"  steady thrust at the range's end {lim.steady_thrust_at_max:.4g}; largest "
                  f"compensation torque {lim.max_compensation_torque:.4g}"]
        lines += [f"  beyond a limit: {v}" for v in lim.violations]
    return "\n".join(lines) + "\n"
