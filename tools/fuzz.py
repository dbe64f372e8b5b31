"""Mutation fuzzing of every registered format and every command that reads files.

    python tools/fuzz.py [--runs N] [--seed S] [--jobs J] [--format F] [--command C]
                         [--out DIR] [--timeout S]

Each run takes a good input (``tools/fuzz_cases.py``), damages it one way
(``tools/fuzz_mutations.py``) and runs the real command on it, in-process in a long-lived
worker (starting the CLI per input would cost most of the time).  The parent gives each
input ``--timeout`` seconds, then kills the worker and counts a hang; a worker that dies is
a crash.  A run is one of: success (exit 0), a clean refusal (exit 1-4, with whether the
message names the file and gives ``path:line``), a traceback, a hang, a crash.  It also
fails when the input changed, when a failed command left an output behind, or when a
message quotes the environment (``/proc/self/environ`` as an input).

Prints counts per format and per command, every traceback site (the innermost frame in the
project) with a reproducer folder under ``--out`` (default a new folder in /tmp), and exits
1 when anything failed.
"""
from __future__ import annotations

import argparse
import collections
import hashlib
import multiprocessing
import os
import random
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
CANARY = "AUVMODEL_FUZZ_CANARY_7f3a9c"
os.environ["AUVMODEL_FUZZ_SECRET"] = CANARY        # must never appear in a message

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fuzz_cases  # noqa: E402
import fuzz_mutations  # noqa: E402

ROOT = fuzz_cases.ROOT
PROJECT_DIRS = tuple(str(ROOT / d) + os.sep for d in ("cli", "parsers", "pipeline"))
MEMORY_LIMIT = 4 << 30            # a worker that reads /dev/zero must fail, not the machine
MIN_RUNS = 10                     # runs of every case before the runs go by cost
RECYCLE = 400                     # tasks per worker before a fresh one (caches, leaks)
FAILURES = ("traceback", "hang", "crash", "changed", "stray", "leak", "odd-exit")


# ---------------------------------------------------------------- worker side

def _innermost_project_frame(tb) -> str:
    import traceback
    site = "?"
    for frame in traceback.extract_tb(tb):
        if frame.filename.startswith(PROJECT_DIRS):
            site = f"{os.path.relpath(frame.filename, ROOT)}:{frame.lineno} ({frame.name})"
    return site


def _worker(conn, ws: str) -> None:
    import resource
    import traceback
    import warnings
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    os.chdir(ws)
    from click.testing import CliRunner

    from auvmodel.cli.main import COMMANDS, cli
    for module, _, _ in COMMANDS.values():      # once per worker, not in the first runs
        try:
            __import__(module)
        except Exception:       # noqa: BLE001  (a command that cannot import fails its runs)
            pass
    warnings.simplefilter("ignore")
    while True:
        argv = conn.recv()
        if argv is None:
            return
        t0 = time.perf_counter()
        res = CliRunner().invoke(cli, argv, catch_exceptions=True)
        out = {"exit": res.exit_code, "seconds": time.perf_counter() - t0,
               "stderr": res.stderr[:4000], "stdout": res.stdout[:4000],
               "exception": None, "site": None, "trace": None}
        exc = res.exception
        if exc is not None and not isinstance(exc, SystemExit):
            out["exception"] = f"{type(exc).__name__}: {str(exc)[:300]}"
            out["site"] = _innermost_project_frame(res.exc_info[2])
            out["trace"] = "".join(traceback.format_exception(*res.exc_info))[-6000:]
        conn.send(out)


class Worker:
    def __init__(self, ctx, ws: Path):
        self.parent, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker, args=(child, str(ws)), daemon=True)
        self.proc.start()
        child.close()
        self.done = 0
        self.task = None
        self.started = 0.0

    def send(self, task, argv) -> None:
        self.task, self.started = task, time.monotonic()
        self.parent.send(argv)

    def stop(self) -> None:
        try:
            self.parent.send(None)
        except OSError:
            pass
        self.proc.join(2)
        self.kill()

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join()
        self.parent.close()


# ---------------------------------------------------------------- parent side

def _sha(path: Path) -> str | None:
    try:
        if path.is_file() and not path.is_symlink():
            return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        pass
    return None


def _snapshot(folder: Path) -> dict[str, str | None]:
    return {str(p.relative_to(folder)): _sha(p) for p in sorted(folder.rglob("*"))}


