"""Marker tracks from video tracking: Tracker (Open Source Physics) data exports, Tracker
AutoTracker match tables, DLTdv ``*xypts.csv`` files and plain ``frame,x,y`` CSV files.

Coordinates are kept raw, with their unit (``"px"``, a length unit, or ``None`` when the
tool calibrated them but does not write the unit, as Tracker) and the y-axis convention
(``y_up``: Tracker's axes point up; DLTdv8 image rows point down, DLTdv5/Argus up — not
stated in the file, so ``None`` unless the user says); scaling and angles are pipeline work.
Non-finite or empty coordinate cells are gaps (NaN), never errors; text that is not a
number is an error with its line.  cfd_exports.md §4.1–4.3 describes the formats.

Frames: a ``frame`` column when the file has one, else the row index (DLTdv: row k = frame
k, from 1; Tracker without a frame column: from 0, ``frame_source = "row"``).  Tracker's
``t`` is kept in ``t`` [s] but comes from the clip's typed-in frame rate: prefer frames and
the measured rate.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Mapping

import numpy as np

from . import experiments as ex
from .errors import ParseError, UnitError
from .records import frozen_array
from .registry import register_format
from .units import lookup

MIN_TRACK_POINTS = 3                  # finite (x, y) points a track needs to be usable
PIXELS = ("px", "pixel", "pixels", "pix")
_DLT = re.compile(r"^pt(\d+)_cam(\d+)_([XY])$")
FrameSource = Literal["column", "row"]


@dataclass(frozen=True, eq=False)
class Track:
    """One marker's positions per frame; NaN in x and y marks a gap (any non-finite cell).

    frames: frame numbers [-]; x, y: raw coordinates [``unit``]; lines: file line of each
    point; t: the file's time column [s] or None.
    """
    name: str
    path: str
    format: str
    frames: np.ndarray
    x: np.ndarray
    y: np.ndarray
    lines: np.ndarray
    unit: str | None
    y_up: bool | None
    header_line: int
    frame_source: FrameSource = "column"
    t: np.ndarray | None = None
    columns: tuple[str, str] = ("x", "y")

    def __post_init__(self):
        for name, dtype in (("frames", np.int64), ("x", float), ("y", float),
                            ("lines", np.int64)):
            values = np.array(getattr(self, name), dtype=dtype)
            if name in ("x", "y"):
                values[~np.isfinite(values)] = np.nan       # Infinity too is a gap
            object.__setattr__(self, name, frozen_array(values, dtype))
        if self.t is not None:
            object.__setattr__(self, "t", frozen_array(self.t))

    @property
    def finite(self) -> np.ndarray:
        """True where both coordinates are finite (not a gap)."""
        return np.isfinite(self.x) & np.isfinite(self.y)

    @property
    def n_finite(self) -> int:
        return int(self.finite.sum())

    @property
    def unit_factor(self) -> float | None:
        """Metres per unit when ``unit`` is a length unit; None for pixels or unknown."""
        u = lookup(self.unit) if self.unit not in (None, "px") else None
        return None if u is None else u.factor

    def check_usable(self) -> "Track":
        """The track itself, or an error naming its header line when it has fewer than
        :data:`MIN_TRACK_POINTS` finite points."""
        n = self.n_finite
        if n >= MIN_TRACK_POINTS:
            return self
        what = ("no finite point (every x, y cell is NaN or empty)" if n == 0 else
                f"only {n} finite point{'s' if n > 1 else ''} (lines "
                f"{', '.join(str(v) for v in self.lines[self.finite])})")
        raise ParseError(f"track '{self.name}' has {what}; at least {MIN_TRACK_POINTS} are "
                         "needed", self.path, self.header_line,
                         hint="digitise the marker in more frames, or choose another track")

    def isclose(self, other: "Track", rtol: float = 1e-12) -> bool:
        return (self.name == other.name and self.unit == other.unit
                and self.y_up == other.y_up and np.array_equal(self.frames, other.frames)
                and all(np.allclose(a, b, rtol=rtol, atol=0.0, equal_nan=True)
                        for a, b in ((self.x, other.x), (self.y, other.y))))


@dataclass(frozen=True)
class TrackSet:
    """The tracks of one file (Tracker ``#multi:``, DLTdv points, AutoTracker masses)."""
    path: str
    format: str
    tracks: tuple[Track, ...]
    meta: Mapping[str, str] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.tracks)

    def track(self, name: str | None = None) -> Track:
        """The named (or the only) track, checked to be usable."""
        if name is None:
            if len(self.tracks) != 1:
                raise ParseError(f"the file holds {len(self.tracks)} tracks", self.path,
                                 hint=f"name one of {', '.join(self.names)}")
            return self.tracks[0].check_usable()
        for t in self.tracks:
            if t.name == name:
                return t.check_usable()
        raise ParseError(f"no track '{name}' in the file", self.path,
                         hint=f"the tracks are {', '.join(self.names)}")


