"""What the fuzz runner feeds: a workspace of good inputs and, per format and command, the
command line that reads one of them.

``prepare`` copies ``fixtures/`` into a scratch workspace and generates the inputs that no
fixture holds (a small spec, a PMM history, a free-running log, a quick manifest), so every
case starts from an input the command accepts.  A case names its seed file (relative to the
workspace) and its argv, where ``{IN}`` is the mutated file, ``{OUT}`` an empty folder for
outputs, ``{SPEC}`` the good spec and ``{OSPEC}`` a copy of it in ``{OUT}`` that the command
may update in place.
"""
from __future__ import annotations

import contextlib
import io
import math
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Case:
    name: str            # unique: command + what is fed
    command: str         # the command (for the counts)
    format: str          # the registered format (or the input kind: spec, manifest, ...)
    seed: str            # workspace-relative path of the good input
    argv: tuple[str, ...]
    yaml: bool = False   # the input is YAML (alias bombs, deep nesting, type swaps)
    binary: bool = False  # the input is binary (byte mutations only)
    needs: str = ""      # an importable module the case needs (skipped when missing)
    # a file written beside the input that refers to it: {INNAME} is the input's name, and
    # {COMP} in argv is the companion's path
    companion: str = ""
    in_place: bool = False  # the command updates its input: unchanged only on failure
    weight: float = 1.0     # share of the runs (below 1: a case whose good input is slow)
    # outputs the command writes on failure too, by design (batch's summary of the failures)
    failure_reports: tuple[str, ...] = ()


def _c(name, command, fmt, seed, *argv, **kw) -> Case:
    return Case(name, command, fmt, seed, tuple(str(a) for a in argv), **kw)


SPEC = "{SPEC}"
OSPEC = "{OSPEC}"


