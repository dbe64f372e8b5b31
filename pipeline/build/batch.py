"""Run many jobs, in one process or in a process pool, and collect their results.

A :class:`Job` names its function as an importable ``"module:function"`` string, so the
worker imports it by name: nothing but the job itself crosses the process boundary, and the
pool works with the ``spawn`` start method (the default on macOS and Windows, and the one
used here everywhere).  The function returns a dict summary or raises.

The batch goes on past failing jobs: each ends ``ok``, ``failed`` or ``gate-failed``, and the
:class:`~auvmodel.pipeline.build.batch_report.BatchResult` groups the failures and writes the
text, JSON and JUnit reports (:mod:`auvmodel.pipeline.build.batch_report`).
"""
from __future__ import annotations

import importlib
import multiprocessing
import re
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any, Callable

from auvmodel.parsers.errors import AuvModelError, ParseError

from auvmodel.pipeline.core.cluster import connect

from auvmodel.pipeline.build.batch_report import (BAD_INPUT, FAILED, GATE_FAILED, INTERNAL, OK,
                                                  BatchResult, JobResult, jsonable)


@dataclass(frozen=True)
class Job:
    """One unit of work: ``function`` is ``"package.module:function"``, called with
    ``**kwargs`` (which must pickle)."""
    name: str
    function: str
    kwargs: dict = field(default_factory=dict)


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
    if not isinstance(jobs_n, int) or isinstance(jobs_n, bool) or jobs_n < 1:
        raise AuvModelError(f"the number of worker processes must be a whole number >= 1, "
                            f"not {jobs_n!r}", hint="give --jobs 1 or more")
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
    client = connect(Client, scheduler) if own else scheduler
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
        summary = jsonable(summary)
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
