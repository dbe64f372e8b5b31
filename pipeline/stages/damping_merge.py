"""A DOF's nominal and margins recomputed from the spec's damping sources.

Every command that adds or replaces a damping source calls ``remerge`` for its DOF, so the
nominal never lags behind the sources; a manifest's explicit override is kept through it.
"""
from __future__ import annotations

import warnings

from auvmodel.parsers.errors import DisagreementWarning, SpecError

from auvmodel.pipeline.damping.heterogeneity import DEFAULT_FLOOR_PERCENT
from auvmodel.pipeline.damping.merge import METHOD_TEXT, Merged, SourceSummary, merge_sources

SPAN = "span of the sources' point values, each widened by half its direction difference"


def summary_of(name: str, src: dict, weight: float) -> SourceSummary:
    sym = src["symmetric"]
    ci = sym.get("ci95") or {}
    half = sym.get("half_difference") or [0.0, 0.0]
    rng = sym.get("speed_range")
    return SourceSummary(name, float(sym["linear"]), float(sym["quadratic"]),
                         (float(half[0]), float(half[1])), src.get("rho"),
                         tuple(rng) if rng else None,
                         (_pair(ci.get("linear")), _pair(ci.get("quadratic"))), weight,
                         tuple(sym.get("informs") or ("linear", "quadratic")),
                         _rmse(src))


def _rmse(src: dict) -> float | None:
    """A published fit's RMSE (its only stated uncertainty), None for fitted sources."""
    if src.get("directions"):
        return None
    r = src.get("rmse", (src.get("symmetric") or {}).get("rmse"))
    return None if r is None else float(r)


def _pair(v):
    return None if v is None else (float(v[0]), float(v[1]))


def remerge(spec: dict, dof: str, weights: dict[str, float] | None = None,
            method: str | None = None, floor_percent: float | None = None) -> Merged:
    """Recompute a DOF's nominal and margins from its sources (and store the weights, the
    merge method and the disagreement floor, which later re-merges keep)."""
    entry = spec["damping"][dof]
    if weights:
        unknown = set(weights) - set(entry["sources"])
        if unknown:
            raise SpecError(f"{dof}: no source named {', '.join(sorted(unknown))}",
                            hint=f"the sources are {', '.join(entry['sources'])}")
        entry["weights"] = {**entry.get("weights", {}), **weights}
    old = entry.get("margin") or {}
    method = method or old.get("method_name") or "weighted"
    if floor_percent is None:
        floor_percent = (old.get("disagreement") or {}).get("floor_percent",
                                                             DEFAULT_FLOOR_PERCENT)
    w = entry.get("weights") or {}
    sources = [summary_of(n, s, float(w.get(n, 1.0))) for n, s in entry["sources"].items()]
    merged = merge_sources(sources, spec["fluid"].get("rho"), method, floor_percent)
    entry["nominal"] = {"linear": merged.nominal[0], "quadratic": merged.nominal[1]}
    override = entry.get("override")
    if override:                 # a manifest's explicit nominal, kept through every re-merge
        entry["nominal"] = {"linear": override["linear"], "quadratic": override["quadratic"]}
    single = len(sources) == 1
    margin = {}
    for k, term in enumerate(("linear", "quadratic")):
        margin[term] = {
            "interval": list(merged.intervals[k]), "interval_is": SPAN,
            "percent": None if single else merged.percent[k],
            "nominal_ci95": None if merged.nominal_ci95[k] is None
            else list(merged.nominal_ci95[k]),
            "nominal_ci95_is": merged.nominal_ci95_basis[k],
            "source_ci95": merged.source_ci95[k]}
    margin["spread"] = ("one source: spread not measured" if single else
                        f"measured from {len(sources)} sources")
    margin["speed_range"] = None if merged.speed_range is None else list(merged.speed_range)
    margin["force_spread_percent"] = None if single else merged.force_spread_percent
    margin["force_band_at_max_speed"] = (None if merged.force_band_at_max is None else
                                         dict(zip(("min", "nominal", "max"),
                                                  merged.force_band_at_max)))
    margin["method_name"] = merged.method
    margin["method"] = (f"{METHOD_TEXT[merged.method]}; interval = span of the sources; "
                        "percent = max |source - nominal| / nominal")
    margin["disagreement"] = {**merged.disagreement.as_block(), "floor_percent": floor_percent}
    margin["rho_scaling"] = list(merged.scaling)
    margin["n_sources"] = len(sources)
    entry["margin"] = margin
    if merged.disagreement.flagged:
        warnings.warn(f"damping {dof}: {merged.disagreement.note}", DisagreementWarning,
                      stacklevel=2)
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