def cases() -> list[Case]:
    cis = "fx/ciscrea"
    out = []
    add = out.append
    # --- CFD drag exports and tables: history reads one monitor, fit-damping a sweep
    for fmt, seed in [("starccm-csv", f"{cis}/starccm/surge/run_0.1ms.csv"),
                      ("cfx-mondata", f"{cis}/cfx/surge/run_0.1ms.csv"),
                      ("fluent-report", f"{cis}/fluent/heave/fz-0.1ms-rfile.out"),
                      ("fluent-legacy", "samples/fluent-legacy.txt")]:
        add(_c(f"history/{fmt}", "history", fmt, seed, "history", "{IN}", "--format", fmt,
               "--force-unconverged"))
    add(_c("fit-damping/plain-table", "fit-damping", "plain-table",
           f"{cis}/tables/table7_starccm.csv", "fit-damping", "{IN}", "-q", "-o", OSPEC))
    add(_c("fit-damping/plain-table-tsv", "fit-damping", "plain-table",
           f"{cis}/tables/table7_yaw_tab.tsv", "fit-damping", "{IN}", "--dof", "yaw", "-q",
           "-o", "{OUT}/new.yaml"))
    add(_c("fit-damping/cfx-post", "fit-damping", "cfx-post", f"{cis}/cfx/post_sway_heave.csv",
           "fit-damping", "{IN}", "--source", "cfx", "-q", "-o", "{OUT}/new.yaml"))
    add(_c("fit-damping/starccm-report", "fit-damping", "starccm-report",
           "samples/starccm-report.csv", "fit-damping", "{COMP}", "-q", "-o", "{OUT}/new.yaml",
           companion=_REPORT_SWEEP))
    add(_c("fit-damping/fluent-transcript", "fit-damping", "fluent-transcript",
           "samples/fluent-transcript.trn", "fit-damping", "{COMP}", "-q", "--force-unconverged",
           "-o", "{OUT}/new.yaml", companion=_RESIDUALS_SWEEP))
    for dof in ("surge", "yaw"):
        add(_c(f"fit-damping/sweep-file-{dof}", "fit-damping", "sweep-file",
               f"{cis}/starccm/{dof}.yaml", "fit-damping", "{IN}", "-q", "-o", OSPEC,
               yaml=True, weight=0.4))
    add(_c("fit-damping/sweep-file-fluent", "fit-damping", "sweep-file",
           f"{cis}/fluent/heave.yaml", "fit-damping", "{IN}", "-q", "-o", "{OUT}/new.yaml",
           yaml=True))
    add(_c("fit-damping/published-fit", "fit-damping", "published-fit",
           f"{cis}/published/cfx_table8.yaml", "fit-damping", "{IN}", "-q", "-o", OSPEC,
           yaml=True))
    add(_c("fit-damping/published-fit-csv", "fit-damping", "published-fit-csv",
           f"{cis}/published/experiment_table9.csv", "fit-damping", "{IN}", "--format",
           "published-fit-csv", "-q", "-o", "{OUT}/new.yaml"))
    # --- added mass
    add(_c("added-mass/wamit-1", "added-mass", "wamit-1", "fx/wamit/ciscrea_ma1.1",
           "added-mass", "{IN}", "--rho", "1025", "--length", "0.5", "-o", "{OUT}/new.yaml"))
    add(_c("added-mass/wamit-out", "added-mass", "wamit-out", "fx/wamit/ciscrea_ma1.out",
           "added-mass", "fx/wamit/ciscrea_ma1.1", "--out", "{IN}", "-o", "{OUT}/new.yaml"))
    add(_c("added-mass/wamit-gdf", "added-mass", "wamit-gdf", "samples/wamit-gdf.gdf",
           "added-mass", "fx/wamit/ciscrea_ma1.1", "--rho", "1025", "--gdf", "{IN}",
           "-o", "{OUT}/new.yaml"))
    for seed in ("fx/mcc/ciscrea_ma2_block.txt", "fx/mcc/ciscrea_ma2_list.txt",
                 "fx/mcc/rrc_rov_eq11.txt"):
        add(_c(f"added-mass/mcc-{Path(seed).stem}", "added-mass", "mcc", seed, "added-mass",
               "{IN}", "--axes", "fossen", *(("--negative",) if "rrc" in seed else ()),
               "-o", "{OUT}/new.yaml"))
    add(_c("added-mass/primitives", "added-mass", "primitives", "fx/primitives/SHAPES.yaml",
           "added-mass", "--primitives", "{IN}", "--rho", "1025", "-o", "{OUT}/new.yaml",
           yaml=True, weight=0.4))
    add(_c("added-mass/mesh-gdf", "added-mass", "wamit-gdf", "samples/wamit-gdf.gdf",
           "added-mass", "--mesh", "{IN}", "--rho", "1025", "--mesh-units", "m",
           "-o", "{OUT}/new.yaml", needs="capytaine"))
    # --- experiments
    add(_c("experiment-pool/timing-log", "experiment pool", "timing-log",
           f"{cis}/pool/ciscrea_pool_runs.csv", "experiment", "pool", "{IN}", "--thrust-table",
           f"{cis}/pool/ciscrea_thrust.csv", "-q", "-o", OSPEC, weight=0.3))
    add(_c("experiment-pool/thrust-table", "experiment pool", "thrust-table",
           f"{cis}/pool/ciscrea_thrust.csv", "experiment", "pool",
           f"{cis}/pool/ciscrea_pool_runs.csv", "--thrust-table", "{IN}", "-q",
           "-o", "{OUT}/new.yaml", weight=0.3))
    for seed in ("fx/pool/timing_events.csv", "fx/pool/timing_seconds.csv",
                 "fx/pool/timing_runs.csv"):
        fmt = "timing-events" if "events" in seed else "timing-log"
        add(_c(f"experiment-pool/{Path(seed).stem}", "experiment pool", fmt, seed,
               "experiment", "pool", "{IN}", "--thrust-table", "fx/pool/thrust_ciscrea.csv",
               "--model", "quadratic", "-q", "-o", "{OUT}/new.yaml", weight=0.3))
    add(_c("experiment-decay/tracker-text", "experiment decay", "tracker-text",
           "fx/decay/surge_tracker.txt", "experiment", "decay", "{IN}", "--setup",
           "fx/decay/setup_surge.yaml", "-o", "{OUT}/new.yaml", weight=0.3))
    add(_c("experiment-decay/plain-track", "experiment decay", "plain-track",
           "fx/decay/yaw_track.csv", "experiment", "decay", "{IN}", "--setup",
           "fx/decay/setup_yaw.yaml", "-o", "{OUT}/new.yaml"))
    add(_c("experiment-decay/decay-setup", "experiment decay", "decay-setup",
           "fx/decay/setup_surge.yaml", "experiment", "decay", "fx/decay/surge_tracker.txt",
           "--setup", "{IN}", "-o", "{OUT}/new.yaml", yaml=True, weight=0.3))
    for fmt, track in (("tracker-autotracker", "mass A"), ("dltdv-xypts", "pt1")):
        add(_c(f"experiment-decay/{fmt}", "experiment decay", fmt, f"samples/{fmt}.csv",
               "experiment", "decay", "--setup", "{COMP}", "-o", "{OUT}/new.yaml",
               companion=_DECAY_SETUP.replace("TRACK", track)))
    add(_c("experiment-trajectory/trajectory-log", "experiment trajectory", "trajectory-log",
           "gen/run.csv", "experiment", "trajectory", "{IN}", "--equation-error-only", "-q",
           "-o", "{OUT}/new.yaml", weight=0.4))
    add(_c("validate/trajectory-log", "validate", "trajectory-log", "gen/run.csv",
           "validate", SPEC, "{IN}", "--horizon", "5", "-o", "{OUT}/rep.yaml", weight=0.4))
    add(_c("validate/spec", "validate", "spec", "gen/spec.yaml", "validate", "{IN}",
           "gen/run.csv", "--horizon", "5", "-o", "{OUT}/rep.yaml", yaml=True, weight=0.4))
    # --- CFD studies
    add(_c("cfd-mesh-study/mesh-study", "cfd mesh-study", "mesh-study",
           "fx/seed001/mesh_study_table4.csv", "cfd", "mesh-study", "{IN}", "--selected",
           "0.025", "-o", "{OUT}/m.yaml"))
    for t in ("validation_table5", "validation_table6"):
        add(_c(f"cfd-validate/{t}", "cfd validate", "plain-table", f"fx/seed001/{t}.csv",
               "cfd", "validate", "{IN}", "--tolerance", "10", "-o", "{OUT}/v.yaml"))
    add(_c("cfd-pmm/history", "cfd pmm", "plain-table", "gen/heave_pmm.csv", "cfd", "pmm",
           "{IN}", "--motion", "heave", "--nondim", "none", "-o", "{OUT}/p.yaml"))
    add(_c("cfd-pmm/history-into", "cfd pmm", "plain-table", "gen/heave_pmm.csv", "cfd", "pmm",
           "{IN}", "--motion", "heave", "--amplitude", "0.02", "--frequency", "0.5",
           "--frequency-unit", "Hz", "--nondim", "none", "--into", OSPEC))
    add(_c("cfd-steady/table", "cfd steady", "plain-table", "gen/steady.csv", "cfd", "steady",
           "{IN}", "--force", "Z", "--term", "w", "--term", "w|w|", "-o", "{OUT}/s.yaml"))
    add(_c("cfd-steady/into", "cfd steady", "spec", "gen/spec.yaml", "cfd", "steady",
           "gen/steady_r.csv", "--force", "Y", "--term", "r", "--term", "r|r|",
           "--into", "{IN}", yaml=True, in_place=True))
    for t, extra in [("table11_parameter1", ("--order", "3")),
                     ("table13_convex_parameter2", ("--order", "cv")),
                     ("table15_pre_post", ("--change", "--order", "none"))]:
        add(_c(f"cfd-sweep/{t}", "cfd sweep", "plain-table", f"fx/seed001_sweeps/{t}.csv",
               "cfd", "sweep", "{IN}", *extra, "-o", "{OUT}/s.yaml"))
    # --- simulation inputs
    add(_c("simulate/waypoints", "simulate", "waypoints", "fx/missions/five_waypoints.csv",
           "simulate", "--mission", "{IN}", SPEC, "--report", "{OUT}/r.yaml",
           "-o", "{OUT}/m.csv", weight=0.3))
    add(_c("simulate/thrust-schedule", "simulate", "thrust-schedule",
           "samples/thrust-schedule.csv", "simulate", SPEC, "--schedule", "{IN}",
           "--duration", "2", "-o", "{OUT}/sim.csv", weight=0.4))
    add(_c("simulate/spec", "simulate", "spec", "gen/spec.yaml", "simulate", "{IN}",
           "--thrust", "surge=10", "--duration", "2", "-o", "{OUT}/sim.csv", yaml=True, weight=0.4))
    # --- thrusters
    add(_c("thrusters/thruster-layout", "thrusters", "thruster-layout",
           f"{cis}/thrusters/layout.yaml", "thrusters", SPEC, "--layout", "{IN}",
           "--report", "{OUT}/t.yaml", yaml=True, weight=0.4))
    add(_c("thrusters/propeller-thrust", "thrusters", "propeller-thrust",
           f"{cis}/thrusters/propeller_bollard.csv", "thrusters", SPEC, "--layout",
           "{COMP}", "--report", "{OUT}/t.yaml",
           companion="auvmodel_thrusters: 1\nthrusters:\n  - {name: T1, position: [0, 0, 0], "
                     "direction: [1, 0, 0], bollard: {INNAME}}\n"))
    add(_c("thrusters/spec", "thrusters", "spec", "gen/spec_thr.yaml", "thrusters", "{IN}",
           "--report", "{OUT}/t.yaml", yaml=True, weight=0.4))
    # --- spec consumers
    add(_c("merge/spec", "merge", "spec", "gen/spec.yaml", "merge", "{IN}", "-q",
           "-o", "{OUT}/m.yaml", yaml=True))
    add(_c("compensate/spec", "compensate", "spec", "gen/spec.yaml", "compensate", "{IN}",
           "--dof", "yaw", "--target-linear", "1.8", "--range", "-4", "4", "--warn-limits",
           "--model", "starccm-table8",
           "-o", "{OUT}/c.yaml", yaml=True))
    add(_c("rigid-body/spec", "rigid-body", "spec", "gen/spec.yaml", "rigid-body", "{IN}",
           "--mass", "15", "--cg", "0", "0", "0.01", "--inertia", "0.2", "0.3", "0.3",
           "-o", "{OUT}/r.yaml", yaml=True, weight=0.4))
    add(_c("linearize/spec", "linearize", "spec", "gen/spec.yaml", "linearize", "{IN}",
           "--uncertain", "surge", "-o", "{OUT}/l.yaml", "--matlab", "{OUT}/l.m", yaml=True,
           weight=0.4))
    add(_c("uncertainty/spec", "uncertainty", "spec", "gen/spec.yaml", "uncertainty", "{IN}",
           "--samples", "4", "--duration", "1", "--dt", "0.05", "--step", "surge=10",
           "-o", "{OUT}/u.yaml", yaml=True, weight=0.4))
    add(_c("diff/spec", "diff", "spec", "gen/spec.yaml", "diff", "{IN}", SPEC, yaml=True))
    for kind, name in (("json", "e.json"), ("gz-sim", "e.sdf"), ("uuv", "e.xacro"),
                       ("mss-mat", "e.mat")):
        add(_c(f"export/{kind}", "export", "spec", "gen/spec.yaml", "export", "{IN}",
               "--kind", kind, *(("--neutrally-buoyant",) if kind in ("gz-sim", "uuv")
                                 else ()), "-o", f"{{OUT}}/{name}", yaml=True))
    # --- build and batch
    add(_c("build/manifest", "build", "manifest", "fx/ciscrea/quick_manifest.yaml", "build",
           "{IN}", "--outdir", "{OUT}/build", yaml=True, weight=0.3))
    add(_c("batch/manifest", "batch", "manifest", "fx/ciscrea/quick_manifest.yaml", "batch",
           "{IN}", "--outdir", "{OUT}/batch", "--json", "{OUT}/b.json", yaml=True,
           failure_reports=("b.json",), weight=0.3))
    # --- simulator model imports
    for fmt, suffix in (("gz-sdf", ".sdf"), ("uuv-xacro", ".xacro"), ("uuv-params", ".yaml"),
                        ("model-json", ".json"), ("mss-mat", ".mat")):
        extra = ("--mass-properties", "fx/imports/rexrov_mass_properties.yaml") \
            if fmt == "uuv-params" else ()
        add(_c(f"import/{fmt}", "import", fmt, f"samples/{fmt}{suffix}", "import", "{IN}",
               "--format", fmt, *extra, "-o", "{OUT}/new.yaml", yaml=fmt == "uuv-params",
               binary=fmt == "mss-mat", weight=0.4))
    add(_c("import/mass-properties", "import", "mass-properties",
           "fx/imports/rexrov_mass_properties.yaml", "import", "samples/uuv-params.yaml",
           "--format", "uuv-params", "--mass-properties", "{IN}", "-o", "{OUT}/new.yaml",
           yaml=True, weight=0.4))
    return out


