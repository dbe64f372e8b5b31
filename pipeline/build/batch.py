"""Run many jobs, in one process or in a process pool, and report them together.

A :class:`Job` names its function as an importable ``"module:function"`` string, so the
worker imports it by name: nothing but the job itself crosses the process boundary, and the
pool works with the ``spawn`` start method (the default on macOS and Windows, and the one
used here everywhere).  The function returns a dict summary or raises.

The batch goes on past failing jobs.  Each job ends in one of three states:

* ``ok`` -- the function returned;
* ``failed`` -- it raised.  An :class:`~auvmodel.parsers.errors.AuvModelError` is *bad input*
  (its ``path:line`` is kept); anything else is an *internal error* (with a traceback
  summary);
* ``gate-failed`` -- it returned ``{"gates": [{"name", "passed", "detail"}, ...]}`` with a
  gate that did not pass.

Failures with the same kind, exception type and message (file paths removed) are grouped
into one line with a count and the job names.  The exit code is 1 when any job failed
(bad input or a crash), else 3 when any quality gate failed, else 0.
"""
from __future__ import annotations

import importlib
import json
import math
import multiprocessing
import re
import time
import traceback
import xml.etree.ElementTree as ET
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any, Callable

from auvmodel.parsers.errors import AuvModelError, ParseError

OK, FAILED, GATE_FAILED = "ok", "failed", "gate-failed"
BAD_INPUT, INTERNAL = "bad input", "internal error"
EXIT_OK, EXIT_FAILED, EXIT_GATE = 0, 1, 3


@dataclass(frozen=True)
class Job:
    """One unit of work: ``function`` is ``"package.module:function"``, called with
    ``**kwargs`` (which must pickle)."""
    name: str
    function: str
    kwargs: dict = field(default_factory=dict)


@dataclass(frozen=True)
class JobResult:
    """``summary`` is the returned dict (ok and gate-failed); ``error`` (failed) holds
    kind, type, message, where (``path:line`` or None) and traceback (internal errors)."""
    name: str
    status: str
    seconds: float
    summary: dict | None = None
    error: dict | None = None

    @property
    def failed_gates(self) -> list[dict]:
        gates = (self.summary or {}).get("gates") or []
        return [g for g in gates if isinstance(g, dict) and not g.get("passed")]

    def as_dict(self) -> dict:
        out: dict[str, Any] = {"name": self.name, "status": self.status,
                               "seconds": round(self.seconds, 6)}
        if self.error is not None:
            out["error"] = {k: v for k, v in self.error.items() if k != "grouping_message"}
        else:
            out["summary"] = self.summary
        return out


@dataclass(frozen=True)
class FailureGroup:
    kind: str
    type: str
    message: str
    jobs: tuple[str, ...]
    where: tuple[str | None, ...]
    traceback: str | None = None

    @property
    def count(self) -> int:
        return len(self.jobs)

    def line(self) -> str:
        names = ", ".join(n if w is None else f"{n} ({w})" for n, w in zip(self.jobs, self.where))
        return f"{self.count} x {self.kind}: {self.type}: {self.message} -- {names}"

    def as_dict(self) -> dict:
        return {"kind": self.kind, "type": self.type, "message": self.message,
                "count": self.count, "jobs": list(self.jobs), "where": list(self.where),
                "traceback": self.traceback}


