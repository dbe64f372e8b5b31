"""Batch runs: failures kept going past, grouped, and reported as text, JSON and JUnit XML."""
from __future__ import annotations

import json
import pickle
import xml.etree.ElementTree as ET

import pytest

from auvmodel.parsers.errors import AuvModelError, ParseError
from auvmodel.pipeline.build.batch import Job, run_batch, run_job, strip_paths

DEMO = "auvmodel.pipeline.build.batch:demo_job"


def _jobs(n=50, broken=(17,), gate_failed=(), crashed=()):
    return [Job(f"job{i:02d}", DEMO, {"n": i, "fail": i in broken, "gate": i not in gate_failed,
                                      "crash": i in crashed})
            for i in range(n)]


def _comparable(result):
    return [(r.name, r.status, r.summary, r.error) for r in result.results]


@pytest.fixture(scope="module")
def serial():
    return run_batch(_jobs(), jobs_n=1)


def test_fifty_jobs_with_one_broken_complete_and_name_it(serial, tmp_path):
    assert len(serial.results) == 50
    assert serial.counts == {"ok": 49, "failed": 1, "gate-failed": 0}
    broken = serial["job17"]
    assert broken.status == "failed" and broken.error["kind"] == "bad input"
    assert broken.error["where"] == "demo/input_17.csv:18"
    assert broken.error["type"] == "ParseError"
    assert serial.exit_code == 1
    table = serial.summary_table()
    assert "job17 (demo/input_17.csv:18)" in table
    assert "1 x bad input: ParseError" in table
    assert "exit code 1" in table

    out = tmp_path / "batch.json"
    out.write_text(serial.as_json())
    doc = json.loads(out.read_text())
    assert doc["jobs"] == 50 and doc["failed"] == 1 and doc["exit_code"] == 1
    assert [r["name"] for r in doc["results"]] == [f"job{i:02d}" for i in range(50)]
    assert doc["results"][17]["error"]["where"] == "demo/input_17.csv:18"
    assert doc["results"][0]["summary"]["gates"][0]["passed"] is True
    assert doc["failures"] == [{
        "kind": "bad input", "type": "ParseError",
        "message": "column 'speed' is not a number; write speeds in m/s as plain numbers",
        "count": 1, "jobs": ["job17"], "where": ["demo/input_17.csv:18"], "traceback": None}]

    xml = tmp_path / "batch.xml"
    xml.write_text(serial.junit_xml())
    root = ET.parse(xml).getroot()
    cases = root.findall("./testsuite/testcase")
    assert len(cases) == 50 and root.get("tests") == "50" and root.get("failures") == "1"
    failing = [c for c in cases if c.find("failure") is not None]
    assert [c.get("name") for c in failing] == ["job17"]
    assert "demo/input_17.csv:18" in failing[0].find("failure").get("message")


def test_two_workers_give_the_same_results_as_one(serial):
    seen = []
    parallel = run_batch(_jobs(), jobs_n=2, progress=lambda d, t, r: seen.append((d, t, r.name)))
    assert _comparable(parallel) == _comparable(serial)
    assert parallel.exit_code == serial.exit_code
    assert [d for d, _, _ in seen] == list(range(1, 51)) and {t for _, t, _ in seen} == {50}
    assert sorted(n for _, _, n in seen) == [f"job{i:02d}" for i in range(50)]


def test_repeated_identical_failures_group_into_one_line():
    result = run_batch(_jobs(12, broken=(1, 4, 7), crashed=(2, 9)), jobs_n=1)
    groups = result.failure_groups()
    assert [(g.kind, g.count, g.jobs) for g in groups] == [
        ("bad input", 3, ("job01", "job04", "job07")),
        ("internal error", 2, ("job02", "job09"))]
    assert groups[0].where == ("demo/input_1.csv:2", "demo/input_4.csv:5", "demo/input_7.csv:8")
    assert groups[1].message == "demo crash while reading <path>"
    assert "RuntimeError" in groups[1].traceback and "demo_job" in groups[1].traceback
    failure_lines = [ln for ln in result.summary_table().splitlines() if " x " in ln]
    assert len(failure_lines) == 2
    assert failure_lines[0].strip().startswith("3 x bad input: ParseError")
    assert "job01 (demo/input_1.csv:2), job04 (demo/input_4.csv:5)" in failure_lines[0]
    assert failure_lines[1].strip().startswith("2 x internal error: RuntimeError")
    assert result.exit_code == 1


def test_gate_failures_are_reported_separately_and_exit_3():
    result = run_batch(_jobs(5, broken=(), gate_failed=(3,)))
    assert result["job03"].status == "gate-failed" and result.exit_code == 3
    assert result.failure_groups() == []
    assert result.gate_failures() == [{"job": "job03", "gate": "residual",
                                       "detail": result["job03"].failed_gates[0]["detail"]}]
    assert "quality gates failed:" in result.summary_table()
    root = ET.fromstring(result.junit_xml())
    fail = root.find("./testsuite/testcase[@name='job03']/failure")
    assert fail is not None and fail.get("type") == "quality gate"
    assert json.loads(result.as_json())["gate_failures"][0]["job"] == "job03"
    # a bad-input failure outranks a gate failure
    both = run_batch(_jobs(5, broken=(1,), gate_failed=(3,)))
    assert both.exit_code == 1


def test_all_ok_exits_0_and_bad_function_names_are_failures():
    assert run_batch(_jobs(3, broken=())).exit_code == 0
    result = run_batch([Job("nocolon", "auvmodel.pipeline.build.batch.demo_job", {"n": 1}),
                        Job("nomodule", "auvmodel.no_such_module:f", {}),
                        Job("badargs", DEMO, {"m": 1})])
    kinds = [r.error["kind"] for r in result.results]
    assert kinds == ["bad input", "internal error", "internal error"]
    assert result.exit_code == 1


def test_duplicate_job_names_are_refused():
    with pytest.raises(AuvModelError, match="unique"):
        run_batch([Job("a", DEMO, {"n": 1}), Job("a", DEMO, {"n": 2})])


def test_results_and_errors_pickle_across_processes():
    r = run_job(Job("x", DEMO, {"n": 3, "fail": True}))
    assert pickle.loads(pickle.dumps(r)) == r
    err = ParseError("bad", "a/b.csv", 3, hint="fix it")
    assert str(pickle.loads(pickle.dumps(err))) == str(err)


def test_strip_paths():
    assert strip_paths("cannot read /tmp/x/y.csv or data/a.yaml") == "cannot read <path> or <path>"
    assert strip_paths("speeds in m/s, 1.5e3 N") == "speeds in m/s, 1.5e3 N"


def test_dask_local_cluster_gives_the_same_results():
    distributed = pytest.importorskip("dask.distributed",
                                      reason="the dist extra (dask.distributed) is not installed")
    from auvmodel.pipeline.build.batch import Job, run_batch
    jobs = [Job(f"d{k}", "auvmodel.pipeline.build.batch:demo_job", {"n": k, "fail": k == 3})
            for k in range(8)]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            on_dask = run_batch(jobs, scheduler=client)
    local = run_batch(jobs, 1)
    assert [r.status for r in on_dask.results] == [r.status for r in local.results]
    assert on_dask.exit_code == local.exit_code == 1
    assert [r.summary for r in on_dask.results if r.status == "ok"] == \
        [r.summary for r in local.results if r.status == "ok"]
