"""Exports of the Fossen-form vehicle spec to simulators: gz-sim (``export_gz``), UUV Simulator
(``export_uuv``), an MSS-style MAT file (``export_mss``) and JSON (here).

Common to every export (conversions are stated in each module):

* Source: the spec's Fossen body axes (x forward, y starboard, z down) at
  ``frame.reference_point``; M_A positive; damping positive D entries with
  τ = −(D_L ν + D_Q(|ν|∘ν)): the diagonal is one ``damping.<dof>.nominal`` pair per DOF (the
  *symmetric* nominal; a DOF missing from the spec is written as 0 and reported), the
  off-diagonal terms come from ``damping_matrix`` (quadratic entry (i, j) multiplying
  |ν_j|ν_j; ``stages/damping_matrix.py``).
* Refused (``ExportError``, bad input, exit 1): M_RB + sym(M_A) not positive definite (or,
  without a rigid body, an indefinite M_A) by ``matrix_checks.mass_check`` — the rule the
  build gate and the spec's checks use too; a damping law that injects energy *as the
  consumer applies it* (``damping_law.dissipation``: UUV Simulator drops the off-diagonal
  D_Q, so its law is checked without them).  An M_A that is only semi-definite (a body of
  revolution: zero roll added mass) is exported with a warning.
* Numbers are written as the shortest text that reads back as the value rounded to 12
  significant digits (``0.171``, not ``0.17099999999999999``); entries below 1e-12 of their
  matrix's largest are written as 0 (transformation noise).
* ``DirectionWarning`` when a source's positive- and negative-direction fits differ by more
  than the width of the DOF's margin interval for that coefficient.
* ``link_origin`` (option: ``"reference"``, ``"cg"`` or FRD coordinates relative to the
  reference point): M_A and D_L are moved there with M' = H(r)ᵀ·M·H(r), r = −link_origin
  (Fossen eq. 7.18); positions (r_g, r_b) are re-expressed relative to it; D_Q is kept
  (exact only at the reference point, warned).
"""
from __future__ import annotations

import importlib
import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from auvmodel.parsers.errors import AuvModelError, AuvModelWarning
from auvmodel.parsers.records import DOFS

from auvmodel.pipeline.exports import KINDS as EXPORT_KINDS
from auvmodel.pipeline.core.atomic import write_atomic
from auvmodel.pipeline.vehicle.damping_law import DampingLaw, dissipation
from auvmodel.pipeline.vehicle.matrix_checks import mass_check, symmetry
from auvmodel.pipeline.vehicle.rigid_body import transform_h

ExportKind = Literal["gz-sim", "uuv", "mss-mat", "json"]
KINDS: tuple[str, ...] = tuple(EXPORT_KINDS)
# FRD ↔ FLU for a 6-vector of DOFs; P_FLU = T·P_FRD·T, r_FLU = (x, −y, −z)
T_FLU = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
TOL = 1e-12


class ExportError(AuvModelError, ValueError):
    """The spec cannot be exported as asked (non-positive-definite M_A, non-dissipative
    damping, an asymmetry above the threshold, a missing block)."""


class ExportWarning(AuvModelWarning):
    """An export dropped, assumed or simplified something; the report lists it."""


class DirectionWarning(ExportWarning):
    """A source's positive- and negative-direction fits disagree by more than the margin."""


@dataclass
class ExportReport:
    kind: str
    files: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    symmetrization: dict | None = None     # what symmetrising M_A dropped (gz-sim)
    link_origin: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def warn(self, message: str, category: type[Warning] = ExportWarning) -> None:
        self.warnings.append(message)
        warnings.warn(message, category, stacklevel=3)


@dataclass
class Model:
    """The numbers every exporter needs, Fossen axes at the link origin."""
    name: str
    rho: float
    g: float
    d_lin: np.ndarray                      # 6×6, positive
    d_quad: np.ndarray                     # 6×6, positive; (i, j) multiplies |ν_j|ν_j
    m_a: np.ndarray | None                 # 6×6 as in the spec (positive), moved
    mass: float | None
    r_g: np.ndarray | None
    r_b: np.ndarray | None
    inertia_cg: np.ndarray | None          # tensor about the CG (Fossen axes)
    m_rb: np.ndarray | None
    volume: float | None
    weight: float | None
    buoyancy: float | None
    reference_point: dict
    dimensions: tuple[float, float, float] | None = None   # length, width, height [m]
    m_rb_reference: np.ndarray | None = None    # M_RB about the reference point (checks)


