"""Concurrent writers and killed builds (slow): the spec lock keeps every source, and a
build killed at any moment leaves its folder wholly old or wholly new.

Both drive the real ``auvmodel`` entry point in child processes.  A driver process imports
auvmodel once and forks one child per command (so each costs a fraction of a second, not
an interpreter start-up); the kill test adds two fully exec'd ``auvmodel build``
processes on top.  Half the forked builds are killed at a uniformly random time over the
whole build, half at a random time after their staging folder appeared (while they write
and swap their outputs, the window where a mix could arise).
"""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from conftest import CISCREA

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="needs fork")]

TABLE = CISCREA / "tables" / "table7_starccm.csv"
PUBLISHED = CISCREA / "published" / "cfx_table8.yaml"
AUVMODEL = Path(sys.executable).with_name("auvmodel")

COMMON = textwrap.dedent('''
    import hashlib, json, os, random, signal, sys, time
    from pathlib import Path
    from auvmodel.cli.main import main
    # what the commands import, loaded once here so each forked child starts warm
    import auvmodel.pipeline.build.build, auvmodel.pipeline.stages.fit_damping
    import auvmodel.pipeline.exports.common, auvmodel.pipeline.damping.report

    def fork_command(argv, go=None):
        """A child running ``auvmodel ARGV``; with ``go`` (a pipe) it waits for one byte."""
        pid = os.fork()
        if pid == 0:
            code = 70
            try:
                if go is not None:
                    os.read(go, 1)
                sys.argv = ["auvmodel", *argv]
                main(argv)
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
            finally:
                os._exit(code)
        return pid

    def wait(pid):
        return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])
''')

KILLS = COMMON + textwrap.dedent('''
    import subprocess
    m_a, m_b, out, n, n_exec, exe, seed = sys.argv[1:8]
    n, n_exec, out = int(n), int(n_exec), Path(out)
    rng = random.Random(int(seed))

    def tree():
        if not out.is_dir():
            return None
        return {str(p.relative_to(out)): hashlib.sha256(p.read_bytes()).hexdigest()
                for p in sorted(out.rglob("*")) if p.is_file()}

    def staging():
        return set(out.parent.glob(f".{out.name}.build-*"))

    def until_staging(pid, limit):
        """Poll until the child's staging folder appears (its outputs are being written);
        the time it appeared, or None if the child ended or ``limit`` passed first."""
        before, t_end = staging(), time.perf_counter() + limit
        while time.perf_counter() < t_end:
            if staging() - before:
                return time.perf_counter()
            if os.waitpid(pid, os.WNOHANG)[0]:
                raise ChildProcessError
            time.sleep(0.0005)
        return None

    def build(m):
        """A whole build: (total time, time spent writing its outputs, the folder's hashes)."""
        t0 = time.perf_counter()
        pid = fork_command(["build", m, "--outdir", str(out)])
        try:
            t_stage = until_staging(pid, 120)
        except ChildProcessError:
            t_stage = None
        code = wait(pid)
        assert code == 0, code
        t1 = time.perf_counter()
        return t1 - t0, (t1 - t_stage) if t_stage else 0.01, tree()

    t_a, w_a, ref_a = build(m_a)
    t_b, w_b, ref_b = build(m_b)
    assert ref_a != ref_b
    refs = {"a": ref_a, "b": ref_b}
    duration, write_phase = max(t_a, t_b), max(w_a, w_b)

    def state():
        t = tree()
        return next((k for k, r in refs.items() if t == r), "mixed" if t else "missing")

    counts = {"a": 0, "b": 0, "mixed": 0, "missing": 0}
    finished = writing = 0
    t_exec = None
    for i in range(n + n_exec):
        now = state()
        target = m_b if now == "a" else m_a            # always a real change
        argv = ["build", target, "--outdir", str(out)]
        before = staging()
        if i < n and i % 2:                 # anywhere in the build
            pid = fork_command(argv)
            time.sleep(rng.uniform(0.0, 1.2 * duration))
        elif i < n:                         # while it writes: from staging to the swap
            pid = fork_command(argv)
            try:
                if until_staging(pid, 3 * duration) is not None:
                    time.sleep(rng.uniform(0.0, 1.2 * write_phase))
            except ChildProcessError:
                pass
        else:
            if t_exec is None:                          # a full process: its own timing
                t0 = time.perf_counter()
                assert subprocess.run([exe, *argv], capture_output=True).returncode == 0
                t_exec = time.perf_counter() - t0
                argv[1] = m_b if state() == "a" else m_a
            proc = subprocess.Popen([exe, *argv], stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL)
            time.sleep(rng.uniform(0.0, 1.2 * t_exec))
            pid = proc.pid
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        if i < n:
            code = wait(pid)
        else:
            code = proc.wait()
        finished += code == 0
        # killed while writing: its staging folder is still there (the next build removes it)
        writing += code != 0 and bool(staging() - before)
        counts[state()] += 1
    last = build(m_a)[2] == ref_a
    leftovers = sorted(p.name for p in out.parent.iterdir() if p.name.startswith("." + out.name))
    print(json.dumps({"counts": counts, "finished_before_kill": finished, "final_ok": last,
                      "killed_while_writing": writing,
                      "leftovers": leftovers, "build_s": duration, "exec_build_s": t_exec,
                      "write_phase_s": write_phase}))
''')

