"""A DOF's nominal and margins recomputed from the spec's damping sources.

Every command that adds or replaces a damping source calls ``remerge`` for its DOF, so the
nominal never lags behind the sources; a manifest's explicit override is kept through it.
"""
from __future__ import annotations

from auvmodel.parsers.errors import SpecError

from auvmodel.pipeline.damping.merge import Merged, SourceSummary, merge_sources


def summary_of(name: str, src: dict, weight: float) -> SourceSummary:
    sym = src["symmetric"]
    ci = sym.get("ci95") or {}
    half = sym.get("half_difference") or [0.0, 0.0]
    rng = sym.get("speed_range")
    return SourceSummary(name, float(sym["linear"]), float(sym["quadratic"]),
                         (float(half[0]), float(half[1])), src.get("rho"),
                         tuple(rng) if rng else None,
                         (_pair(ci.get("linear")), _pair(ci.get("quadratic"))), weight,
                         tuple(sym.get("informs") or ("linear", "quadratic")))


def _pair(v):
    return None if v is None else (float(v[0]), float(v[1]))


def remerge(spec: dict, dof: str, weights: dict[str, float] | None = None) -> Merged:
    """Recompute a DOF's nominal and margins from its sources (and store the weights)."""
    entry = spec["damping"][dof]
    if weights:
        unknown = set(weights) - set(entry["sources"])
        if unknown:
            raise SpecError(f"{dof}: no source named {', '.join(sorted(unknown))}",
                            hint=f"the sources are {', '.join(entry['sources'])}")
        entry["weights"] = {**entry.get("weights", {}), **weights}
    w = entry.get("weights") or {}
    sources = [summary_of(n, s, float(w.get(n, 1.0))) for n, s in entry["sources"].items()]
    merged = merge_sources(sources, spec["fluid"].get("rho"))
    entry["nominal"] = {"linear": merged.nominal[0], "quadratic": merged.nominal[1]}
    override = entry.get("override")
    if override:                 # a manifest's explicit nominal, kept through every re-merge
        entry["nominal"] = {"linear": override["linear"], "quadratic": override["quadratic"]}
    margin = {}
    for k, term in enumerate(("linear", "quadratic")):
        margin[term] = {"interval": list(merged.intervals[k]), "percent": merged.percent[k],
                        "ci95": None if merged.ci95[k] is None else list(merged.ci95[k])}
    margin["speed_range"] = None if merged.speed_range is None else list(merged.speed_range)
    margin["force_spread_percent"] = merged.force_spread_percent
    margin["force_band_at_max_speed"] = (None if merged.force_band_at_max is None else
                                         dict(zip(("min", "nominal", "max"),
                                                  merged.force_band_at_max)))
    margin["method"] = ("nominal = weighted mean of the sources' symmetric fits; interval = "
                        "span of the sources; percent = max |source - nominal| / nominal")
    margin["rho_scaling"] = list(merged.scaling)
    margin["n_sources"] = len(sources)
    entry["margin"] = margin
    return merged


def put_override(spec: dict, dof: str, linear: float, quadratic: float, reason: str,
                 at: str) -> Merged:
    """A DOF's explicit nominal (a manifest's ``overrides``), kept through every re-merge
    and recorded in provenance; the sources and their margins stay as they are."""
    if dof not in spec.get("damping", {}):
        raise SpecError(f"override for {dof}, which has no damping source",
                        hint="add a damping source for it or drop the override")
    spec["damping"][dof]["override"] = {"linear": float(linear), "quadratic": float(quadratic),
                                        "reason": reason, "at": at}
    return remerge(spec, dof)
