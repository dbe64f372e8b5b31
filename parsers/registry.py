"""The parser registry: one record per format, detection by option, suffix, then sniffing.

Each format module registers itself at import time (meshio's ``register_format`` pattern).
Detection never tries every reader and swallows failures: an explicit ``--format`` wins,
then a suffix that only one format claims, then the sniffers of the candidates (which read
only the first few KB); anything else is an error that lists the known formats.

A reader names the options it takes as keyword parameters, never a ``**kwargs`` catch-all
that would swallow a misspelt or misplaced option; :func:`read` passes a reader only the
options it takes and refuses the others with an error naming the format.
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

from .errors import FormatDetectionError, ParseError
from .textfile import head_lines

Sniffer = Callable[[list[str]], float]


@dataclass(frozen=True)
class Format:
    name: str
    suffixes: tuple[str, ...]
    reader: Callable[..., Any]
    sniffer: Sniffer | None
    description: str
    family: str              # "table", "residuals", "sweep-file", "published-fit", ...


_FORMATS: dict[str, Format] = {}


def register_format(name: str, suffixes: tuple[str, ...], reader: Callable[..., Any],
                    sniffer: Sniffer | None = None, *, description: str, family: str) -> None:
    if name in _FORMATS:
        raise RuntimeError(f"format {name!r} registered twice")
    if reader_options(reader) is None:
        raise RuntimeError(f"the reader of format {name!r} takes **kwargs: name its options")
    _FORMATS[name] = Format(name, tuple(s.lower() for s in suffixes), reader, sniffer,
                            description, family)


def formats() -> dict[str, Format]:
    _load_all()
    return dict(_FORMATS)


def get_format(name: str) -> Format:
    _load_all()
    try:
        return _FORMATS[name]
    except KeyError:
        raise FormatDetectionError(f"unknown format '{name}'",
                                   hint=f"known formats: {', '.join(sorted(_FORMATS))}") from None


def detect(path: str | Path, families: tuple[str, ...] | None = None) -> Format:
    """The format of a file: unique suffix, else the best-scoring sniffer, else an error.

    Sniffers of the formats that claim the suffix are asked first; when none of them
    recognises the content, every format is asked (users name Fluent report files ``.csv``).
    """
    _load_families(families)
    pool = [f for f in _FORMATS.values() if families is None or f.family in families]
    suffix = Path(path).suffix.lower()
    by_suffix = [f for f in pool if suffix and suffix in f.suffixes]
    if len(by_suffix) == 1 and by_suffix[0].sniffer is None:
        return by_suffix[0]
    lines = head_lines(path)
    if not any(line.strip() for line in lines):
        raise FormatDetectionError("the file is empty", path, 1,
                                   hint="re-export it from the solver")
    # every sniffer is asked (users name Fluent report files .csv); a format that claims
    # the suffix wins a tie
    scored = sorted(((f.sniffer(lines) + (0.01 if f in by_suffix else 0.0), f.name)
                     for f in pool if f.sniffer), reverse=True)
    if scored and scored[0][0] > 0.01:
        tied = [name for score, name in scored if score == scored[0][0]]
        if len(tied) > 1:
            raise FormatDetectionError(f"the file could be any of {', '.join(tied)}", path,
                                       hint="name one with --format")
        return _FORMATS[tied[0]]
    raise FormatDetectionError(
        "no known format matches this file", path, 1, text=lines[0],
        hint=f"name one with --format: {', '.join(sorted(f.name for f in pool))}")


@lru_cache(maxsize=None)
def reader_options(reader: Callable[..., Any]) -> tuple[str, ...] | None:
    """The keyword options a reader takes (its parameters after the path), or None when it
    has a ``**kwargs`` catch-all."""
    params = list(inspect.signature(reader).parameters.values())[1:]
    if any(p.kind is p.VAR_KEYWORD for p in params):
        return None
    return tuple(p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY))


def read(path: str | Path, format: str | None = None, families: tuple[str, ...] | None = None,
         **options) -> Any:
    """Read a file with its detected (or the named) format.

    ``options`` go to the format's reader.  One given as ``None`` counts as not given (a
    caller passes its optional settings on unchanged); any other option the reader does not
    take is refused with a :class:`ParseError` naming the format and the options it takes.
    """
    fmt = get_format(format) if format else detect(path, families)
    if families is not None and fmt.family not in families:
        raise FormatDetectionError(f"format '{fmt.name}' holds {fmt.family}, not "
                                   f"{' or '.join(families)}", path)
    given = {k: v for k, v in options.items() if v is not None}
    takes = reader_options(fmt.reader)
    if takes is not None:
        refused = sorted(k for k in given if k not in takes)
        if refused:
            names = ", ".join(f"'{k}'" for k in refused)
            plural = "s" if len(refused) > 1 else ""
            raise ParseError(f"format '{fmt.name}' takes no option{plural} {names}", path,
                             hint=(f"its options are {', '.join(takes)}" if takes else
                                   "it takes no options"))
    return fmt.reader(path, **given)


# The modules that register each family: a detection restricted to some families imports
# only theirs, so that a small command does not pay for every format's module at start-up
# (tests/test_light_imports.py checks this table against the full registry).
_FAMILY_MODULES: dict[str, tuple[str, ...]] = {
    "table": ("dialects",), "report": ("dialects",), "residuals": ("fluent_transcript",),
    "sweep-file": ("sweepfile",), "published-fit": ("published_fit",),
    "added-mass": ("mcc", "wamit"), "mesh-study": ("mesh_table",),
    "decay-setup": ("decay_setup",), "track": ("tracks",),
    "timing-log": ("timing", "timing_events"), "thrust-table": ("thrust",),
    "thrust-schedule": ("thrust_schedule",), "propeller-thrust": ("propeller_thrust",),
    "thruster-layout": ("thruster_layout",), "waypoints": ("waypoints",),
    "hydrostatics": ("wamit_files",), "mesh": ("wamit_files",), "wamit-out": ("wamit_files",),
    "simulator-model": ("model_files", "simulator_models"),
    "trajectory-log": ("mavlink_tlog", "ros2_bag", "trajectory_log"),
}


def _load_families(families: tuple[str, ...] | None) -> None:
    if families is None or any(f not in _FAMILY_MODULES for f in families):
        _load_all()
        return
    import importlib
    for module in sorted({m for f in families for m in _FAMILY_MODULES[f]}):
        importlib.import_module(f"{__package__}.{module}")


def _load_all() -> None:
    # Importing the format modules registers them; kept here so that `import
    # auvmodel.parsers.registry` alone gives the full registry.
    from . import (decay_setup, dialects, fluent_transcript, mcc, mesh_table,  # noqa: F401
                   published_fit, sweepfile, thrust, thrust_schedule, timing, timing_events,
                   tracks, wamit, waypoints)
    from . import propeller_thrust, thruster_layout  # noqa: F401  (thrusters)
    from . import model_files, simulator_models  # noqa: F401  (simulator model imports)
    from . import mavlink_tlog, ros2_bag, trajectory_log  # noqa: F401  (free-running logs)
