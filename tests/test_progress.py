"""Progress of long steps: the pipeline's reporter and the command line's sinks."""
from __future__ import annotations

import io

import pytest

from auvmodel.cli.progress import PlainLines, TerminalBar, reporter
from auvmodel.pipeline.core.progress import Task, Update, forward


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_task_tells_start_each_advance_and_end_once():
    seen: list[Update] = []
    clock = Clock()
    t = Task(seen.append, "solving hull", total=3, clock=clock)
    clock.now = 1.5
    t.advance(note="surge")
    t.advance(2)
    t.finish("solved")
    t.finish("again")                       # told once
    assert [(u.done, u.total, u.note, u.finished) for u in seen] == [
        (0, 3, "", False), (1, 3, "surge", False), (3, 3, "", False), (3, 3, "solved", True)]
    assert seen[1].elapsed == pytest.approx(1.5)
    assert seen[-1].fraction == pytest.approx(1.0)


def test_no_reporter_and_errors():
    with Task(None, "nobody listens", total=2) as t:
        t.advance()                          # nothing to tell: no error
    seen = []
    with pytest.raises(RuntimeError):
        with Task(seen.append, "fails", total=2) as t:
            raise RuntimeError("boom")
    assert not any(u.finished for u in seen)  # the error is the last word, not "done"


def test_forward_prefixes_the_task():
    seen = []
    sub = forward(seen.append, "build: ")
    Task(sub, "added mass", total=1).finish("ok")
    assert [u.task for u in seen] == ["build: added mass", "build: added mass"]
    assert forward(None, "x") is None


def test_plain_lines_every_tenth_or_interval():
    out = io.StringIO()
    sink = PlainLines(out, interval=5.0)
    clock = Clock()
    t = Task(sink, "batch", total=100, clock=clock)
    for k in range(100):
        clock.now = 0.1 * k                  # from 2 s on, each new tenth is written
        t.advance(note=f"j{k}")
    t.finish("100 ok")
    lines = out.getvalue().splitlines()
    assert lines[0] == "batch (100 steps)"
    assert lines[1] == "batch: 21/100 (21 %), j20, 2 s"
    assert lines[2].startswith("batch: 30/100 (30 %), j29")
    assert len(lines) == 1 + 9 + 1 and lines[-1] == "batch: 100 ok (9.9 s)"

    out = io.StringIO()
    clock.now = 0.0
    t = Task(PlainLines(out), "quick", total=6, clock=clock)
    for k in range(6):
        clock.now = 0.2 * k                  # a step of a second: its start and its end
        t.advance()
    t.finish()
    assert out.getvalue().splitlines() == ["quick (6 steps)", "quick: done (1.0 s)"]

    out = io.StringIO()
    t = Task(PlainLines(out, interval=5.0), "sampling", total=10_000, clock=clock)
    clock.now += 6.0                         # slow: the interval writes a line
    t.advance()
    assert out.getvalue().splitlines()[1] == "sampling: 1/10000 (0 %), 6 s"


def test_terminal_bar_redraws_in_place():
    out = io.StringIO()
    clock = Clock()
    sink = TerminalBar(out, fps=1.0, clock=clock)
    t = Task(sink, "solving", total=4, clock=clock)
    t.advance()                              # within the same second: not redrawn
    clock.now = 2.0
    t.advance(note="heave")
    t.finish("solved")
    text = out.getvalue()
    assert text.count("\n") == 1 and text.endswith("\n")
    assert text.rsplit("\r", 1)[1].rstrip() == "solving: solved (2.0 s)"   # over the bar
    assert "\rsolving [############------------] 2/4 heave  2 s" in text
    assert "1/4" not in text


def test_reporter_choice():
    class Tty(io.StringIO):
        def isatty(self):
            return True
    assert reporter(quiet=True, stream=Tty()) is None
    assert isinstance(reporter(stream=Tty()), TerminalBar)
    assert isinstance(reporter(stream=io.StringIO()), PlainLines)


def test_build_reports_its_stages_and_is_silent_with_q(tmp_path):
    from click.testing import CliRunner
    from auvmodel.cli.main import cli
    table = tmp_path / "sweep.csv"
    table.write_text("speed (m/s),surge (N)\n0.1,0.273\n0.2,1.06\n0.3,2.39\n0.4,4.253\n"
                     "0.5,6.539\n")
    manifest = tmp_path / "m.yaml"
    manifest.write_text("auvmodel_manifest: 1\nname: V\nfluid: {rho: 1025.0}\n"
                        f"damping:\n  - {{file: {table}}}\nplots: false\n")
    res = CliRunner().invoke(cli, ["build", str(manifest), "--outdir", str(tmp_path / "a")])
    assert res.exit_code == 0, res.stderr
    lines = res.stderr.splitlines()
    assert lines[0] == "build V (5 steps)"          # a short build: its start and its end
    assert lines[1].startswith("build V: built (")
    quiet = CliRunner().invoke(cli, ["build", str(manifest), "--outdir", str(tmp_path / "b"),
                                     "-q"])
    assert quiet.exit_code == 0, quiet.stderr
    assert not any(line.startswith("build V") for line in quiet.stderr.splitlines())


@pytest.mark.slow
def test_identification_reports_each_step_and_each_iteration(tmp_path):
    import warnings
    from auvmodel.pipeline.experiments import synthetic as sy
    from auvmodel.pipeline.stages.trajectory import TrajectoryOptions, experiment_trajectory
    log = tmp_path / "run.csv"
    sy.write_csv(sy.synthesize(duration=40.0, seed=7), log)
    told: list[Update] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        experiment_trajectory([str(log)], None, "t", TrajectoryOptions(progress=told.append))
    assert {u.task for u in told} == {f"identifying from {log}"}
    notes = [u.note for u in told]
    assert notes[0] == "" and told[-1].finished and sum(u.finished for u in told) == 1
    assert notes[1].startswith("read ") and notes[1].endswith(" samples")
    assert notes[2].startswith("equation error: ")
    coarse = [n for n in notes if n.startswith("output error, coarse pass: cost ")]
    fine = [n for n in notes if n.startswith("output error, re-weighted pass: cost ")]
    assert coarse and fine and notes.index(fine[0]) > notes.index(coarse[-1])
    assert [u.done for u in told[:-1]] == list(range(len(told) - 1))