def _unit(unit: str | None, path: str, line: int | None) -> str | None:
    if unit is None:
        return None
    if unit.strip().lower() in PIXELS:
        return "px"
    u = lookup(unit)
    if u is None or u.dimension != "length":
        raise UnitError(f"'{unit}' is not a length unit or px", path, line,
                        hint="give px, m, cm or mm")
    return u.symbol


def _set(path, fmt, tracks, meta=None) -> TrackSet:
    if not tracks:
        raise ParseError("no x, y track in the file", path, 1,
                         hint="export the position columns x and y")
    usable = [t for t in tracks if t.n_finite >= MIN_TRACK_POINTS]
    if not usable:
        tracks[0].check_usable()
    return TrackSet(path, fmt, tuple(tracks), dict(meta or {}))


def _columns(lines, start, sep, n, path, decimal=".", what=None):
    """Numeric data below a header: (values (rows, n) with NaN gaps, file lines)."""
    rows, nums = [], []
    for lineno, text, fields in ex.data_rows(lines, start, sep, n, path):
        rows.append(lineno)
        nums.append([ex.number(f, path, lineno, f"column {j + 1}" if what is None else
                               f"column '{what[j]}'", text, decimal)
                     for j, f in enumerate(fields)])
    if not rows:
        raise ParseError("the header has no data rows below it", path, start + 1,
                         hint="export the track's data rows")
    return np.array(nums, dtype=float).reshape(len(rows), n), np.array(rows, dtype=np.int64)


MAX_FRAME = 1e9                 # 1e9 frames: over a year of video at 30 fps


def _frames(col, lines, path, name) -> np.ndarray:
    bad = ~np.isfinite(col) | (col != np.round(col))
    if bad.any():
        k = int(np.argmax(bad))
        raise ParseError(f"{name}: frame '{col[k]:g}' is not a whole number", path,
                         int(lines[k]), hint="frames are integers; gaps go in x and y")
    big = np.abs(col) > MAX_FRAME           # range-checked before the int64 cast
    if big.any():
        k = int(np.argmax(big))
        raise ParseError(f"{name}: frame '{col[k]:g}' is beyond any video (more than "
                         f"{MAX_FRAME:.0e} frames)", path, int(lines[k]),
                         hint="repair the frame column")
    if (np.diff(col) <= 0).any():
        k = int(np.argmax(np.diff(col) <= 0)) + 1
        raise ParseError(f"{name}: frame {col[k]:g} does not increase", path, int(lines[k]),
                         hint="sort the rows by frame and delete repeated frames")
    return col.astype(np.int64)


