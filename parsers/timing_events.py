"""Pool camera-timing logs, one event per row (cfd_exports.md §4.4)::

    # auvmodel timing log v1
    # video=run07.mp4 fps_nominal=25 fps_true=24.98 pool_length_m=2.50
    # run=run07 dof=surge direction=+1 command=80
    run_id,event,frame,note
    run07,start_line,112,
    run07,end_line,643,

Events: ``start_line``, ``end_line``, ``lap`` (each completed lap; the run ends at the last),
``thrust_on``.  ``# key=value`` comment lines give what the events do not: for every run,
or for one run with ``run=<id>``.  The events of each run are gathered into the same :class:`~.timing.TimingRun` a
run-per-row log gives (:mod:`.timing`), with the file line of every event.
"""
from __future__ import annotations

from pathlib import Path

from . import experiments as ex
from .errors import ParseError
from .registry import register_format
from .timing import (VERSION_LINE, TimingLog, build_run, column_units, comment_metadata,
                     head_keys, log_of_runs, require)

EVENTS = {"start_line": "frame_start", "start": "frame_start", "end_line": "frame_end",
          "end": "frame_end", "lap": "lap", "thrust_on": "frame_thrust_on"}


def read_timing_events(path: str | Path) -> TimingLog:
    """Read an event-per-row camera-timing log (cfd_exports.md §4.4)."""
    path = str(path)
    lines = ex.file_lines(path)
    h, sep, heads = ex.header(lines, path, "run_id,event,frame,note")
    glob, per_run, meta = comment_metadata(lines, path)
    keys, _ = column_units(heads, ("run", "event", "frame", "notes"), path, h + 1, lines[h])
    if not {"run", "event", "frame"} <= set(keys):
        raise ParseError("an event log needs the columns run_id, event, frame", path, h + 1,
                         text=lines[h], hint="write the header 'run_id,event,frame,note'")
    events: dict[str, list] = {}
    for lineno, text, fields in ex.data_rows(lines, h + 1, sep, len(keys), path):
        row = dict(zip(keys, (f.strip() for f in fields)))
        kind = row["event"].lower()
        if kind not in EVENTS:
            raise ParseError(f"unknown event '{row['event']}'", path, lineno, text=text,
                             hint=f"use one of {', '.join(EVENTS)}")
        events.setdefault(row["run"], []).append((EVENTS[kind], row, lineno, text))
    runs = []
    for run, evs in events.items():
        first = evs[0]
        cells = dict(glob)
        cells.update(per_run.get(run, {}))
        cells["run"] = ex.Cell(run, first[2], first[3], "run_id")
        laps, notes = [], []
        for key, row, lineno, text in evs:
            if row.get("notes"):
                notes.append(row["notes"])
            if key == "lap":
                laps.append(ex.Cell(row["frame"], lineno, text, "frame"))
                continue
            if key in cells and cells[key].column == "frame":
                raise ParseError(f"run '{run}' has a second {row['event']} event", path,
                                 lineno, text=text, hint=f"the first is on line "
                                                         f"{cells[key].line}; delete one")
            cells[key] = ex.Cell(row["frame"], lineno, text, "frame")
        if laps:
            if "frame_end" in cells and cells["frame_end"].column == "frame":
                raise ParseError(f"run '{run}' has both an end_line and lap events", path,
                                 laps[0].line, text=laps[0].row,
                                 hint="a run ends at the end line or after its laps")
            cells["frame_end"] = laps[-1]
            cells["laps"] = ex.Cell(str(len(laps)), laps[-1].line, laps[-1].row, "lap")
            cells.setdefault("dof", ex.Cell("yaw", first[2], first[3], "lap"))
            cells.pop("distance", None)
        for key, event in (("frame_start", "start_line"), ("frame_end", "end_line or lap")):
            if key not in cells:
                raise ParseError(f"run '{run}' has no {event} event", path, evs[-1][2],
                                 text=evs[-1][3], hint="log the frame of each mark crossing")
        if notes:
            cells["notes"] = ex.Cell("; ".join(notes), first[2], first[3], "note")
        require(set(cells), path, first[2], first[3], run)
        runs.append(build_run(cells, path, first[2], first[3]))
    return log_of_runs(path, "timing-events", "event-per-row", runs, h + 1, meta)


def _sniff_events(lines: list[str]) -> float:
    keys = head_keys(lines)
    versioned = any(VERSION_LINE.match(x.strip()) for x in lines[:20])
    if {"run", "event", "frame"} <= keys:
        return 1.0 if versioned else 0.9
    return 0.5 if versioned else 0.0


register_format("timing-events", (".csv",), read_timing_events, _sniff_events,
                description="pool camera-timing log, one event per row "
                            "('# auvmodel timing log v1')", family="timing-log")
