"""The results of a batch and their reports: a text table, strict JSON and JUnit XML.

Each job ends in one of three states:

* ``ok`` -- the function returned;
* ``failed`` -- it raised.  An :class:`~auvmodel.parsers.errors.AuvModelError` is *bad input*
  (its ``path:line`` is kept); anything else is an *internal error* (with a traceback
  summary);
* ``gate-failed`` -- it returned ``{"gates": [{"name", "passed", "detail"}, ...]}`` with a
  gate that did not pass.

Failures with the same kind, exception type and message (file paths removed) are grouped
into one line with a count and the job names.  The exit code is 1 when any job failed
(bad input or a crash), else 3 when any quality gate failed, else 0.  Running the jobs is
:mod:`auvmodel.pipeline.build.batch`.
"""
from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

OK, FAILED, GATE_FAILED = "ok", "failed", "gate-failed"
BAD_INPUT, INTERNAL = "bad input", "internal error"
EXIT_OK, EXIT_FAILED, EXIT_GATE = 0, 1, 3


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
        return json.dumps(jsonable(self.as_dict()), indent=2, allow_nan=False) + "\n"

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


# --- plain output types ---------------------------------------------------------------------

def jsonable(obj: Any) -> Any:
    """Plain JSON types: numpy scalars and arrays unwrapped, non-finite floats as strings."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if hasattr(obj, "tolist"):
        return jsonable(obj.tolist())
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
