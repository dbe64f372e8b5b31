"""One good inline sample per registered format, for the registry contract tests.

(file content, its usual suffix); ``None`` content means the sample is a fixture file.
"""
from __future__ import annotations

FAMILIES = {"table", "report", "residuals", "sweep-file", "published-fit", "added-mass",
            "wamit-out", "hydrostatics", "mesh", "thrust-table", "timing-log", "track",
            "decay-setup", "mesh-study", "waypoints", "thrust-schedule", "simulator-model",
            "trajectory-log"}

SAMPLES = {
    # CFD drag exports
    "starccm-csv": ('"Iteration","Drag Monitor: Drag Monitor (N)"\n1,0.5\n2,0.4\n', ".csv"),
    "starccm-report": ("Report Name, Value, Unit, \nDrag, 12.5, N, \n", ".csv"),
    "cfx-mondata": ('"ACCUMULATED TIMESTEP","USER POINT,Drag X [N]"\n1,2.0e+00\n', ".csv"),
    "cfx-post": ("[Name]\nn\n\n[Data]\nVelocity [ m s^-1 ], Drag [ N ]\n0.1, 2.0\n", ".csv"),
    "fluent-report": ('"d-rfile"\n"Iteration" "d"\n("Iteration" "d")\n1 0.5\n2 0.4\n', ".out"),
    "fluent-legacy": ('"Drag Convergence"\n"Flow Time" "cd"\n5.00000e-03     7.61066e-02\n'
                      "1.00000e-02     2.74378e-03\n", ".txt"),
    "plain-table": ("speed (m/s),surge (N)\n0.1,0.273\n0.2,1.06\n", ".csv"),
    "fluent-transcript": ("  iter  continuity  x-velocity     time/iter\n"
                          "     1  1.0000e+00  2.0979e-02  0:53:12  399\n", ".trn"),
    "published-fit": ("auvmodel_published_fit: 1\nsource: s\nfits:\n"
                      "  - {dof: surge, linear: 1.0, quadratic: 2.0}\n", ".yaml"),
    "published-fit-csv": ("dof,linear,quadratic\nsurge,1.0,2.0\n", ".csv"),
    "sweep-file": (None, ".yaml"),              # needs run files: the CISCREA fixture
    # added mass
    "wamit-1": ("".join(f"0.0 {i} {i} 1.0\n" for i in range(1, 7)), ".1"),
    "wamit-out": (" WAMIT  Version 7.2\n Gravity: 9.81  Length scale: 1.0\n", ".out"),
    "wamit-hst": (" WAMIT -- Force Output File -- s.hst\n3 3 1.0\n4 4 2.0\n", ".hst"),
    "wamit-gdf": ("one panel\n1.0 9.80665\n0 0\n1\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n", ".gdf"),
    "mcc": ("# kg / kg.m / kg.m^2\n" + "".join(
        " ".join("1.0" if i == j else "0.0" for j in range(6)) + "\n" for i in range(6)),
        ".mcc"),
    # experiments
    "thrust-table": ("command,surge+ (N),surge- (N)\n30,0.2,0.14\n40,0.65,0.45\n", ".csv"),
    "timing-log": ("run,dof,direction,command,fps,frame_start,frame_end,distance\n"
                   "s1,surge,+1,80,15,45,123,2.5\n", ".csv"),
    "timing-events": ("# auvmodel timing log v1\n# fps_nominal=25 pool_length_m=2.5\n"
                      "# run=r1 dof=surge direction=+1 command=80\nrun_id,event,frame,note\n"
                      "r1,start_line,112,\nr1,end_line,243,\n", ".csv"),
    "tracker-text": ("mass_A\nt\tx\ty\n0.0\t0.1\t-0.49\n0.033\t0.098\t-0.49\n"
                     "0.067\t0.094\t-0.491\n", ".txt"),
    "tracker-autotracker": ("mass A_position,,,\nframe,score,x_target,y_target\n"
                            "31,132.9,3.417,-2.667\n32,75.3,3.392,-2.647\n"
                            "33,214.3,3.434,-2.688\n", ".csv"),
    "dltdv-xypts": ("pt1_cam1_X,pt1_cam1_Y\n388.9,191.1\nNaN,NaN\n389.4,189.6\n"
                    "388.4,190.3\n", ".csv"),
    "plain-track": ("frame,x,y\n0,0.1,-0.49\n1,0.098,-0.49\n2,0.094,-0.491\n", ".csv"),
    "decay-setup": ("auvmodel_decay_setup: 1\ndof: yaw\nrig: torsion\nfluid: {rho: 1025.0}\n"
                    "frame_rate: 30\nspring: {torsion_constant: 0.12}\nmodel: {mass: 0.6}\n",
                    ".yaml"),
    # CFD studies and simulation inputs
    "mesh-study": ("face size (m),cells (-),drag (N)\n0.02,5062880,2108.3\n0.025,4493577,2105.168\n"
                   "0.1,abnormal,/\n", ".csv"),
    "waypoints": ("# two legs\nx (m),y (m)\n0,0\n20,0\n20,10\n", ".csv"),
    "thrust-schedule": ("t (s),X (N),Y (N),Z (N),K (N m),M (N m),N (N m)\n0,5,0,0,0,0,0\n"
                        "10,0,0,0,0,0,0.5\n", ".csv"),
}
# thrusters: one propeller's bollard table, a thruster layout
SAMPLES.update({
    "propeller-thrust": ("# dead_band: 20\ncommand (%),forward (N),reverse (N)\n30,0.5,0.3\n"
                         "100,9.0,6.5\n", ".csv"),
    "thruster-layout": ("auvmodel_thrusters: 1\nthrusters:\n  - {name: T1, position: [0, 0, 0],"
                        " direction: [1, 0, 0], quadratic: [0.001, 0.0007], "
                        "command_limits: [-100, 100]}\n", ".yaml"),
})
FAMILIES |= {"propeller-thrust", "thruster-layout"}