def _report_sweep(source: str, first_run: str) -> str:
    """A sweep file over three STAR-CCM+ reports whose first run names the input."""
    return ("auvmodel_sweep: 1\nsource: " + source + "\ndof: surge\nrho: 1023.0\n"
            "speed_unit: m/s\ncolumn: Drag\nruns:\n  - " + first_run + "\n"
            "  - {speed: 0.2, file: report_b.csv}\n  - {speed: 0.3, file: report_c.csv}\n")


_REPORT_SWEEP = _report_sweep("report", "{speed: 0.1, file: {INNAME}}")
_RESIDUALS_SWEEP = _report_sweep("residuals",
                                 "{speed: 0.1, file: report_a.csv, residuals: {INNAME}}")
_DECAY_SETUP = """\
auvmodel_decay_setup: 1
dof: surge
rig: pendulum
fluid: {rho: 998.2}
frame_rate: 30.0
track: {file: {INNAME}, name: TRACK}
y_up: true
scale: {factor: 1.0}
pivot: [0.0, 0.0]
rod: {length: 0.5, mass: 0.050, inertia: 0.00417, cg_from_pivot: 0.25}
model: {mass: 1.6, inertia: 0.0012, displaced_volume: 5.5e-4, cg_from_pivot: 0.3,
        cb_from_pivot: 0.3}
"""