def _matrix(value, what: str) -> np.ndarray:
    try:
        m = np.asarray(value, float)
    except (TypeError, ValueError):
        raise ExportError(f"{what} is not a numeric matrix") from None
    if m.shape != (6, 6) or not np.all(np.isfinite(m)):
        raise ExportError(f"{what} must be a finite 6x6 matrix, got shape {m.shape}")
    return m


def _vec3(value) -> np.ndarray | None:
    return None if value is None else np.asarray(value, float).reshape(3)


def direction_check(spec: dict, report: ExportReport) -> None:
    """Warn when a source's direction fits differ by more than the DOF's margin interval."""
    for dof, entry in (spec.get("damping") or {}).items():
        margin = entry.get("margin") or {}
        for name, src in (entry.get("sources") or {}).items():
            dirs = src.get("directions") or {}
            pos, neg = dirs.get("positive"), dirs.get("negative")
            if not pos or not neg:
                continue
            for term in ("linear", "quadratic"):
                a, b = (pos.get(term) or {}).get("value"), (neg.get(term) or {}).get("value")
                interval = (margin.get(term) or {}).get("interval")
                if a is None or b is None or not interval:
                    continue
                allowed = abs(float(interval[1]) - float(interval[0]))
                if abs(a - b) > allowed + TOL:
                    report.warn(
                        f"{dof} {term}: source '{name}' positive-direction fit {a:.6g} and "
                        f"negative {b:.6g} differ by {abs(a - b):.6g}, more than the margin "
                        f"interval width {allowed:.6g}; the symmetric nominal is exported",
                        DirectionWarning)


def damping_matrices(spec: dict, report: ExportReport) -> tuple[np.ndarray, np.ndarray]:
    """D_L and D_Q, 6×6: per-DOF nominals on the diagonal, ``damping_matrix`` off it."""
    diag_l, diag_q = _diagonal_damping(spec, report)
    cross = spec.get("damping_matrix") or {}
    out = []
    for term, diag in (("linear", diag_l), ("quadratic", diag_q)):
        m = cross.get(term)
        if m is None:
            out.append(diag)
            continue
        m = _matrix(m, f"damping_matrix.{term}")
        if np.any(np.diag(m) != 0):
            raise ExportError(f"damping_matrix.{term} has a non-zero diagonal",
                              hint="a DOF's own damping is its damping.<dof> nominal; the "
                                   "matrix holds only coupling terms")
        out.append(diag + m)
    return out[0], out[1]


def _diagonal_damping(spec: dict, report: ExportReport) -> tuple[np.ndarray, np.ndarray]:
    damping = spec.get("damping") or {}
    lin, quad, missing = np.zeros(6), np.zeros(6), []
    for i, dof in enumerate(DOFS):
        nominal = (damping.get(dof) or {}).get("nominal")
        if nominal is None:
            missing.append(dof)
            continue
        lin[i] = float(nominal.get("linear") or 0.0)
        quad[i] = float(nominal.get("quadratic") or 0.0)
    if missing:
        report.notes.append(f"no damping in the spec for {', '.join(missing)}: written as 0")
    return np.diag(lin), np.diag(quad)


def check_dissipative(d_lin: np.ndarray, d_quad: np.ndarray, consumer: str = "auvmodel"
                      ) -> None:
    """Refuse a damping law that injects energy as ``consumer`` applies it."""
    law = DampingLaw(d_lin, d_quad).for_consumer(consumer)
    d = dissipation(law)
    if not d.dissipative:
        bad = [DOFS[i] for i in range(6) if d_lin[i, i] < 0 or d_quad[i, i] < 0]
        raise ExportError(
            f"the damping is not dissipative as {consumer} applies it: {d.message}"
            + (f"; negative diagonal for {', '.join(bad)}" if bad else ""),
            hint="fix the damping fits or the damping_matrix coupling in the spec; an export "
                 "would inject energy")


def check_positive_definite(m_a: np.ndarray, m_rb: np.ndarray | None = None,
                            report: ExportReport | None = None) -> None:
    """The one rule (``matrix_checks.mass_check``): refuse when M_RB + sym(M_A) is not
    positive definite, warn when M_A alone is only semi-definite."""
    c = mass_check(m_a, m_rb)
    if c.refused:
        raise ExportError(
            "added_mass.matrix is not positive definite (" + c.message + ")",
            hint="a simulator would go unstable or crash on it (gz-sim#3246, DART needs "
                 "M_RB + M_A positive definite); correct the added-mass source")
    if c.semi_definite and report is not None:
        report.warn("added mass is only positive semi-definite (" + c.message + "): "
                    "exported, as DART needs only M_RB + M_A positive definite")