def _times(col, lines, path, name) -> np.ndarray:
    """A track's time column: finite and increasing (rows out of order would be fitted as
    a motion that never happened)."""
    bad = ~np.isfinite(col)
    if bad.any():
        k = int(np.argmax(bad))
        raise ParseError(f"{name}: time '{col[k]:g}' is not a finite number", path,
                         int(lines[k]), hint="repair the t column")
    if (np.diff(col) <= 0).any():
        k = int(np.argmax(np.diff(col) <= 0)) + 1
        raise ParseError(f"{name}: time {col[k]:g} does not increase", path, int(lines[k]),
                         hint="sort the rows by time and delete repeated rows")
    return col


# --- Tracker (Open Source Physics) data export -----------------------------------------------

def read_tracker(path: str | Path, unit: str | None = None, y_up: bool | None = None
                 ) -> TrackSet:
    """Tracker File ▸ Export ▸ Data: a track-name line and a column line (or a ``#multi:``
    line, a track-name row and a column row), then rows; tab, comma, semicolon or space
    delimited, decimal point or comma."""
    path = str(path)
    lines = ex.file_lines(path)
    i = ex.first_content(lines, comments=False)
    if i < 0:
        raise ParseError("the file is empty", path, 1, hint="re-export the data from Tracker")
    multi = lines[i].strip().lower().startswith("#multi")
    if multi:
        i += 1
    if i + 1 >= len(lines):
        raise ParseError("expected a track-name line and a column line", path, i + 1,
                         hint="export with Tracker's File > Export > Data")
    head = lines[i + 1]
    sep = ex.sniff_sep(head)
    heads = [h.strip() for h in ex.split_fields(head, sep)]
    n = len(heads)
    if multi:
        names = ex.split_fields(lines[i], sep, n)
        starts = [(j, nm.strip()) for j, nm in enumerate(names) if nm.strip()]
    else:
        starts = [(0, lines[i].strip())]
    decimal = ex.decimal_of(lines, i + 2, sep)
    data, rows = _columns(lines, i + 2, sep, n, path, decimal, heads)
    shared = {h.lower(): j for j, h in enumerate(heads[:starts[0][0]])} if multi else {}
    tracks, meta = [], {"delimiter": sep, "decimal": decimal}
    for k, (j0, name) in enumerate(starts):
        j1 = starts[k + 1][0] if k + 1 < len(starts) else n
        cols = dict(shared)
        cols.update({heads[j].lower(): j for j in range(j0, j1)})
        if "x" not in cols or "y" not in cols:
            continue                                  # a velocity- or angle-only track
        fr = cols.get("frame")
        frames = (_frames(data[:, fr], rows, path, name) if fr is not None
                  else np.arange(len(rows)))
        t = _times(data[:, cols["t"]], rows, path, name) if "t" in cols else None
        tracks.append(Track(name, path, "tracker-text", frames, data[:, cols["x"]],
                            data[:, cols["y"]], rows, _unit(unit, path, i + 2),
                            True if y_up is None else y_up, i + 2,
                            "column" if fr is not None else "row", t))
    return _set(path, "tracker-text", tracks, meta)


def _sniff_tracker(lines: list[str]) -> float:
    i = ex.first_content(lines, comments=False)
    if i < 0 or i + 2 >= len(lines):
        return 0.0
    if lines[i].strip().lower().startswith("#multi"):
        return 1.0
    name, head = lines[i].strip(), lines[i + 1]
    if name.startswith("#") or any(c in name for c in "\t,;"):
        return 0.0                    # a comment, or a header line: not a track name
    heads = [h.strip().lower() for h in ex.split_fields(head, ex.sniff_sep(head))]
    return 0.9 if {"x", "y"} <= set(heads) else 0.0


# --- Tracker AutoTracker match table (name_position groups) --------------------------------------