class Task:
    """One run: the case, the mutation and everything needed to check it afterwards."""

    def __init__(self, number: int, case: fuzz_cases.Case, mutation: str, seed: int,
                 ws: Path):
        self.number, self.case, self.mutation, self.seed = number, case, mutation, seed
        self.ws = ws
        seed_path = ws / case.seed
        self.outdir = ws / "out" / str(number)
        self.input = seed_path.parent / f"fz{number}-{seed_path.name}"
        self.companion = None
        self.data = None

    def materialize(self) -> list[str]:
        self.outdir.mkdir(parents=True)
        shutil.copy(self.ws / "gen/spec.yaml", self.outdir / "spec.yaml")
        target = self.input
        if self.mutation == "directory":
            target.mkdir()
        elif self.mutation == "fifo":
            os.mkfifo(target)
        elif self.mutation.startswith("/"):
            target = Path(self.mutation)
        else:
            rng = random.Random(self.seed)
            seed_bytes = (self.ws / self.case.seed).read_bytes()
            self.data = fuzz_mutations.mutate(self.mutation, seed_bytes, rng)
            target.write_bytes(self.data)
        self.target = target
        if self.case.companion:
            self.companion = self.input.parent / f"fz{self.number}-companion.yaml"
            self.companion.write_text(self.case.companion.replace("{INNAME}", target.name
                                                                  if target == self.input
                                                                  else str(target)))
        self.before_input = _sha(target) if target == self.input else None
        self.before_out = _snapshot(self.outdir)
        subs = {"{IN}": str(target), "{OUT}": str(self.outdir),
                "{SPEC}": str(self.ws / "gen/spec.yaml"),
                "{OSPEC}": str(self.outdir / "spec.yaml"),
                "{COMP}": str(self.companion or "")}
        argv = []
        for a in self.case.argv:
            for k, v in subs.items():
                a = a.replace(k, v)
            argv.append(a)
        self.argv = argv
        return argv

    def check(self, out: dict) -> dict:
        """Classify the run and check the input and the output folder."""
        problems = []
        if out["kind"] in ("hang", "crash"):
            problems.append(out["kind"])
        elif out["exception"] or "Traceback (most recent call last)" in out["stderr"]:
            problems.append("traceback")
            out["kind"] = "traceback"
        elif out["exit"] == 0:
            out["kind"] = "success"
        elif out["exit"] in (3, 4):     # a gate failed or diff found drift: a result
            out["kind"] = "gate"
        elif out["exit"] in (1, 2):
            out["kind"] = "refusal"
            err = out["stderr"]
            name = self.target.name
            out["names_file"] = name in err or str(self.target) in err
            out["path_line"] = bool(re.search(re.escape(name) + r":\d+", err))
        else:
            problems.append("odd-exit")
        if self.target == self.input and self.input.is_file() \
                and not (self.case.in_place and out["kind"] == "success") \
                and _sha(self.input) != self.before_input:
            problems.append("changed")
        after = _snapshot(self.outdir)
        changed = sorted(k for k in set(after) | set(self.before_out)
                         if after.get(k, "-") != self.before_out.get(k, "-")
                         and k not in self.case.failure_reports)
        # a refusal writes nothing; a gate's report (exit 3) is written by design
        if out["kind"] not in ("success", "gate", "hang", "crash") and changed:
            problems.append("stray")
            out["stray_files"] = changed
            out.setdefault("site", None)
            out["site"] = out["site"] or f"{self.case.command}: {out['stray_files'][:3]}"
        if CANARY in out.get("stderr", "") + out.get("stdout", ""):
            problems.append("leak")
        out["problems"] = problems
        return out

    def cleanup(self) -> None:
        for p in (self.input, self.companion):
            if p is None:
                continue
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p, ignore_errors=True)
            elif p.exists() or p.is_symlink():
                p.unlink()
        shutil.rmtree(self.outdir, ignore_errors=True)

    def save_reproducer(self, folder: Path, out: dict) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        if self.data is not None:
            (folder / self.input.name).write_bytes(self.data)
        rel = [a.replace(str(self.ws) + "/", "") for a in self.argv]
        (folder / "README.txt").write_text(
            f"case {self.case.name}, mutation {self.mutation}, seed {self.seed}\n"
            f"workspace {self.ws} (the input was {self.input.relative_to(self.ws)}; "
            f"the copy here is {self.input.name})\n"
            f"cd {self.ws} && auvmodel {' '.join(rel)}\n\nexit {out.get('exit')}\n"
            f"problems {out['problems']} {out.get('stray_files', '')}\n\n"
            f"{out.get('trace') or out.get('stderr', '')}\n")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text)[:120]


