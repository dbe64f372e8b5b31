"""Merging several damping sources of one DOF into a nominal model with margins.

Seed 000 §4 takes the nominal as the mean of CFD and experiment (Table 9: surge 25 v² +
5.379 v is the mean of 21.4 v² + 10.75 v and 28.6 v² + 0.0089 v).  Per coefficient:

* nominal = weighted mean of the sources' symmetric fits;
* interval = the span of the sources, each widened by its own half direction difference;
* margin = max over sources of (|source − nominal| + half direction difference) / nominal,
  in percent (for two sources of equal weight and one direction each: the half-width);
* nominal_ci95 = a 95 % interval of the nominal computed from data, only where every
  source that counts in it has one (fits with residuals, a pool Monte Carlo): the weighted
  mean's interval from the sources' standard errors, or the random-effects interval of the
  inverse-variance method; None otherwise (a published fit has no standard error);
* source_ci95 = each source's own 95 % interval, by name, where it has one.

Methods (per DOF): ``weighted`` (the papers' weighted mean, the default), ``mean``
(unweighted), ``median``, ``inverse-variance`` (DerSimonian & Laird 1986 random effects:
weights 1/(se_i² + τ²), τ² the between-source variance estimated from Cochran's Q, so that
disagreeing sources do not give a falsely narrow interval).  A weight of 0 keeps a source
out of the nominal for every method (it still counts in the span and the disagreement
test).  The disagreement test itself is :mod:`auvmodel.pipeline.damping.heterogeneity`.

Sources computed at another fluid density are scaled to the spec's ρ first: drag at equal
Reynolds number scales with ρ, so both coefficients are multiplied by ρ_spec/ρ_source.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from auvmodel.parsers.errors import ConventionError

from auvmodel.pipeline.damping.heterogeneity import (DEFAULT_FLOOR_PERCENT, Z95, Disagreement,
                                                     disagreement)

TERMS = ("linear", "quadratic")
Method = Literal["weighted", "mean", "median", "inverse-variance"]
METHODS: tuple[str, ...] = ("weighted", "mean", "median", "inverse-variance")
METHOD_TEXT = {
    "weighted": "nominal = weighted mean of the sources' symmetric fits (Yang et al. 2015)",
    "mean": "nominal = unweighted mean of the sources' symmetric fits",
    "median": "nominal = median of the sources' symmetric fits",
    "inverse-variance": "nominal = inverse-variance mean with DerSimonian-Laird random effects",
}


@dataclass(frozen=True)
class SourceSummary:
    """What the merge needs of one source (already in positive D entries, SI)."""
    name: str
    linear: float
    quadratic: float
    half_difference: tuple[float, float] = (0.0, 0.0)
    rho: float | None = None
    speed_range: tuple[float, float] | None = None
    ci95: tuple[tuple[float, float] | None, tuple[float, float] | None] = (None, None)
    weight: float = 1.0
    terms: tuple[str, ...] = TERMS          # the coefficients this source informs
    rmse: float | None = None               # a published fit's scatter [N | N m]


@dataclass(frozen=True)
class Merged:
    nominal: tuple[float, float]
    intervals: tuple[tuple[float, float], tuple[float, float]]
    percent: tuple[float | None, float | None]
    nominal_ci95: tuple[tuple[float, float] | None, tuple[float, float] | None]
    speed_range: tuple[float, float] | None
    force_spread_percent: float | None
    force_band_at_max: tuple[float, float, float] | None     # (min, nominal, max) [N | N·m]
    scaling: tuple[str, ...]
    sources: tuple[SourceSummary, ...]                       # as merged (after scaling)
    method: str = "weighted"
    nominal_ci95_basis: tuple[str, str] = ("", "")
    source_ci95: tuple[dict, dict] = ({}, {})
    disagreement: Disagreement | None = None


def term_statistics(margin_term: dict) -> dict:
    """A margin's coefficient entry (``damping.DOF.margin.linear``) in the current names.

    Specs written before the statistics were named have ``ci95``: the union of the sources'
    95 % intervals with a published fit counting by its value — not a 95 % interval of
    anything.  It is read as ``union_of_source_intervals``, with no ``nominal_ci95``; the
    file itself is left as it is (``load(dump(spec)) == spec``) until a re-merge rewrites it.
    """
    out = dict(margin_term or {})
    if "ci95" in out and "nominal_ci95" not in out:
        out["union_of_source_intervals"] = out.pop("ci95")
        out["nominal_ci95"] = None
        out["nominal_ci95_is"] = "not in this spec (written before the merge named its intervals)"
    return out


def scale_to_rho(sources: list[SourceSummary], rho: float | None) -> tuple[list[SourceSummary], list[str], float | None]:
    """Scale every source to ``rho``; refuse sources of different ρ when it is unset."""
    stated = {s.rho for s in sources if s.rho is not None}
    if rho is None:
        if len(stated) > 1:
            raise ConventionError(
                f"the sources were computed at different densities ({', '.join(f'{r:g}' for r in sorted(stated))} "
                "kg/m^3) and the spec has no rho to scale them to",
                hint="give the spec's fluid density with --rho")
        return list(sources), [], None
    out, notes = [], []
    for s in sources:
        if s.rho is None or s.rho == rho:
            out.append(s)
            continue
        k = rho / s.rho
        notes.append(f"{s.name}: coefficients scaled by rho {rho:g}/{s.rho:g} = {k:.6g}")
        scale = lambda ci: None if ci is None else (ci[0] * k, ci[1] * k)  # noqa: E731
        out.append(SourceSummary(s.name, s.linear * k, s.quadratic * k,
                                 (s.half_difference[0] * k, s.half_difference[1] * k), rho,
                                 s.speed_range, (scale(s.ci95[0]), scale(s.ci95[1])), s.weight,
                                 s.terms, None if s.rmse is None else s.rmse * k))
    return out, notes, rho


def merge_sources(sources: list[SourceSummary], rho: float | None = None,
                  method: Method = "weighted",
                  floor_percent: float = DEFAULT_FLOOR_PERCENT) -> Merged:
    """The nominal model of one DOF from its sources (see the module docstring).

    Parameters
    ----------
    sources : the DOF's sources, positive D entries [N s/m, N s²/m² or rotational].
    rho : the spec's fluid density [kg/m³]; sources at another density are scaled to it.
    method : how the nominal is formed (``METHODS``).
    floor_percent : least 95 % uncertainty of a predicted force in the disagreement test [%].
    """
    if not sources:
        raise ValueError("nothing to merge")
    if method not in METHODS:
        raise ConventionError(f"unknown merge method {method!r}",
                              hint=f"use one of {', '.join(METHODS)}")
    scaled, notes, _ = scale_to_rho(sources, rho)
    if any(s.weight < 0 for s in scaled) or sum(s.weight for s in scaled) <= 0:
        raise ConventionError("merge weights must be non-negative and not all zero")
    nominal, intervals, percent, ci95, basis, own = [], [], [], [], [], []
    for k, term in enumerate(TERMS):
        # a source informs only the coefficients it names (a PMM run: the linear term at
        # one frequency); the others do not pull this coefficient towards zero
        part = [s for s in scaled if term in s.terms]
        own.append({s.name: list(s.ci95[k]) for s in part if s.ci95[k] is not None})
        if not part:
            nominal.append(0.0), intervals.append((0.0, 0.0)), percent.append(None)
            ci95.append(None), basis.append("no source informs this coefficient")
            continue
        vals = np.array([getattr(s, term) for s in part])
        half = np.array([s.half_difference[k] for s in part])
        nom, ci, why = _nominal(part, k, term, method)
        nominal.append(nom)
        ci95.append(ci), basis.append(why)
        intervals.append((float(np.min(vals - half)), float(np.max(vals + half))))
        dev = float(np.max(np.abs(vals - nom) + half))
        percent.append(100.0 * dev / nom if nom > 0 else (0.0 if dev == 0 else None))
    # for the force spread, a coefficient a source does not inform takes the nominal's value
    scaled = [s if s.terms == TERMS else SourceSummary(
        s.name, s.linear if "linear" in s.terms else nominal[0],
        s.quadratic if "quadratic" in s.terms else nominal[1], s.half_difference, s.rho,
        s.speed_range, s.ci95, s.weight, TERMS, s.rmse) for s in scaled]
    ranges = [s.speed_range for s in scaled if s.speed_range is not None]
    speed_range = (min(r[0] for r in ranges), max(r[1] for r in ranges)) if ranges else None
    spread, band = _force_spread(scaled, nominal, speed_range)
    return Merged(tuple(nominal), tuple(intervals), tuple(percent), tuple(ci95), speed_range,
                  spread, band, tuple(notes), tuple(scaled), method, tuple(basis), tuple(own),
                  disagreement(scaled, floor_percent))


def _nominal(part: list[SourceSummary], k: int, term: str, method: str):
    """(nominal, its 95 % interval or None, what the interval is) of one coefficient."""
    counted = [s for s in part if s.weight > 0] or part
    vals = np.array([getattr(s, term) for s in counted])
    se = [None if s.ci95[k] is None else 0.5 * (s.ci95[k][1] - s.ci95[k][0]) / Z95
          for s in counted]
    missing = [s.name for s, e in zip(counted, se) if e is None]
    if method == "median":
        return float(np.median(vals)), None, "not computed for the median"
    if method == "inverse-variance":
        if missing:
            raise ConventionError(
                f"{term}: inverse-variance weights need a standard error from every source; "
                f"none for {', '.join(missing)} (a published fit or a dropped term)",
                hint="use --method weighted, mean or median for this DOF")
        v = np.maximum(np.array(se) ** 2, 1e-300)
        w = 1.0 / v
        fixed = float(np.dot(w, vals) / w.sum())
        q = float(np.dot(w, (vals - fixed) ** 2))
        c = w.sum() - (w ** 2).sum() / w.sum()
        tau2 = max(0.0, (q - (len(vals) - 1)) / c) if c > 0 else 0.0
        w = 1.0 / (v + tau2)
        nom = float(np.dot(w, vals) / w.sum())
        h = Z95 / np.sqrt(w.sum())
        return nom, (nom - h, nom + h), ("95 % interval of the random-effects mean "
                                         f"(DerSimonian-Laird, tau^2 = {tau2:.4g})")
    if method == "mean":
        w = np.full(len(counted), 1.0 / len(counted))
    else:
        w = np.array([s.weight for s in counted], float)
        w = w / w.sum()
    nom = float(np.dot(w, vals))
    if missing:
        return nom, None, ("not computed: no interval from data for " + ", ".join(missing)
                           + " (a published fit or a dropped term)")
    h = Z95 * float(np.sqrt(np.dot(w ** 2, np.array(se) ** 2)))
    return nom, (nom - h, nom + h), ("95 % interval of the mean from the sources' standard "
                                     "errors (valid only if they agree: see disagreement)")


def _force_spread(sources, nominal, speed_range):
    """Half the spread of the sources' predicted force, relative to the nominal, at worst."""
    if speed_range is None or speed_range[1] <= 0:
        return None, None
    v = np.linspace(speed_range[1] / 50, speed_range[1], 50)
    curves = np.array([s.linear * v + s.quadratic * v * v for s in sources])
    nom = nominal[0] * v + nominal[1] * v * v
    lo = curves.min(axis=0)
    hi = curves.max(axis=0)
    for s in sources:                       # a directional source spans both its fits
        lo = np.minimum(lo, (s.linear - s.half_difference[0]) * v
                        + (s.quadratic - s.half_difference[1]) * v * v)
        hi = np.maximum(hi, (s.linear + s.half_difference[0]) * v
                        + (s.quadratic + s.half_difference[1]) * v * v)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(nom > 0, np.maximum(hi - nom, nom - lo) / nom, np.nan)
    spread = float(np.nanmax(rel) * 100.0) if np.any(np.isfinite(rel)) else None
    return spread, (float(lo[-1]), float(nom[-1]), float(hi[-1]))
