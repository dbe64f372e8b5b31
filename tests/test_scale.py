"""Long sweeps: the fit works on every point with bounded memory and no per-row Python
work, and the spec keeps a bounded summary (benchmarks/bench_sweep_scale.py times 1 M and
10 M rows)."""
from __future__ import annotations

import hashlib
import time
import warnings

import numpy as np
import pytest

from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.damping import fit as fitting
from auvmodel.pipeline.damping.report import damping_report
from auvmodel.pipeline.damping.sweep import RowLocations
from auvmodel.pipeline.stages import fit_damping as stage
from auvmodel.pipeline.stages.fit_damping import FitDampingOptions, MAX_STORED_POINTS

from conftest import CISCREA


def write_sweep(path, rows: int, seed: int = 5) -> None:
    """speed, surge force with F = 10·v + 20·v² + noise, in micro-units (fast to write)."""
    rng = np.random.default_rng(seed)
    v = rng.uniform(0.05, 2.0, rows)
    f = 10.0 * v + 20.0 * v * v + rng.normal(0.0, 0.1, rows)
    mv = np.round(v * 1e6).astype(np.int64).tolist()
    mf = np.round(f * 1e6).astype(np.int64).tolist()
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("speed (m/s),surge (N)\n")
        fh.write("".join(f"{a}e-6,{b}e-6\n" for a, b in zip(mv, mf)))


@pytest.mark.slow
def test_a_200k_row_sweep_fits_quickly_and_the_spec_stays_small(tmp_path):
    rows = 200_000
    path = tmp_path / "long.csv"
    write_sweep(path, rows)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        spec, results = stage.fit_damping([str(path)], FitDampingOptions(), None, "test")
        text = specs.dump(spec)
    elapsed = time.perf_counter() - t0
    assert elapsed < 20.0                       # about 1 s on a quiet machine
    assert len(text) < 60_000                   # every point would be ~25 MB of YAML
    d = spec["damping"]["surge"]["sources"]["long"]["directions"]["positive"]
    assert d["n_points"] == rows and "points" not in d
    summary = d["points_binned"]
    assert summary["rows"] == rows
    assert summary["inputs"][0]["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    bins = summary["bins"]
    assert len(bins) <= stage.SUMMARY_BINS
    assert sum(b["count"] for b in bins) == rows
    assert d["linear"]["value"] == pytest.approx(10.0, abs=0.05)
    assert d["quadratic"]["value"] == pytest.approx(20.0, abs=0.05)
    # a bin's mean force is the model at its mean speed, to within the noise
    for b in bins[1:-1]:
        assert b["force"] == pytest.approx(10 * b["speed"] + 20 * b["speed"] ** 2, rel=0.01)
        assert b["force_std"] > 0
    assert f"{rows} points, kept as" in damping_report(spec, ["surge"])


def test_a_short_sweep_keeps_every_point():
    spec, _ = stage.fit_damping([str(CISCREA / "tables" / "table7_starccm.csv")],
                                FitDampingOptions(dof="surge"), None, "test")
    d = spec["damping"]["surge"]["sources"]["table7_starccm"]["directions"]["positive"]
    assert len(d["points"]) == d["n_points"] == 5 <= MAX_STORED_POINTS
    assert d["points"][0]["at"].endswith("table7_starccm.csv:2")


@pytest.mark.parametrize("model", ["both", "linear", "quadratic", "auto"])
@pytest.mark.parametrize("truth", [(10.0, 20.0), (-3.0, 25.0), (6.0, -1.0)])
def test_the_long_sweep_path_is_the_same_fit(monkeypatch, model, truth):
    """The normal-equations path (long sweeps) and the NNLS on the matrix (short ones) give
    the same coefficients, statistics and dropped terms, a negative term included."""
    rng = np.random.default_rng(1)
    v = rng.uniform(0.05, 2.0, 3000)
    r = truth[0] * v + truth[1] * v * v + rng.normal(0, 0.2, len(v))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        short = fitting.fit_direction(v, r, +1, model)
        monkeypatch.setattr(fitting, "GRAM_ROWS", 100)
        long = fitting.fit_direction(v, r, +1, model)
    assert long.model == short.model and long.p == short.p
    for term in ("linear", "quadratic"):
        a, b = getattr(short, term), getattr(long, term)
        assert a.state == b.state
        assert b.value == pytest.approx(a.value, rel=1e-9, abs=1e-9)
        if a.stderr is not None:
            assert b.stderr == pytest.approx(a.stderr, rel=1e-7)
        if a.unconstrained is not None:
            assert b.unconstrained == pytest.approx(a.unconstrained, rel=1e-9)
    assert long.rmse == pytest.approx(short.rmse, rel=1e-9)


def test_row_locations_make_text_only_when_asked():
    where = RowLocations("sweep.csv", np.array([2, 3, 7, 9]))
    assert len(where) == 4 and where[2] == "sweep.csv:7"
    assert list(where[np.array([0, 3])]) == ["sweep.csv:2", "sweep.csv:9"]
    assert not RowLocations("x", np.array([], dtype=np.int64))


def test_binned_points_count_every_point_once():
    v = np.array([0.0, 0.1, 0.11, 0.5, 1.0])
    bins = stage.binned_points(v, 2 * v, np.zeros_like(v), bins=4)
    assert sum(b["count"] for b in bins) == 5
    assert bins[-1]["bin"] == pytest.approx([0.75, 1.0])
    assert [b["count"] for b in bins] == [3, 1, 1]
