"""Identification from one synthetic run written in each real format: CSV, a ROS 2 bag
(sqlite3 folder and .db3 file, .mcap file) and MAVLink .tlogs (LOCAL_POSITION_NED or
ODOMETRY velocities).  Every format reads back the CSV's channels (frames and clocks
converted right); through ``auvmodel experiment trajectory`` the CSV, the bag folder and the
tlog each recover the known model and give what the CSV gives."""
from __future__ import annotations

import pytest
import yaml
from click.testing import CliRunner

pytest.importorskip("rosbags")
pytest.importorskip("pymavlink")

from auvmodel.cli.main import cli  # noqa: E402
from auvmodel.parsers.records import DOFS  # noqa: E402
from auvmodel.pipeline.experiments import synthetic as sy  # noqa: E402
from auvmodel.pipeline.experiments import synthetic_formats as sf  # noqa: E402

pytestmark = pytest.mark.slow
TRUE = {"inertia": sy.ROV.mass, "linear": sy.ROV.linear, "quadratic": sy.ROV.quadratic}
# relative bounds on a 60-s run (test_experiments_identification states the accuracy on
# longer CSV logs)
TOLERANCE = {"inertia": 0.01, "linear": 0.05, "quadratic": 0.03}
# identified through the CLI (the .mcap file and the ODOMETRY tlog: their channels are
# compared with the CSV's below, which is what decides the identification)
FORMATS = ["db3 folder", "tlog"]
OPTIONS = {"db3 folder": ["--topic", "odometry=/rov/odom", "--topic", "imu=/rov/imu"]}


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("formats")
    log = sf.with_attitude(sy.synthesize(duration=60.0, seed=3))
    sy.write_csv(log, folder / "run.csv")
    # no per-thruster command topics: the bag reader's commands are tested on small bags
    sf.write_bag(log, folder / "run_db3", "sqlite3", thrusters=False)
    mcap = sf.write_bag(log, folder / "run_mcap", "mcap", thrusters=False)
    sf.write_tlog(log, folder / "run.tlog")
    sf.write_tlog(log, folder / "odometry.tlog", velocity="ODOMETRY")
    return folder, {"csv": folder / "run.csv", "db3 folder": folder / "run_db3",
                    "mcap file": mcap, "tlog": folder / "run.tlog",
                    "tlog odometry": folder / "odometry.tlog",
                    "db3 file": folder / "run_db3" / "run_db3.db3"}