@dataclass(frozen=True)
class BatchResult:
    results: tuple[JobResult, ...]
    seconds: float
    jobs_n: int

    def __getitem__(self, name: str) -> JobResult:
        for r in self.results:
            if r.name == name:
                return r
        raise KeyError(name)

    @property
    def counts(self) -> dict[str, int]:
        return {s: sum(r.status == s for r in self.results) for s in (OK, FAILED, GATE_FAILED)}

    @property
    def exit_code(self) -> int:
        counts = self.counts
        if counts[FAILED]:
            return EXIT_FAILED
        if counts[GATE_FAILED]:
            return EXIT_GATE
        return EXIT_OK

    def failure_groups(self) -> list[FailureGroup]:
        """Failures grouped by (kind, exception type, message without paths), in job order."""
        groups: dict[tuple, list[JobResult]] = {}
        for r in self.results:
            if r.status == FAILED:
                e = r.error
                groups.setdefault((e["kind"], e["type"], e["grouping_message"]), []).append(r)
        return [FailureGroup(kind, typ, msg, tuple(r.name for r in rs),
                             tuple(r.error.get("where") for r in rs),
                             rs[0].error.get("traceback"))
                for (kind, typ, msg), rs in groups.items()]

    def gate_failures(self) -> list[dict]:
        return [{"job": r.name, "gate": g.get("name"), "detail": g.get("detail")}
                for r in self.results if r.status == GATE_FAILED for g in r.failed_gates]

    def summary_table(self) -> str:
        """A text report: one row per job, then grouped failures, then failed gates."""
        width = max([len("job")] + [len(r.name) for r in self.results])
        lines = [f"{'job':<{width}}  {'status':<11}  {'seconds':>8}  note",
                 f"{'-' * width}  {'-' * 11}  {'-' * 8}  ----"]
        for r in self.results:
            if r.status == FAILED:
                note = f"{r.error['kind']}: {r.error['where'] + ': ' if r.error.get('where') else ''}" \
                       f"{r.error['type']}"
            elif r.status == GATE_FAILED:
                note = "gate " + ", ".join(str(g.get("name")) for g in r.failed_gates)
            else:
                note = ""
            lines.append(f"{r.name:<{width}}  {r.status:<11}  {r.seconds:8.3f}  {note}".rstrip())
        c = self.counts
        lines.append(f"{len(self.results)} jobs: {c[OK]} ok, {c[FAILED]} failed, "
                     f"{c[GATE_FAILED]} gate-failed in {self.seconds:.2f} s "
                     f"(jobs_n={self.jobs_n}); exit code {self.exit_code}")
        groups = self.failure_groups()
        if groups:
            lines.append("failures:")
            for g in groups:
                lines.append("  " + g.line())
                if g.traceback:
                    lines.extend("    " + t for t in g.traceback.splitlines())
        gates = self.gate_failures()
        if gates:
            lines.append("quality gates failed:")
            for g in gates:
                detail = f": {g['detail']}" if g["detail"] not in (None, "") else ""
                lines.append(f"  {g['job']}: {g['gate']}{detail}")
        return "\n".join(lines) + "\n"

    def as_dict(self) -> dict:
        c = self.counts
        return {"jobs": len(self.results), "ok": c[OK], "failed": c[FAILED],
                "gate_failed": c[GATE_FAILED], "exit_code": self.exit_code,
                "seconds": round(self.seconds, 6), "jobs_n": self.jobs_n,
                "results": [r.as_dict() for r in self.results],
                "failures": [g.as_dict() for g in self.failure_groups()],
                "gate_failures": self.gate_failures()}

    def as_json(self) -> str:
        """Strict JSON (NaN and infinities become the strings "nan", "inf", "-inf")."""
        return json.dumps(_jsonable(self.as_dict()), indent=2, allow_nan=False) + "\n"

    def junit_xml(self) -> str:
        """JUnit XML: one <testcase> per job, a <failure> for failed and gate-failed jobs."""
        c = self.counts
        suites = ET.Element("testsuites", name="auvmodel batch", tests=str(len(self.results)),
                            failures=str(c[FAILED] + c[GATE_FAILED]), errors="0",
                            time=f"{self.seconds:.3f}")
        suite = ET.SubElement(suites, "testsuite", name="auvmodel batch",
                              tests=str(len(self.results)),
                              failures=str(c[FAILED] + c[GATE_FAILED]), errors="0",
                              skipped="0", time=f"{self.seconds:.3f}")
        for r in self.results:
            case = ET.SubElement(suite, "testcase", classname="auvmodel.batch", name=r.name,
                                 time=f"{r.seconds:.3f}")
            if r.status == FAILED:
                e = r.error
                where = f"{e['where']}: " if e.get("where") else ""
                fail = ET.SubElement(case, "failure", type=e["kind"],
                                     message=_xml_safe(f"{where}{e['type']}: {e['message']}"))
                fail.text = _xml_safe(e.get("traceback") or e["text"])
            elif r.status == GATE_FAILED:
                gates = r.failed_gates
                fail = ET.SubElement(case, "failure", type="quality gate",
                                     message=_xml_safe("gate failed: " + ", ".join(
                                         str(g.get("name")) for g in gates)))
                fail.text = _xml_safe("\n".join(f"{g.get('name')}: {g.get('detail')}"
                                                for g in gates))
        ET.indent(suites)
        return ('<?xml version="1.0" encoding="utf-8"?>\n'
                + ET.tostring(suites, encoding="unicode") + "\n")