PAIRS = COMMON + textwrap.dedent('''
    folder, table, n = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
    lost = []
    for i in range(n):
        # even pairs race to create a new spec, odd pairs to update the one just made
        spec = str(folder / f"S{i // 2:02d}.yaml")
        go_r, go_w = os.pipe()
        pids = [fork_command(["fit-damping", table, "--source", f"p{i:02d}{side}", "-o", spec,
                              "-q"], go_r) for side in "ab"]
        os.write(go_w, b"xx")                         # both start at the same moment
        codes = [wait(p) for p in pids]
        os.close(go_r); os.close(go_w)
        import yaml
        sources = set(yaml.safe_load(open(spec))["damping"]["surge"]["sources"])
        want = {f"p{k:02d}{s}" for k in range(i - i % 2, i + 1) for s in "ab"}
        lost.append({"pair": i, "codes": codes, "missing": sorted(want - sources)})
    print(json.dumps(lost))
''')


def _driver(script: str, *args, timeout: float = 600) -> dict | list:
    env = {**__import__("os").environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
           "MPLBACKEND": "Agg"}
    res = subprocess.run([sys.executable, "-c", script, *map(str, args)], capture_output=True,
                         text=True, timeout=timeout, env=env)
    assert res.returncode == 0, res.stderr[-3000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


def _manifest(folder: Path, rho: float) -> Path:
    folder.mkdir()
    p = folder / "m.yaml"
    p.write_text(f"auvmodel_manifest: 1\nname: light\nfluid: {{rho: {rho}}}\n"
                 f"damping:\n  - {{file: {TABLE}}}\n  - {{file: {PUBLISHED}}}\n"
                 "exports: [json]\nplots: false\n")        # (a MAT file holds its time)
    return p


def test_50_random_kills_of_build_leave_the_folder_wholly_old_or_wholly_new(tmp_path):
    a, b = _manifest(tmp_path / "a", 1020.0), _manifest(tmp_path / "b", 1010.0)
    out = tmp_path / "out"
    r = _driver(KILLS, a, b, out, 50, 2, AUVMODEL, 14)
    counts = r["counts"]
    print(f"kills: {counts}; builds that finished before their kill: "
          f"{r['finished_before_kill']}; killed while writing their outputs: "
          f"{r['killed_while_writing']} (writing takes {r['write_phase_s']:.3f} s); build "
          f"{r['build_s']:.2f} s (forked), "
          f"{r['exec_build_s']:.2f} s (exec)")
    assert counts["mixed"] == 0 and counts["missing"] == 0, counts
    assert counts["a"] + counts["b"] == 52
    assert r["finished_before_kill"] < 52          # most kills landed inside a build
    assert r["killed_while_writing"] >= 10         # between staging and the swap
    assert r["final_ok"] and r["leftovers"] == [], r   # the next build cleans up


def test_20_pairs_of_concurrent_spec_updates_keep_every_source(tmp_path):
    # 10 pairs race to create a spec, 10 to update an existing one (read → fit → rename)
    pairs = _driver(PAIRS, tmp_path, PUBLISHED, 20)
    assert all(p["codes"] == [0, 0] for p in pairs), [p for p in pairs if p["codes"] != [0, 0]]
    lost = [p for p in pairs if p["missing"]]
    print(f"pairs with a lost source: {len(lost)} of {len(pairs)}")
    assert lost == []
    for k in range(10):
        data = yaml.safe_load((tmp_path / f"S{k:02d}.yaml").read_text())
        for dof in ("surge", "sway", "heave"):            # every DOF of the published fit
            assert len(data["damping"][dof]["sources"]) == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"S{k:02d}.yaml" for k in range(10)]
    # (no lock file left behind)


def test_ctrl_c_while_build_writes_exits_130_with_one_line_and_no_output(tmp_path):
    import os
    import signal
    import time
    m = _manifest(tmp_path / "a", 1020.0)
    out = tmp_path / "out"
    proc = subprocess.Popen([str(AUVMODEL), "build", str(m), "--outdir", str(out), "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while proc.poll() is None and time.monotonic() < deadline:
        if list(tmp_path.glob(".out.build-new-*")):       # writing its outputs now
            os.kill(proc.pid, signal.SIGINT)
            break
        time.sleep(0.0005)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    if last == f"interrupted: after writing {out}":       # the signal came after the swap
        assert sorted(p.name for p in out.iterdir()) == [
            ".auvmodel-build", "light.json", "light.yaml", "light_report.md"]
    else:
        assert last == "interrupted: nothing was written"
    assert sorted(p.name for p in tmp_path.iterdir()) in (["a"], ["a", "out"])  # no stage