def read_autotracker(path: str | Path, unit: str | None = None, y_up: bool | None = None
                     ) -> TrackSet:
    """Groups of ``frame,score,x_target,y_target`` under ``<name>_position``, separated by
    an empty column; rows where the match was lost have empty x and y."""
    path = str(path)
    lines = ex.file_lines(path)
    i = ex.first_content(lines)
    if i < 0 or i + 1 >= len(lines):
        raise ParseError("expected a track-name row and a column row", path, i + 2 if i >= 0
                         else 1, hint="export the AutoTracker table again")
    heads = [h.strip() for h in ex.split_fields(lines[i + 1], ",")]
    names = ex.split_fields(lines[i], ",")
    names += [""] * (len(heads) - len(names))
    data, rows = _columns(lines, i + 2, ",", len(heads), path, what=heads)
    starts = [j for j, nm in enumerate(names) if nm.strip()]
    tracks = []
    for k, j0 in enumerate(starts):
        j1 = starts[k + 1] if k + 1 < len(starts) else len(heads)
        cols = {heads[j].lower(): j for j in range(j0, j1) if heads[j]}
        name = re.sub(r"_position$", "", names[j0].strip())
        missing = [c for c in ("frame", "x_target", "y_target") if c not in cols]
        if missing:
            raise ParseError(f"track '{name}' has no {', '.join(missing)} column", path,
                             i + 2, text=lines[i + 1], hint="export frame, x and y columns")
        present = np.isfinite(data[:, cols["frame"]])
        frames = _frames(data[present, cols["frame"]], rows[present], path, name)
        tracks.append(Track(name, path, "tracker-autotracker", frames,
                            data[present, cols["x_target"]], data[present, cols["y_target"]],
                            rows[present], _unit(unit, path, i + 2),
                            True if y_up is None else y_up, i + 2, "column", None,
                            ("x_target", "y_target")))
    return _set(path, "tracker-autotracker", tracks)


def _sniff_autotracker(lines: list[str]) -> float:
    i = ex.first_content(lines)
    if i < 0 or i + 1 >= len(lines) or "_position" not in lines[i]:
        return 0.0
    heads = {h.strip().lower() for h in lines[i + 1].split(",")}
    return 1.0 if {"frame", "x_target", "y_target"} <= heads else 0.0


# --- DLTdv xypts ---------------------------------------------------------------------------

def read_dltdv(path: str | Path, unit: str | None = None, y_up: bool | None = None
               ) -> TrackSet:
    """DLTdv ``*xypts.csv``: ``ptN_camM_X,ptN_camM_Y`` pairs, row k = frame k (from 1),
    pixel coordinates, ``NaN`` where a point was not digitised."""
    path = str(path)
    lines = ex.file_lines(path)
    i = ex.first_content(lines)
    if i < 0:
        raise ParseError("the file is empty", path, 1, hint="save the points again in DLTdv")
    heads = [h.strip().strip('"') for h in lines[i].split(",")]
    pairs: dict[str, dict[str, int]] = {}
    for j, h in enumerate(heads):
        m = _DLT.match(h)
        if not m:
            raise ParseError(f"column '{h}' is not ptN_camM_X or ptN_camM_Y", path, i + 1,
                             text=lines[i], hint="this reader takes DLTdv xypts files")
        pairs.setdefault(f"pt{m.group(1)}_cam{m.group(2)}", {})[m.group(3)] = j
    data, rows = _columns(lines, i + 1, ",", len(heads), path, what=heads)
    frames = np.arange(1, len(rows) + 1)
    tracks = []
    for name, cols in pairs.items():
        if set(cols) != {"X", "Y"}:
            raise ParseError(f"point '{name}' lacks its {'Y' if 'X' in cols else 'X'} column",
                             path, i + 1, text=lines[i])
        tracks.append(Track(name, path, "dltdv-xypts", frames, data[:, cols["X"]],
                            data[:, cols["Y"]], rows, _unit(unit, path, i + 1) or "px", y_up,
                            i + 1, "row", None, (heads[cols["X"]], heads[cols["Y"]])))
    return _set(path, "dltdv-xypts", tracks)


def _sniff_dltdv(lines: list[str]) -> float:
    i = ex.first_content(lines)
    return 1.0 if i >= 0 and _DLT.match(lines[i].split(",")[0].strip().strip('"')) else 0.0