def run(args) -> int:
    import importlib.util
    out_root = Path(args.out or tempfile.mkdtemp(prefix="auvmodel-fuzz-")).resolve()
    if str(out_root).startswith(str(ROOT) + os.sep):
        sys.exit("fuzz: --out must not be inside the project")
    ws = out_root / "ws"
    for old in (ws, out_root / "results"):      # nothing left from an earlier run
        if old.exists():
            shutil.rmtree(old)
    ws.mkdir(parents=True)
    t_start = time.monotonic()
    print(f"fuzz: preparing the workspace {ws}", flush=True)
    fuzz_cases.prepare(ws)
    selected = [c for c in fuzz_cases.cases()
                if (not c.needs or importlib.util.find_spec(c.needs))
                and (not args.format or c.format in args.format)
                and (not args.command or c.command in args.command
                     or c.command.split()[0] in args.command)]
    if not selected:
        sys.exit("fuzz: no case matches the filters")
    rng = random.Random(args.seed)
    n_runs = len(selected) if args.baseline else args.runs
    cost = {c.name: [0.0, 0] for c in selected}      # seconds, runs: the observed cost

    def next_task(i: int) -> Task:
        """Every case MIN_RUNS times in turn, then by weight over the observed mean time of
        a run: each case gets about equal time, so slow commands do not take most runs."""
        if i < MIN_RUNS * len(selected):
            case = selected[i % len(selected)]
        else:
            weights = [c.weight / max(cost[c.name][0] / max(cost[c.name][1], 1), 0.05)
                       for c in selected]
            case = rng.choices(selected, weights)[0]
        mutation = "unchanged" if args.baseline else \
            rng.choice(fuzz_mutations.choices(case.yaml, case.binary))
        return Task(i, case, mutation, rng.getrandbits(32), ws)
    print(f"fuzz: {n_runs} runs over {len(selected)} cases, "
          f"{len({c.format for c in selected})} formats, "
          f"{len({c.command for c in selected})} commands, {args.jobs} workers, "
          f"{args.timeout:g} s each", flush=True)
    # fresh interpreters (not forks of this one): each worker imports the project itself
    ctx = multiprocessing.get_context("spawn")
    workers = [Worker(ctx, ws) for _ in range(args.jobs)]
    issued = 0
    results = []
    last_report = time.monotonic()
    try:
        while issued < n_runs or any(w.task for w in workers):
            for i, w in enumerate(workers):
                if w.task is None and issued < n_runs:
                    if w.done >= RECYCLE:
                        w.stop()
                        workers[i] = w = Worker(ctx, ws)
                    task = next_task(issued)
                    issued += 1
                    w.send(task, task.materialize())
            from multiprocessing.connection import wait
            busy = [w for w in workers if w.task]
            ready = wait([w.parent for w in busy] + [w.proc.sentinel for w in busy],
                         timeout=1.0)
            for i, w in enumerate(workers):
                if w.task is None:
                    continue
                out = None
                if w.parent in ready:
                    try:
                        out = w.parent.recv()
                        out["kind"] = "ran"
                    except (EOFError, OSError):
                        out = None
                if out is None and (w.proc.sentinel in ready or not w.proc.is_alive()):
                    w.proc.join(1)
                    out = {"kind": "crash", "exit": w.proc.exitcode, "stderr": "",
                           "exception": f"worker died (exit {w.proc.exitcode})",
                           "site": f"signal {-w.proc.exitcode}" if (w.proc.exitcode or 0) < 0
                           else f"exit {w.proc.exitcode}", "seconds": 0.0}
                elif out is None and time.monotonic() - w.started > args.timeout:
                    out = {"kind": "hang", "exit": None, "stderr": "", "exception": "timeout",
                           "site": f"hang > {args.timeout:g} s", "seconds": args.timeout}
                if out is None:
                    continue
                task = w.task
                w.task = None
                w.done += 1
                if out["kind"] in ("hang", "crash"):
                    w.kill()
                    workers[i] = Worker(ctx, ws)
                out = task.check(out)
                results.append((task, out))
                cost[task.case.name][0] += out["seconds"]
                cost[task.case.name][1] += 1
                if out["problems"]:
                    site = out.get("site") or out["problems"][0]
                    folder = out_root / "results" / out["problems"][0] / _slug(site)
                    if not folder.exists() or len(list(folder.iterdir())) < 3:
                        task.save_reproducer(folder / str(task.number), out)
                task.cleanup()
            if time.monotonic() - last_report > 30:
                last_report = time.monotonic()
                bad = sum(1 for _, o in results if o["problems"])
                print(f"fuzz: {len(results)}/{n_runs} runs, {bad} failing, "
                      f"{time.monotonic() - t_start:.0f} s", flush=True)
    finally:
        for w in workers:
            w.stop()
    wall = time.monotonic() - t_start
    return report(results, out_root, wall)