# --- running ---------------------------------------------------------------------------

def run_batch(jobs: list[Job], jobs_n: int = 1,
              progress: Callable[[int, int, JobResult], None] | None = None,
              scheduler=None) -> BatchResult:
    """Run every job; ``jobs_n`` > 1 uses a spawn process pool of that many workers;
    ``scheduler`` (an address, or a dask.distributed Client/cluster) submits the jobs to a
    dask.distributed cluster instead (extra ``dist``; no home-made scheduler).

    ``progress(done, total, result)`` is called in this process as each job ends (in
    completion order); the results are always in job order.
    """
    if jobs_n < 1:
        raise ValueError("jobs_n must be at least 1")
    names = [j.name for j in jobs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise AuvModelError(f"job names must be unique; repeated: {', '.join(dup)}",
                            hint="give every job its own name")
    start = time.perf_counter()
    total = len(jobs)
    results: list[JobResult | None] = [None] * total
    if scheduler is not None:
        _run_on_dask(jobs, scheduler, results, progress)
    elif jobs_n == 1 or total <= 1:
        for i, job in enumerate(jobs):
            results[i] = run_job(job)
            if progress is not None:
                progress(i + 1, total, results[i])
    else:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(jobs_n, total), mp_context=ctx) as pool:
            futures = {pool.submit(run_job, job): i for i, job in enumerate(jobs)}
            done = 0
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    results[i] = fut.result()
                except BrokenProcessPool as exc:      # a worker died (killed, out of memory)
                    results[i] = _crash(jobs[i], exc, "the worker process died")
                except Exception as exc:              # the result did not pickle, ...
                    results[i] = _crash(jobs[i], exc, "the job's result could not be returned")
                done += 1
                if progress is not None:
                    progress(done, total, results[i])
    return BatchResult(tuple(results), time.perf_counter() - start, jobs_n)