def clean(m: np.ndarray | None) -> np.ndarray | None:
    """Entries below 1e-12 of the matrix's largest set to 0 (transformation noise)."""
    if m is None:
        return None
    m = np.asarray(m, float)
    scale = float(np.max(np.abs(m))) if m.size else 0.0
    return np.where(np.abs(m) <= 1e-12 * scale, 0.0, m) + 0.0


def _clean_vec(r: np.ndarray | None) -> np.ndarray | None:
    # a position differing from zero by less than a picometre is subtraction noise
    return None if r is None else np.where(np.abs(r) < 1e-12, 0.0, r) + 0.0


def resolve_link_origin(link_origin, r_g) -> np.ndarray:
    """``"reference"`` (or None), ``"cg"`` or three FRD coordinates [m] → the point."""
    if link_origin is None or (isinstance(link_origin, str) and link_origin == "reference"):
        return np.zeros(3)
    if isinstance(link_origin, str):
        if link_origin != "cg":
            raise ExportError(f"link origin '{link_origin}': give 'reference', 'cg' or "
                              "X Y Z [m]")
        if r_g is None:
            raise ExportError("link origin at the CG asked for, but the spec has no r_g",
                              hint="write the rigid body (auvmodel rigid-body) or give "
                                   "--link-origin X Y Z")
        return np.asarray(r_g, float).reshape(3)
    return np.asarray(link_origin, float).reshape(3)


def model_of(spec: dict, report: ExportReport, link_origin=None,
             consumer: str = "auvmodel") -> Model:
    """The checked, moved numbers; raises ExportError on bad input."""
    direction_check(spec, report)
    d_lin, d_quad = damping_matrices(spec, report)
    check_dissipative(d_lin, d_quad, consumer)
    am = spec.get("added_mass") or {}
    m_a = None if am.get("matrix") is None else _matrix(am["matrix"], "added_mass.matrix")
    rb0 = spec.get("rigid_body") or {}
    m_rb0 = None if rb0.get("mass_matrix") is None else _matrix(rb0["mass_matrix"],
                                                                "rigid_body.mass_matrix")
    if m_a is not None:
        check_positive_definite(m_a, m_rb0, report)
        sym = symmetry(m_a)
        if sym.flagged:
            report.notes.append(
                f"added mass asymmetric: worst pair {sym.worst_pair[0]}-{sym.worst_pair[1]} "
                f"{100 * sym.worst_relative:.3g} % (|a_ij - a_ji| / sqrt(a_ii a_jj))")
    else:
        report.notes.append("no added_mass in the spec: none exported")
    rb = spec.get("rigid_body") or {}
    fluid = spec.get("fluid") or {}
    r_g, r_b = _vec3(rb.get("r_g")), _vec3(rb.get("r_b"))
    m_rb = None if rb.get("mass_matrix") is None else _matrix(rb["mass_matrix"],
                                                               "rigid_body.mass_matrix")
    inertia = rb.get("inertia_about_cg")
    inertia = None if inertia is None else np.asarray(inertia, float).reshape(3, 3)
    p = resolve_link_origin(link_origin, r_g)
    report.link_origin = p.tolist()
    if np.any(p != 0):
        h = transform_h(-p)
        d_lin = h.T @ d_lin @ h
        m_a = None if m_a is None else h.T @ m_a @ h
        m_rb = None if m_rb is None else h.T @ m_rb @ h
        r_g = None if r_g is None else r_g - p
        r_b = None if r_b is None else r_b - p
        report.notes.append(f"matrices moved from the reference point to the link origin "
                            f"{p.tolist()} (FRD) with H(r)^T M H(r)")
        if np.any(d_quad):
            report.warn("quadratic damping is not moved to the link origin (it is exact only "
                        "at the spec's reference point)")
    # a simulator file needs a density and gravity; never assume them without a word
    for key, default, unit in (("rho", SEAWATER_RHO, "kg/m^3"), ("g", STANDARD_G, "m/s^2")):
        if fluid.get(key) is None:
            report.warn(f"the spec has no fluid.{key}: the export assumes {default:g} {unit}; "
                        f"write the spec's fluid to make it explicit")
    return Model(
        name=str(spec.get("vehicle") or "vehicle"),
        rho=float(fluid.get("rho") or SEAWATER_RHO), g=float(fluid.get("g") or STANDARD_G), d_lin=clean(d_lin), d_quad=clean(d_quad),
        m_a=clean(m_a), mass=None if rb.get("mass") is None else float(rb["mass"]),
        r_g=_clean_vec(r_g), r_b=_clean_vec(r_b), inertia_cg=clean(inertia), m_rb=clean(m_rb),
        volume=None if rb.get("volume") is None else float(rb["volume"]),
        weight=None if rb.get("weight") is None else float(rb["weight"]),
        buoyancy=None if rb.get("buoyancy") is None else float(rb["buoyancy"]),
        reference_point=dict((spec.get("frame") or {}).get("reference_point") or {}),
        dimensions=None if rb.get("dimensions") is None else tuple(
            float(x) for x in rb["dimensions"]),
        m_rb_reference=m_rb0)