def _table(title: str, key, results) -> None:
    rows = collections.defaultdict(collections.Counter)
    for task, out in results:
        r = rows[key(task)]
        r["runs"] += 1
        r[out["kind"]] += 1
        if out["kind"] == "refusal":
            r["names"] += out["names_file"]
            r["line"] += out["path_line"]
        for p in out["problems"]:
            if p not in ("traceback", "hang", "crash"):
                r[p] += 1
    total = collections.Counter()
    for r in rows.values():
        total.update(r)
    head = (f"{title:<28} {'runs':>6} {'ok':>6} {'gate':>5} {'refused':>7} {'names%':>6} "
            f"{'line%':>6} "
            f"{'tb':>4} {'hang':>4} {'crash':>5} {'chg':>4} {'stray':>5} {'leak':>4}")
    print("\n" + head + "\n" + "-" * len(head))

    def line(name, r):
        ref = r["refusal"]
        pct = (lambda n: f"{100.0 * n / ref:6.1f}" if ref else f"{'-':>6}")
        print(f"{name:<28} {r['runs']:>6} {r['success']:>6} {r['gate']:>5} {ref:>7} "
              f"{pct(r['names'])} "
              f"{pct(r['line'])} {r['traceback']:>4} {r['hang']:>4} {r['crash']:>5} "
              f"{r['changed']:>4} {r['stray']:>5} {r['leak']:>4}")
    for name in sorted(rows):
        line(name, rows[name])
    print("-" * len(head))
    line("total", total)


def report(results, out_root: Path, wall: float) -> int:
    _table("format", lambda t: t.case.format, results)
    _table("command", lambda t: t.case.command, results)
    _table("mutation", lambda t: t.mutation, results)
    for task, out in results:
        if task.mutation == "unchanged" and out["kind"] != "success":
            print(f"baseline {task.case.name}: exit {out.get('exit')}: "
                  f"{(out.get('exception') or out.get('stderr', ''))[:300]}")
    sites = collections.defaultdict(list)
    for task, out in results:
        for p in out["problems"]:
            sites[(p, out.get("site") or p)].append((task, out))
    n_fail = sum(1 for _, o in results if o["problems"])
    if sites:
        print(f"\n{len(sites)} failure sites ({n_fail} failing runs):")
        for (kind, site), hits in sorted(sites.items(), key=lambda kv: -len(kv[1])):
            task, out = hits[0]
            print(f"  {kind:<9} {len(hits):>5}  {site}\n"
                  f"            {out.get('exception') or ''}"[:220] +
                  f"\n            e.g. {task.case.name} / {task.mutation}; "
                  f"{out_root / 'results' / kind / _slug(site)}")
    unnamed = collections.defaultdict(list)
    for task, out in results:
        if out["kind"] == "refusal" and not out["names_file"]:
            unnamed[task.case.command].append(out["stderr"].strip().splitlines()[-1:] or [""])
    if unnamed:
        print("\nrefusals that do not name the file (first of each command):")
        for command, msgs in sorted(unnamed.items()):
            print(f"  {command} ({len(msgs)}): {msgs[0][0][:160]}")
    per_case = collections.defaultdict(float)
    for task, out in results:
        per_case[task.case.name] += out["seconds"]
    slow = sorted(per_case.items(), key=lambda kv: -kv[1])[:8]
    print("\nslowest cases (total s): " + ", ".join(f"{n} {t:.0f}" for n, t in slow))
    times = sorted(o["seconds"] for _, o in results)
    if times:
        print(f"\nrun time per input: median {times[len(times) // 2]:.2f} s, "
              f"max {times[-1]:.1f} s")
    print(f"fuzz: {len(results)} runs in {wall:.0f} s; {n_fail} failing; results in {out_root}")
    return 1 if n_fail else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--format", action="append", help="only these formats (repeatable)")
    ap.add_argument("--command", action="append", help="only these commands (repeatable)")
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--baseline", action="store_true",
                    help="run every case once on its good input (each must succeed)")
    ap.add_argument("--out", help="results folder (default: a new folder in /tmp)")
    return run(ap.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