def identified(folder, path, name):
    spec = folder / f"{name.replace(' ', '_')}.yaml"
    res = CliRunner().invoke(cli, ["experiment", "trajectory", str(path), "-o", str(spec),
                                   *OPTIONS.get(name, [])], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    damping = yaml.safe_load(spec.read_text())["damping"]
    out = {}
    for dof in DOFS:
        src = damping[dof]["sources"]["trajectory"]
        ident = src["identification"]
        out[dof] = {t: ident[t]["value"] for t in TRUE}
        out[dof]["ci95"] = {t: ident[t]["ci95"] for t in TRUE}
        out[dof]["inputs"] = src["inputs"]
    return out


@pytest.fixture(scope="module")
def results(logs):
    folder, paths = logs
    return {name: identified(folder, paths[name], name) for name in ["csv", *FORMATS]}


def test_every_format_reads_the_channels_of_the_csv(logs):
    from auvmodel.parsers import registry

    _, paths = logs
    csv = registry.read(paths["csv"])
    for name in ("db3 file", "mcap file", "tlog", "tlog odometry"):
        log = registry.read(paths[name])
        for k, c in csv.channels.items():
            assert log.channels[k].times == pytest.approx(c.times, abs=1e-6), (name, k)
            # LOCAL_POSITION_NED: back to the body frame through the slerped attitude
            tol = 5e-4 if name == "tlog" and k in "uvw" else 2e-4
            assert log.channels[k].values == pytest.approx(c.values, rel=1e-5, abs=tol), \
                (name, k)


@pytest.mark.parametrize("name", ["csv", *FORMATS])
def test_each_format_recovers_the_known_model(results, name):
    for j, dof in enumerate(DOFS):
        for term, truth in TRUE.items():
            value = results[name][dof][term]
            assert value == pytest.approx(truth[j], rel=TOLERANCE[term]), (name, dof, term)


@pytest.mark.parametrize("name", ["csv", *FORMATS])
def test_each_format_holds_the_truth_inside_its_95_percent_intervals(results, name):
    """18 intervals of one 60-s run: at 95 % about one may miss by chance, so at most two
    may (the coverage over independent runs is in test_experiments_identification)."""
    outside = [(dof, term, truth[j], results[name][dof]["ci95"][term])
               for j, dof in enumerate(DOFS) for term, truth in TRUE.items()
               if not (results[name][dof]["ci95"][term][0] <= truth[j]
                       <= results[name][dof]["ci95"][term][1])]
    assert len(outside) <= 2, (name, outside)


@pytest.mark.parametrize("name", FORMATS)
def test_bag_and_tlog_give_what_the_csv_of_the_same_run_gives(results, name):
    print(name, "largest relative difference from the CSV:",
          max(abs(results[name][d][t] / results["csv"][d][t] - 1) for d in DOFS for t in TRUE))
    for dof in DOFS:
        for term in TRUE:
            # the CSV keeps 6 significant digits, the NED velocities of LOCAL_POSITION_NED
            # go through the interpolated attitude: differences far below the intervals
            assert results[name][dof][term] == pytest.approx(results["csv"][dof][term],
                                                             rel=3e-4), (name, dof, term)


def test_provenance_names_the_format_and_hashes_the_bag_folder(results):
    assert results["db3 folder"]["surge"]["inputs"][0]["read_as"] == "ros2-bag"
    assert results["tlog"]["surge"]["inputs"][0]["read_as"] == "mavlink-tlog"
    assert len(results["db3 folder"]["surge"]["inputs"][0]["sha256"]) == 64


# the known model as a spec: M_RB 20 kg and inertia 0.3 0.4 0.45, M_A the rest of ROV.mass
MCC = "# kg / kg.m / kg.m^2\n" + "".join(
    " ".join(str(v if i == j else 0) for j in range(6)) + "\n"
    for i, v in enumerate((6, 13, 15, 0.2, 0.2, 0.15)))
DAMPING = "dof,linear,quadratic\n" + "".join(
    f"{d},{lin},{q}\n" for d, lin, q in zip(DOFS, sy.ROV.linear, sy.ROV.quadratic))


def test_validate_reads_the_bag_folder_and_the_tlog_with_topic_options(logs):
    folder, paths = logs
    spec = folder / "true.yaml"
    (folder / "am.mcc").write_text(MCC)
    (folder / "known.csv").write_text(DAMPING)
    runner = CliRunner()
    for argv in (["rigid-body", "--mass", "20", "--cg", "0", "0", "0", "--inertia", "0.3",
                  "0.4", "0.45", "-o", spec],
                 ["added-mass", folder / "am.mcc", "--axes", "fossen", "-o", spec],
                 ["fit-damping", folder / "known.csv", "--format", "published-fit-csv",
                  "--source", "known", "-o", spec]):
        res = runner.invoke(cli, [str(a) for a in argv], catch_exceptions=False)
        assert res.exit_code == 0, res.output
    report = folder / "report.yaml"
    res = runner.invoke(cli, ["validate", str(spec), str(paths["db3 folder"]),
                              str(paths["tlog"]), "--topic", "imu=/rov/imu", "--topic",
                              "velocity=LOCAL_POSITION_NED", "--min-fit", "90",
                              "-o", str(report)], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    rep = yaml.safe_load(report.read_text())
    assert [i["read_as"] for i in rep["inputs"]] == ["ros2-bag", "mavlink-tlog"]
    fits = [[d["fit_percent"] for d in run["dofs"].values()] for run in rep["runs"]]
    assert min(map(min, fits)) > 90.0 and rep["gate"]["passed"]
    assert fits[0] == pytest.approx(fits[1], abs=0.05)      # the same run, two formats