# simulator model files (import): text samples; the MAT one is binary, made on demand
SAMPLES.update({
    "gz-sdf": ('<?xml version="1.0"?>\n<sdf version="1.9"><model name="m"><link name="b"/>'
               '<plugin filename="gz-sim-hydrodynamics-system" '
               'name="gz::sim::systems::Hydrodynamics"><link_name>b</link_name>'
               '<xU>-1</xU></plugin></model></sdf>\n', ".sdf"),
    "uuv-xacro": ('<?xml version="1.0"?>\n<robot name="r"><gazebo><plugin name="p" '
                  'filename="libuuv_underwater_object_ros_plugin.so"><link name="b">'
                  '<volume>0.1</volume><center_of_buoyancy>0 0 0.01</center_of_buoyancy>'
                  '<hydrodynamic_model><type>fossen</type><added_mass>' + " ".join(
                      ["1"] + ["0"] * 35) + '</added_mass><linear_damping>-1 -1 -1 -1 -1 -1'
                  '</linear_damping><quadratic_damping>-2 -2 -2 -2 -2 -2</quadratic_damping>'
                  '</hydrodynamic_model></link></plugin></gazebo></robot>\n', ".xacro"),
    "uuv-params": ("mass: 10.0\nMa: [1, 1, 1, 0.1, 0.1, 0.1]\nlinear_damping: [-1, -1, -1, "
                   "-1, -1, -1]\nquad_damping: [-2, -2, -2, -2, -2, -2]\n", ".yaml"),
    "model-json": ('{"format": "auvmodel-fossen-model", "D_L": null, "D_Q": null}\n',
                      ".json"),
    "mss-mat": (b"", ".mat"),
})
# free-running logs
SAMPLES["trajectory-log"] = ("t (s),u (m/s),r (deg/s),X (N),N (N m)\n0.0,0.1,,5,0\n"
                             "0.1,,1.5,5,0\n", ".csv")

# binary free-running logs, written by their own libraries (binary_sample)
SAMPLES.update({"ros2-bag": (b"", ".mcap"), "mavlink-tlog": (b"", ".tlog")})

BINARY = {"mss-mat", "ros2-bag", "mavlink-tlog"}


def binary_sample(fmt: str) -> bytes:
    """The bytes of a small good file of a binary format (skips without its library)."""
    if fmt == "mss-mat":
        return mat_sample()
    import pytest

    from auvmodel.pipeline.experiments import synthetic, synthetic_formats
    log = synthetic.synthesize(duration=2.0, seed=1)
    if fmt == "mavlink-tlog":
        pytest.importorskip("pymavlink")
        import tempfile
        from pathlib import Path
        with tempfile.TemporaryDirectory() as d:
            return synthetic_formats.write_tlog(log, Path(d) / "s.tlog").read_bytes()
    pytest.importorskip("rosbags")
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory() as d:
        return synthetic_formats.write_bag(log, Path(d) / "s", "mcap").read_bytes()


def mat_sample() -> bytes:
    import io

    import numpy as np
    import scipy.io
    buf = io.BytesIO()
    scipy.io.savemat(buf, {"vessel": {"MA": np.eye(6), "D": np.eye(6), "main": {"m": 10.0}}})
    return buf.getvalue()


RECORD = {"starccm-report": "ReportTable", "fluent-transcript": "ResidualHistory",
          "published-fit": "PublishedFits", "published-fit-csv": "PublishedFits",
          "sweep-file": "SweepFile", "wamit-1": "HydroCoefficients", "wamit-out": "WamitRun",
          "wamit-hst": "Matrix6", "mcc": "Matrix6", "wamit-gdf": "PanelMesh",
          "thrust-table": "ThrustTable", "timing-log": "TimingLog",
          "timing-events": "TimingLog", "decay-setup": "DecaySetup",
          "tracker-text": "TrackSet", "tracker-autotracker": "TrackSet",
          "dltdv-xypts": "TrackSet", "plain-track": "TrackSet", "mesh-study": "MeshTable",
          "waypoints": "Waypoints", "thrust-schedule": "ThrustSchedule"}
RECORD.update({"propeller-thrust": "PropellerThrust", "thruster-layout": "ThrusterLayout"})
RECORD.update({f: "SimulatorModel" for f in ("gz-sdf", "uuv-xacro", "uuv-params",
                                              "model-json", "mss-mat")})
RECORD.update({f: "TrajectoryLog" for f in ("trajectory-log", "ros2-bag", "mavlink-tlog")})
RECORD.update({f: "Table" for f in SAMPLES if f not in RECORD})

# options a format needs to read its sample (no density is ever defaulted)
READ_OPTIONS = {"wamit-1": {"nondimensional": True}, "wamit-hst": {"nondimensional": True}}
