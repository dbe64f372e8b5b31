"""Merging several damping sources of one DOF into a nominal model with margins.

Seed 000 §4 takes the nominal as the mean of CFD and experiment (Table 9: surge 25 v² +
5.379 v is the mean of 21.4 v² + 10.75 v and 28.6 v² + 0.0089 v).  Per coefficient:

* nominal = weighted mean of the sources' symmetric fits;
* interval = the span of the sources, each widened by its own half direction difference;
* margin = max over sources of (|source − nominal| + half direction difference) / nominal,
  in percent (for two sources of equal weight and one direction each: the half-width);
* ci95 = the union of the sources' 95 % intervals (a source without one, such as a
  published fit, contributes its value).

Sources computed at another fluid density are scaled to the spec's ρ first: drag at equal
Reynolds number scales with ρ, so both coefficients are multiplied by ρ_spec/ρ_source.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auvmodel.parsers.errors import ConventionError

TERMS = ("linear", "quadratic")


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


@dataclass(frozen=True)
class Merged:
    nominal: tuple[float, float]
    intervals: tuple[tuple[float, float], tuple[float, float]]
    percent: tuple[float | None, float | None]
    ci95: tuple[tuple[float, float] | None, tuple[float, float] | None]
    speed_range: tuple[float, float] | None
    force_spread_percent: float | None
    force_band_at_max: tuple[float, float, float] | None     # (min, nominal, max) [N | N·m]
    scaling: tuple[str, ...]
    sources: tuple[SourceSummary, ...]                       # as merged (after scaling)


def scale_to_rho(sources: list[SourceSummary], rho: float | None) -> tuple[list[SourceSummary], list[str], float | None]:
    """Scale every source to ``rho``; refuse sources of different ρ when it is unset."""
    stated = {s.rho for s in sources if s.rho is not None}
    if rho is None:
        if len(stated) > 1:
            raise ConventionError(
                f"the sources were computed at different densities ({', '.join(f'{r:g}' for r in sorted(stated))} "
                "kg/m^3) and the spec has no rho to scale them to",
                hint="give the spec's fluid density with --spec-rho")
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
                                 s.terms))
    return out, notes, rho


def merge_sources(sources: list[SourceSummary], rho: float | None = None) -> Merged:
    """The nominal model of one DOF from its sources (see the module docstring)."""
    if not sources:
        raise ValueError("nothing to merge")
    scaled, notes, _ = scale_to_rho(sources, rho)
    if any(s.weight < 0 for s in scaled) or sum(s.weight for s in scaled) <= 0:
        raise ConventionError("merge weights must be non-negative and not all zero")
    nominal, intervals, percent, ci95 = [], [], [], []
    for k, term in enumerate(TERMS):
        # a source informs only the coefficients it names (a PMM run: the linear term at
        # one frequency); the others do not pull this coefficient towards zero
        part = [s for s in scaled if term in s.terms]
        if not part:
            nominal.append(0.0), intervals.append((0.0, 0.0)), percent.append(None)
            ci95.append(None)
            continue
        w = np.array([s.weight for s in part], float)
        w = w / w.sum() if w.sum() > 0 else np.full(len(part), 1.0 / len(part))
        vals = np.array([getattr(s, term) for s in part])
        half = np.array([s.half_difference[k] for s in part])
        nom = float(np.dot(w, vals))
        nominal.append(nom)
        intervals.append((float(np.min(vals - half)), float(np.max(vals + half))))
        dev = float(np.max(np.abs(vals - nom) + half))
        percent.append(100.0 * dev / nom if nom > 0 else (0.0 if dev == 0 else None))
        # a source without an interval (a published fit) counts with its value alone
        cis = [s.ci95[k] or (getattr(s, term),) * 2 for s in part]
        has_ci = any(s.ci95[k] is not None for s in part)
        ci95.append((float(min(c[0] for c in cis)), float(max(c[1] for c in cis))) if has_ci
                    else None)
    # for the force spread, a coefficient a source does not inform takes the nominal's value
    scaled = [s if s.terms == TERMS else SourceSummary(
        s.name, s.linear if "linear" in s.terms else nominal[0],
        s.quadratic if "quadratic" in s.terms else nominal[1], s.half_difference, s.rho,
        s.speed_range, s.ci95, s.weight, TERMS) for s in scaled]
    ranges = [s.speed_range for s in scaled if s.speed_range is not None]
    speed_range = (min(r[0] for r in ranges), max(r[1] for r in ranges)) if ranges else None
    spread, band = _force_spread(scaled, nominal, speed_range)
    return Merged(tuple(nominal), tuple(intervals), tuple(percent), tuple(ci95), speed_range,
                  spread, band, tuple(notes), tuple(scaled))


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