def _run_on_dask(jobs, scheduler, results, progress) -> None:
    try:
        from dask.distributed import Client, as_completed as dask_completed
    except ImportError:
        raise AuvModelError("running on a cluster needs dask.distributed",
                            hint="install the dist extra: pip install 'auvmodel[dist]'") from None
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    try:
        futures = client.map(run_job, jobs, key=[f"auvmodel-{j.name}" for j in jobs],
                             pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        done = 0
        for fut in dask_completed(futures):
            i = index[fut.key]
            try:
                results[i] = fut.result()
            except Exception as exc:              # a worker died or the result was lost
                results[i] = _crash(jobs[i], exc, "the cluster lost the job")
            done += 1
            if progress is not None:
                progress(done, len(jobs), results[i])
    finally:
        if own:
            client.close()


def run_job(job: Job) -> JobResult:
    """Run one job in this process; never raises for the job's own errors."""
    t0 = time.perf_counter()
    try:
        func = resolve(job.function)
        summary = func(**job.kwargs)
        if summary is None:
            summary = {}
        if not isinstance(summary, dict):
            raise TypeError(f"job function {job.function} returned "
                            f"{type(summary).__name__}, not a dict summary")
        summary = _jsonable(summary)
    except Exception as exc:                          # noqa: BLE001 -- the batch goes on
        return JobResult(job.name, FAILED, time.perf_counter() - t0, error=_error_info(exc))
    seconds = time.perf_counter() - t0
    gates = summary.get("gates") or []
    failed = isinstance(gates, list) and any(
        not (isinstance(g, dict) and g.get("passed")) for g in gates)
    return JobResult(job.name, GATE_FAILED if failed else OK, seconds, summary=summary)


def resolve(function: str) -> Callable:
    """The callable named by ``"package.module:function"`` (dots allowed after the colon)."""
    module, sep, attr = function.partition(":")
    if not sep or not module or not attr:
        raise AuvModelError(f"job function {function!r} is not 'module:function'",
                            hint="write it as package.module:function")
    obj: Any = importlib.import_module(module)
    for part in attr.split("."):
        obj = getattr(obj, part)
    if not callable(obj):
        raise AuvModelError(f"job function {function!r} is not callable")
    return obj


_PATH_RE = re.compile(
    r"(?:[A-Za-z]:)?[\w.~+-]*(?:[\\/][\w.+-]+)+\.[A-Za-z]\w*"   # dir/file.ext, C:\\d\\f.ext
    r"|(?<![\w/])(?:[A-Za-z]:[\\/]|/)(?:[\w.+-]+[\\/]?)+"      # absolute paths
    r"|\b[\w+-]+\.(?:csv|txt|ya?ml|json|dat|out|log|stl|obj|msh|nc|xlsx?)\b")  # file.ext


def strip_paths(text: str) -> str:
    """``text`` with file paths replaced by ``<path>`` (so equal errors group together)."""
    return _PATH_RE.sub("<path>", text)


def _error_info(exc: BaseException) -> dict:
    if isinstance(exc, AuvModelError):
        where = None
        if exc.path is not None:
            where = exc.path if exc.line is None else f"{exc.path}:{exc.line}"
        message = exc.message + (f"; {exc.hint}" if exc.hint else "")
        return {"kind": BAD_INPUT, "type": type(exc).__name__, "message": message,
                "where": where, "text": str(exc), "traceback": None,
                "grouping_message": strip_paths(message)}
    message = str(exc) or type(exc).__name__
    return {"kind": INTERNAL, "type": type(exc).__name__, "message": message, "where": None,
            "text": message, "traceback": _traceback_summary(exc),
            "grouping_message": strip_paths(message)}


def _traceback_summary(exc: BaseException, frames: int = 4) -> str:
    """The innermost ``frames`` frames, one line each, and the exception line."""
    stack = traceback.extract_tb(exc.__traceback__)[-frames:]
    lines = [f"{f.filename}:{f.lineno} in {f.name}: {(f.line or '').strip()}" for f in stack]
    lines.append(f"{type(exc).__name__}: {exc}")
    return "\n".join(lines)


def _crash(job: Job, exc: BaseException, what: str) -> JobResult:
    message = f"{what}: {type(exc).__name__}: {exc}"
    info = {"kind": INTERNAL, "type": type(exc).__name__, "message": message, "where": None,
            "text": message, "traceback": None, "grouping_message": strip_paths(message)}
    return JobResult(job.name, FAILED, 0.0, error=info)


def _jsonable(obj: Any) -> Any:
    """Plain JSON types: numpy scalars and arrays unwrapped, non-finite floats as strings."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if hasattr(obj, "tolist"):
        return _jsonable(obj.tolist())
    if isinstance(obj, float):
        if math.isnan(obj):
            return "nan"
        if math.isinf(obj):
            return "inf" if obj > 0 else "-inf"
        return obj
    if obj is None or isinstance(obj, (bool, int, str)):
        return obj
    return str(obj)


_XML_BAD = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f]")


def _xml_safe(text: str) -> str:
    return _XML_BAD.sub("?", text)


# --- a job for tests and benchmarks -----------------------------------------------------

def demo_job(n: int, fail: bool = False, gate: bool = True, seconds: float = 0.0,
             crash: bool = False) -> dict:
    """A small numpy job: solve an n x n system (repeatedly for ``seconds`` of CPU time).

    ``fail`` raises a :class:`ParseError` at ``demo/input_<n>.csv:<n + 1>``; ``crash`` raises
    a ``RuntimeError`` (an internal error) naming that file; ``gate=False`` returns a failed
    quality gate.
    """
    import numpy as np

    path = f"demo/input_{n}.csv"
    if fail:
        raise ParseError("column 'speed' is not a number", path, n + 1, text="0.5,abc",
                         hint="write speeds in m/s as plain numbers")
    if crash:
        raise RuntimeError(f"demo crash while reading {path}")
    rng = np.random.default_rng(n)
    size = max(2, int(n) % 40 + 2)
    a = rng.standard_normal((size, size)) + size * np.eye(size)
    rhs = rng.standard_normal(size)
    x = np.linalg.solve(a, rhs)
    rounds = 1
    deadline = time.perf_counter() + seconds
    while time.perf_counter() < deadline:
        x = np.linalg.solve(a, rhs + 1e-9 * rounds)
        rounds += 1
    residual = float(np.linalg.norm(a @ x - rhs))
    return {"n": n, "size": size, "norm": float(np.linalg.norm(x)), "rounds": rounds,
            "gates": [{"name": "residual", "passed": bool(gate),
                       "detail": f"residual {residual:.2e}" + ("" if gate else
                                                              " (forced to fail)")}]}
