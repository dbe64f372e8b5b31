"""Published damping fits (literature, earlier campaigns) as sources to merge with.

YAML::

    auvmodel_published_fit: 1
    source: cfx-published
    kind: cfd                      # cfd | experiment | literature
    reference: Yang et al. 2015, Table 8
    rho: 1023.0                    # optional [kg/m^3]
    fits:
      - {dof: surge, linear: 0.0089, quadratic: 28.6, rmse: 0.01773, speed_range: [0, 0.5]}
      - {dof: yaw, direction: -1, linear: 0.0321, quadratic: 0.3513}

CSV: header ``dof,linear,quadratic`` and optionally ``direction,rmse,speed_min,speed_max``
(any order), one fit per row; source name = file stem.  Coefficients are positive D entries
in SI (N·s/m and N·s²/m², or N·m·s/rad and N·m·s²/rad² for rotations).
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

from . import schema
from .errors import ParseError
from .plausibility import check_density
from .records import PublishedFit, PublishedFits
from .registry import register_format
from .table import parse_number
from .textfile import read_text
from .yamlfile import load

FIT_KEYS = {"dof", "linear", "quadratic", "direction", "rmse", "speed_range"}


def _direction(value, fail):
    if value in (None, ""):
        return None
    try:
        d = int(float(value))
    except (TypeError, ValueError, OverflowError):      # text, or inf / nan
        d = 0
    if d not in (1, -1):
        raise fail(f"direction must be +1 or -1, not {str(value)[:20]!r}")
    return d


def read_published_yaml(path: str | Path) -> PublishedFits:
    doc = load(path)
    schema.version(doc, "auvmodel_published_fit")
    data = schema.mapping(doc, doc.data, allowed={"auvmodel_published_fit", "source", "kind",
                                                  "reference", "rho", "fits"})
    if not isinstance(data.get("fits"), list) or not data["fits"]:
        raise doc.error("'fits' must be a non-empty list", "fits")
    fits = []
    for i, item in enumerate(data["fits"]):
        schema.mapping(doc, item, "fits", i, allowed=FIT_KEYS)
        for key in ("dof", "linear", "quadratic"):
            if key not in item:
                raise doc.error(f"a fit needs '{key}'", "fits", i)
        rng = item.get("speed_range")
        if rng is not None:
            if not isinstance(rng, list) or len(rng) != 2:
                raise doc.error("speed_range must be [low, high]", "fits", i, "speed_range")
            rng = tuple(schema.number(doc, v, "fits", i, "speed_range") for v in rng)
        fits.append(PublishedFit(
            schema.dof(doc, item["dof"], "fits", i, "dof"),
            _nonneg(doc, item["linear"], "fits", i, "linear"),
            _nonneg(doc, item["quadratic"], "fits", i, "quadratic"),
            _direction(item.get("direction"),
                       lambda m: doc.error(m, "fits", i, "direction")),
            schema.number(doc, item.get("rmse"), "fits", i, "rmse", optional=True),
            rng, doc.line("fits", i)))
    return PublishedFits(str(path), "published-fit", str(data.get("source", Path(path).stem)),
                         str(data.get("kind", "literature")), data.get("reference"),
                         check_density(schema.number(doc, data.get("rho"), "rho",
                                                     positive=True, optional=True),
                                       "rho", doc.path, doc.line("rho")), tuple(fits))


def _nonneg(doc, value, *keys):
    v = schema.number(doc, value, *keys)
    if v < 0:
        raise doc.error(f"'{keys[-1]}' is negative: damping coefficients are positive D "
                        "entries (X_u = -linear)", *keys, hint="give the magnitude")
    return v


def read_published_csv(path: str | Path) -> PublishedFits:
    text = read_text(path)
    reader = csv.reader(io.StringIO(text))
    try:
        rows = list(reader)
    except csv.Error as exc:        # an unclosed quote or a field beyond csv's limit
        raise ParseError(f"not a readable CSV row ({exc})", path, max(reader.line_num, 1),
                         hint="check the quotes of the row, or re-export the table") from None
    header = [h.strip().lower() for h in rows[0]] if rows else []
    missing = {"dof", "linear", "quadratic"} - set(header)
    if missing:
        raise ParseError(f"the header lacks {', '.join(sorted(missing))}", path, 1)
    fits = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise ParseError(f"{len(row)} fields where the header has {len(header)}", path,
                             lineno, text=",".join(row))
        rec = dict(zip(header, (c.strip() for c in row)))

        def num(key, optional=False):
            if optional and not rec.get(key):
                return None
            try:
                return parse_number(rec[key])
            except (ValueError, KeyError):
                raise ParseError(f"'{key}' is not a number: {rec.get(key)!r}", path,
                                 lineno) from None
        dof = rec["dof"].lower()
        if dof not in ("surge", "sway", "heave", "roll", "pitch", "yaw"):
            raise ParseError(f"unknown DOF {rec['dof']!r}", path, lineno)
        lo, hi = num("speed_min", True), num("speed_max", True)
        fits.append(PublishedFit(
            dof, num("linear"), num("quadratic"),
            _direction(rec.get("direction"), lambda m: ParseError(m, path, lineno)),
            num("rmse", True), (lo, hi) if lo is not None and hi is not None else None, lineno))
        if fits[-1].linear < 0 or fits[-1].quadratic < 0:
            raise ParseError("negative coefficient: damping coefficients are positive D "
                             "entries (X_u = -linear)", path, lineno)
    if not fits:
        raise ParseError("no fits below the header", path, 2)
    return PublishedFits(str(path), "published-fit-csv", Path(path).stem, "literature", None,
                         None, tuple(fits))


def _sniff_yaml(lines: list[str]) -> float:
    return 1.0 if any(line.startswith("auvmodel_published_fit:") for line in lines[:40]) else 0.0


def _sniff_csv(lines: list[str]) -> float:
    if not lines:
        return 0.0
    header = {h.strip().lower() for h in lines[0].split(",")}
    return 1.0 if {"dof", "linear", "quadratic"} <= header else 0.0


register_format("published-fit", (".yaml", ".yml"), read_published_yaml, _sniff_yaml,
                description="published damping fits (YAML)", family="published-fit")
register_format("published-fit-csv", (".csv",), read_published_csv, _sniff_csv,
                description="published damping fits (CSV: dof, linear, quadratic, ...)",
                family="published-fit")