def to_flu(m: np.ndarray) -> np.ndarray:
    return T_FLU @ m @ T_FLU


def vec_flu(r) -> np.ndarray:
    return np.asarray(r, float) * np.array([1.0, -1.0, -1.0]) + 0.0


SIGNIFICANT = 12
SEAWATER_RHO = 1025.0        # [kg/m^3], the export's stated default when the spec has none
STANDARD_G = 9.81            # [m/s^2]


def rounded(x: float) -> float:
    """``x`` rounded to 12 significant digits (−0 → 0)."""
    x = float(x)
    if x == 0 or not np.isfinite(x):
        return 0.0 if x == 0 else x
    return float(f"{x:.{SIGNIFICANT}g}") + 0.0


def fmt(x: float) -> str:
    """The shortest text that reads back as ``rounded(x)`` (Python's repr is shortest
    round-trip): ``0.171``, ``-13.7``, ``1e-05``; zero as ``0``."""
    r = rounded(x)
    if r == 0:
        return "0"
    # "-672", not "-672.0": every reader of these files takes an integer text as a double
    return str(int(r)) if r.is_integer() and abs(r) < 1e15 else repr(r)


def rounded_tree(obj):
    """Every float of a nested list/dict rounded (for YAML and JSON outputs)."""
    if isinstance(obj, dict):
        return {k: rounded_tree(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [rounded_tree(v) for v in obj]
    if isinstance(obj, float):
        return rounded(obj)
    return obj


def volume_of(m: Model, report: ExportReport) -> float | None:
    if m.volume is not None:
        return m.volume
    if m.buoyancy is not None:
        report.notes.append("volume = buoyancy / (rho g)")
        return m.buoyancy / (m.rho * m.g)
    return None


def cob_of(m: Model, report: ExportReport) -> np.ndarray:
    if m.r_b is not None:
        return m.r_b
    report.warn("no r_b in the spec: centre of buoyancy taken at the CG"
                if m.r_g is not None else
                "no r_b or r_g in the spec: centre of buoyancy taken at the link origin")
    return m.r_g if m.r_g is not None else np.zeros(3)


def model_document(m: Model) -> dict:
    """The JSON/MAT content: Fossen axes at the link origin, positive matrices."""
    def lst(a):
        return None if a is None else np.asarray(a, float).tolist()
    return {
        "format": "auvmodel-fossen-model",
        "conventions": {
            "frame": "Fossen body axes (x forward, y starboard, z down) at the link origin",
            "damping": "tau = -(D_L + D_Q|nu|) nu, positive D; D_Q(i,j) multiplies |nu_j| nu_j",
            "added_mass": "positive M_A = -[X_udot ...]", "units": "SI (m, s, kg, N, rad)"},
        "vehicle": m.name, "reference_point": m.reference_point,
        "rho": m.rho, "g": m.g, "mass": m.mass, "volume": m.volume, "weight": m.weight,
        "buoyancy": m.buoyancy, "r_g": lst(m.r_g), "r_b": lst(m.r_b),
        "inertia_about_cg": lst(m.inertia_cg), "M_RB": lst(m.m_rb), "M_A": lst(m.m_a),
        "D_L": lst(m.d_lin), "D_Q": lst(m.d_quad)}


def export_json(spec: dict, path, *, link_origin=None) -> ExportReport:
    report = ExportReport("json")
    m = model_of(spec, report, link_origin)
    doc = rounded_tree(model_document(m))
    doc["warnings"], doc["notes"] = report.warnings, report.notes
    write_atomic(path, json.dumps(doc, indent=2) + "\n")
    report.files.append(str(path))
    return report


def export(spec: dict, kind: ExportKind, path, **options) -> ExportReport:
    """Write ``spec`` as ``kind`` to ``path``; options go to the kind's function."""
    if kind not in EXPORT_KINDS:
        raise ExportError(f"unknown export kind '{kind}'", hint=f"one of {', '.join(KINDS)}")
    module, function, _ = EXPORT_KINDS[kind]
    fn = getattr(importlib.import_module(module), function)
    try:
        return fn(spec, Path(path), **options)
    except TypeError as exc:
        if "unexpected keyword" in str(exc):
            raise ExportError(f"{kind} export: {exc}") from None
        raise