QUICK_MANIFEST = """\
auvmodel_manifest: 1
name: QUICK
fluid: {rho: 1023.0, g: 9.81}
reference_point: {name: CG, position: [0.0, 0.0, 0.0]}
rigid_body: {mass: 15.643, cg: [0.0, 0.0, 0.0], inertia: [0.2473, 0.3698, 0.3578]}
added_mass:
  - {file: ../mcc/ciscrea_ma2_block.txt, axes: fossen}
damping:
  - {file: starccm/surge.yaml}
  - {file: published/cfx_table8.yaml}
exports: [json]
"""


def _run_cli(argv: list[str]) -> None:
    from click.testing import CliRunner

    from auvmodel.cli.main import cli
    res = CliRunner().invoke(cli, argv)
    if res.exit_code != 0:
        raise RuntimeError(f"preparing the fuzz workspace: auvmodel {' '.join(argv)} failed:"
                           f"\n{res.output}{res.exception!r}")


def prepare(ws: Path) -> None:
    """Fill the workspace ``ws`` with the good inputs every case starts from."""
    import numpy as np
    sys.path.insert(0, str(ROOT / "tests"))
    from format_samples import BINARY, SAMPLES, mat_sample
    shutil.copytree(ROOT / "fixtures", ws / "fx")
    (ws / "fx/ciscrea/quick_manifest.yaml").write_text(QUICK_MANIFEST)
    samples = ws / "samples"
    samples.mkdir()
    for fmt, (text, suffix) in SAMPLES.items():
        if text is None:
            continue
        data = mat_sample() if fmt in BINARY else text.encode()
        (samples / f"{fmt}{suffix}").write_bytes(data)
    for name, drag in (("a", 0.3), ("b", 1.1), ("c", 2.4)):
        (samples / f"report_{name}.csv").write_text(
            f"Report Name, Value, Unit, \nDrag, {drag}, N, \n")
    gen = ws / "gen"
    gen.mkdir()
    spec = gen / "spec.yaml"
    cis = ws / "fx/ciscrea"
    with contextlib.redirect_stderr(io.StringIO()):
        _run_cli(["rigid-body", "--mass", "15.6", "--cg", "0", "0", "0.01", "--inertia", "0.25",
                  "0.37", "0.36", "--volume", "0.0152", "--cb", "0", "0", "0", "--rho", "1023",
                  "-o", str(spec)])
        _run_cli(["added-mass", str(ws / "fx/mcc/ciscrea_ma2_block.txt"), "--axes", "fossen",
                  "-o", str(spec)])
        for dof in ("surge", "sway", "heave", "yaw"):
            _run_cli(["fit-damping", str(cis / f"starccm/{dof}.yaml"), "-q", "-o", str(spec)])
        _run_cli(["fit-damping", str(cis / "published/starccm_table8_yaw.yaml"), "-q",
                  "-o", str(spec)])
        spec_thr = gen / "spec_thr.yaml"
        shutil.copy(spec, spec_thr)
        _run_cli(["thrusters", str(spec_thr), "--layout", str(cis / "thrusters/layout.yaml"),
                  "-o", str(spec_thr)])
    # a forced heave oscillation: F = M_A a w^2 sin - D a w cos
    a, f_hz, ma, d = 0.02, 0.5, 12.0, 30.0
    w = 2 * math.pi * f_hz
    t = np.arange(0, 12.0, 0.02)
    z = a * np.sin(w * t)
    fz = ma * a * w * w * np.sin(w * t) - d * a * w * np.cos(w * t)
    (gen / "heave_pmm.csv").write_text("t (s),z (m),Fz (N)\n" + "".join(
        f"{x:.4f},{y:.6e},{g:.6e}\n" for x, y, g in zip(t, z, fz)))
    # steady coefficients: Z = -(8 w + 30 w|w|); N = -(0.5 r + 0.7 r|r|)
    ws_ = np.linspace(-0.5, 0.5, 11)
    (gen / "steady.csv").write_text("w (m/s),Z (N)\n" + "".join(
        f"{v:.3f},{-(8 * v + 30 * v * abs(v)):.6f}\n" for v in ws_))
    rs = np.linspace(-1.0, 1.0, 9)
    (gen / "steady_r.csv").write_text("r (rad/s),Y (N)\n" + "".join(
        f"{v:.3f},{-(0.5 * v + 0.7 * v * abs(v)):.6f}\n" for v in rs))
    from auvmodel.pipeline.experiments import synthetic as sy
    sy.write_csv(sy.synthesize(duration=40.0, seed=7), gen / "run.csv")