# --- plain frame,x,y ---------------------------------------------------------------------------

def read_plain_track(path: str | Path, unit: str | None = None, y_up: bool | None = None
                     ) -> TrackSet:
    """``frame,x,y`` (any order, optional ``t`` [s] and units such as ``x (px)``); ``#``
    comment lines may say ``y_up: true`` and ``unit: px``; the track is named after the file."""
    path = str(path)
    lines = ex.file_lines(path)
    h = ex.first_content(lines)
    if h < 0:
        raise ParseError("the file is empty", path, 1, hint="write the header 'frame,x,y'")
    meta = {}
    for line in lines[:h]:
        meta.update(ex.metadata(line))
    sep = ex.sniff_sep(lines[h])
    heads = [f.strip().strip('"') for f in ex.split_fields(lines[h], sep)]
    split = [ex.header_unit(f) for f in heads]
    names = [nm.lower() for nm, _ in split]
    missing = [c for c in ("frame", "x", "y") if c not in names]
    if missing:
        raise ParseError(f"no {', '.join(missing)} column", path, h + 1, text=lines[h],
                         hint="write the header 'frame,x,y'")
    units = {split[names.index(c)][1] for c in ("x", "y")}
    if len(units) > 1:
        raise UnitError(f"x and y have different units ({', '.join(map(str, units))})", path,
                        h + 1, text=lines[h], hint="give both in one unit")
    file_unit = units.pop() or meta.get("unit")
    if unit is not None and file_unit is not None and _unit(unit, path, h + 1) != \
            _unit(file_unit, path, h + 1):
        raise UnitError(f"unit '{unit}' given, the file says '{file_unit}'", path, h + 1,
                        hint="give the unit in one place")
    if y_up is None and "y_up" in meta:
        y_up = meta["y_up"].lower() in ("true", "yes", "1")
    decimal = ex.decimal_of(lines, h + 1, sep)
    data, rows = _columns(lines, h + 1, sep, len(heads), path, decimal, heads)
    name = Path(path).stem
    frames = _frames(data[:, names.index("frame")], rows, path, name)
    t = None
    if "t" in names:
        t_unit = split[names.index("t")][1]
        factor = 1.0 if t_unit is None else ex.unit_factor(t_unit, ("time",), path, h + 1,
                                                           "t")[0]
        t = data[:, names.index("t")] * factor
    track = Track(name, path, "plain-track", frames, data[:, names.index("x")],
                  data[:, names.index("y")], rows, _unit(unit or file_unit, path, h + 1),
                  y_up, h + 1, "column", t,
                  (heads[names.index("x")], heads[names.index("y")]))
    return _set(path, "plain-track", [track], meta)


def _sniff_plain(lines: list[str]) -> float:
    h = ex.first_content(lines)
    if h < 0:
        return 0.0
    names = [ex.header_unit(f)[0].lower()
             for f in ex.split_fields(lines[h], ex.sniff_sep(lines[h]))]
    return 0.9 if {"frame", "x", "y"} <= set(names) and len(names) <= 4 else 0.0


for _name, _suffixes, _reader, _sniffer, _desc in [
        ("tracker-text", (".txt", ".tsv", ".csv"), read_tracker, _sniff_tracker,
         "Tracker (Open Source Physics) data export: track-name line, column line, rows"),
        ("tracker-autotracker", (".csv",), read_autotracker, _sniff_autotracker,
         "Tracker AutoTracker match table (name_position groups of frame,score,x,y)"),
        ("dltdv-xypts", (".csv",), read_dltdv, _sniff_dltdv,
         "DLTdv xypts.csv (ptN_camM_X/Y pixel coordinates, one row per frame)"),
        ("plain-track", (".csv", ".tsv", ".txt"), read_plain_track, _sniff_plain,
         "plain marker track: frame,x,y CSV (optional t, units in the header)")]:
    register_format(_name, _suffixes, _reader, _sniffer, description=_desc, family="track")
