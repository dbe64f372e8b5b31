"""Synthetic free-running logs written as a ROS 2 bag and as a MAVLink ``.tlog``.

The log of :func:`synthetic.synthesize` (its sensor samples, noise and DVL offset kept) is
written with the libraries the real tools use — ``rosbags`` for the bag, ``pymavlink``'s
encoder for the telemetry log — so that reading it back goes through the same code as a
vehicle's own log.  The synthetic model has no restoring forces, so any attitude is
consistent with it; the one written is the truth's, integrated from its body rates at
its own step (R ← R·exp(ω dt), heading ``psi0`` at the start), so that rotated velocities and
the attitude agree as they do in a real navigation solution.

Bag (REP 103: body FLU, world ENU): ``/rov/odom`` ``nav_msgs/msg/Odometry`` at the DVL
samples (twist: the DVL velocities and the IMU rates interpolated; pose: position and
orientation), ``/rov/imu`` ``sensor_msgs/msg/Imu`` at the IMU samples (orientation and
rates; no acceleration: covariance −1), ``/rov/wrench`` ``geometry_msgs/msg/WrenchStamped``
at the command samples, and with ``thrusters=True`` one ``std_msgs/msg/Float64``
``/model/rov/joint/thrusterK_joint/cmd_thrust`` per DOF carrying its τ component (one
equivalent thruster per DOF on a unit lever arm, N).  Header stamps are the sensor times;
the bag's receive time is ``latency`` later.

Telemetry log (MAVLink, NED/FRD, system 1 component 1, the ground station system 255):
``HEARTBEAT`` at 1 Hz from both, ``ATTITUDE`` at the IMU samples, ``LOCAL_POSITION_NED``
(NED velocities R·ν₁) or ``ODOMETRY`` (``MAV_FRAME_BODY_FRD`` velocities) at the DVL
samples, τ as ``NAMED_VALUE_FLOAT`` ``X`` .. ``N`` and the commands as ``SERVO_OUTPUT_RAW``
at the command samples, with the stated linear map PWM = 1500 µs + τ_k / ``PWM_SCALE[k]``
(servo k+1 is DOF k's equivalent thruster; clipped to 1100–1900 µs).  Record timestamps
are the sample times; ``time_boot_ms`` counts from ``boot`` seconds before the log starts.
"""
from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from auvmodel.parsers.ros2_bag import euler_matrix, flu_to_frd, matrix_euler, \
    matrix_quaternion, NED_FROM_ENU, FLU_FROM_FRD
from auvmodel.pipeline.experiments.synthetic import SyntheticLog

PWM_SCALE = np.array([0.1, 0.1, 0.1, 0.005, 0.005, 0.005])   # [N/µs | N m/µs]
PWM_NEUTRAL = 1500
PSI0 = np.radians(30.0)            # [rad] heading at the start


def _log_t0(log: SyntheticLog) -> float:
    """The log time of truth time 0: the command clock starts on it."""
    return float(log.channels["X"][0][0])


def truth_attitude(log: SyntheticLog, psi0: float = PSI0) -> np.ndarray:
    """R_NED←FRD (n×3×3) at the truth's times, integrated from its body rates."""
    R = euler_matrix([(0.0, 0.0, psi0)])[0]
    out = np.empty((log.truth_t.size, 3, 3))
    w = log.truth_nu[:, 3:]
    dt = np.diff(log.truth_t, append=log.truth_t[-1])
    for k in range(log.truth_t.size):
        out[k] = R
        wk = w[k] * dt[k]
        a = float(np.linalg.norm(wk))
        if a > 0:
            x = wk / a
            K = np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])
            R = R @ (np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K)   # Rodrigues
    return out


class _Truth:
    """The truth's attitude (slerped) and NED position (linear) at any log time."""

    def __init__(self, log: SyntheticLog, psi0: float):
        from scipy.spatial.transform import Rotation, Slerp

        self.t = _log_t0(log) + log.truth_t
        R = truth_attitude(log, psi0)
        self._slerp = Slerp(self.t, Rotation.from_matrix(R))
        v = np.einsum("nij,nj->ni", R, log.truth_nu[:, :3])
        self._pos = np.r_[np.zeros((1, 3)), np.cumsum(v[:-1] * np.diff(self.t)[:, None], 0)]

    def attitude(self, times) -> np.ndarray:
        return self._slerp(np.clip(times, self.t[0], self.t[-1])).as_matrix()

    def position(self, times) -> np.ndarray:
        return np.stack([np.interp(times, self.t, self._pos[:, k]) for k in range(3)], 1)


def with_attitude(log: SyntheticLog, psi0: float = PSI0) -> SyntheticLog:
    """``log`` with the attitude phi theta psi [rad] the bag and the telemetry log carry, at
    the IMU samples, unwrapped (for a CSV of the same run)."""
    t = log.channels["p"][0]
    e = np.unwrap(matrix_euler(_Truth(log, psi0).attitude(t)), axis=0)
    ch = dict(log.channels)
    for k, n in enumerate(("phi", "theta", "psi")):
        ch[n] = (t, e[:, k])
    return SyntheticLog(ch, log.truth_t, log.truth_nu)


def _vel(log: SyntheticLog, names: str, at: np.ndarray | None = None) -> np.ndarray:
    """The logged channels ``names`` as n×3, at their own samples or interpolated at ``at``."""
    cols = []
    for n in names:
        ts, vs = log.channels[n]
        cols.append(vs if at is None else np.interp(at, ts, vs))
    return np.stack(cols, axis=1)


# ---------------------------------------------------------------- ROS 2 bag

def write_bag(log: SyntheticLog, path, storage: str = "sqlite3", latency: float = 0.002,
              thrusters: bool = True, psi0: float = PSI0) -> Path:
    """Write ``log`` as a ROS 2 bag folder ``path`` (module docstring); ``storage``
    ``sqlite3`` or ``mcap``.  Returns the storage file (``path/NAME.db3`` or ``.mcap``)."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    truth = _Truth(log, psi0)
    plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[storage]

    def header(t, frame):
        sec = int(np.floor(t))
        return T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=int(round((t - sec) * 1e9))
                                                   % 1_000_000_000),
            frame_id=frame)

    def vec(x):
        return T["geometry_msgs/msg/Vector3"](x=float(x[0]), y=float(x[1]), z=float(x[2]))

    def quat(q):
        return T["geometry_msgs/msg/Quaternion"](x=float(q[0]), y=float(q[1]), z=float(q[2]),
                                                 w=float(q[3]))

    def enu_quaternions(times):
        R_enu_flu = NED_FROM_ENU.T @ truth.attitude(times) @ FLU_FROM_FRD.T
        return matrix_quaternion(R_enu_flu)

    msgs = []                       # (receive time, order, topic, msgtype, message)
    t_dvl = log.channels["u"][0]
    uvw, pqr_dvl = _vel(log, "uvw"), _vel(log, "pqr", t_dvl)
    q_dvl = enu_quaternions(t_dvl)
    p_enu = truth.position(t_dvl) @ NED_FROM_ENU      # rows: (T⁻¹ p)ᵀ, T symmetric
    zeros36 = np.zeros(36)
    for k, t in enumerate(t_dvl):
        pose = T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=p_enu[k, 0], y=p_enu[k, 1], z=p_enu[k, 2]),
            orientation=quat(q_dvl[k]))
        twist = T["geometry_msgs/msg/Twist"](linear=vec(flu_to_frd(uvw[k])),
                                             angular=vec(flu_to_frd(pqr_dvl[k])))
        msgs.append((t, 0, "/rov/odom", "nav_msgs/msg/Odometry", T["nav_msgs/msg/Odometry"](
            header=header(t, "odom"), child_frame_id="base_link",
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=zeros36),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist,
                                                             covariance=zeros36))))
    t_imu = log.channels["p"][0]
    pqr, q_imu = _vel(log, "pqr"), enu_quaternions(t_imu)
    cov0, cov_none = np.zeros(9), np.r_[-1.0, np.zeros(8)]
    for k, t in enumerate(t_imu):
        msgs.append((t, 1, "/rov/imu", "sensor_msgs/msg/Imu", T["sensor_msgs/msg/Imu"](
            header=header(t, "imu_link"), orientation=quat(q_imu[k]),
            orientation_covariance=cov0, angular_velocity=vec(flu_to_frd(pqr[k])),
            angular_velocity_covariance=cov0, linear_acceleration=vec((0.0, 0.0, 0.0)),
            linear_acceleration_covariance=cov_none)))
    t_cmd = log.channels["X"][0]
    tau = _vel(log, "XYZ"), _vel(log, "KMN")
    for k, t in enumerate(t_cmd):
        msgs.append((t, 2, "/rov/wrench", "geometry_msgs/msg/WrenchStamped",
                     T["geometry_msgs/msg/WrenchStamped"](
                         header=header(t, "base_link"),
                         wrench=T["geometry_msgs/msg/Wrench"](
                             force=vec(flu_to_frd(tau[0][k])),
                             torque=vec(flu_to_frd(tau[1][k]))))))
        if thrusters:
            for j, v in enumerate(np.r_[tau[0][k], tau[1][k]]):
                msgs.append((t, 3 + j, f"/model/rov/joint/thruster{j + 1}_joint/cmd_thrust",
                             "std_msgs/msg/Float64", T["std_msgs/msg/Float64"](data=float(v))))
    msgs.sort(key=lambda m: (m[0], m[1]))
    path = Path(path)
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conns = {}
        for _, _, topic, msgtype, _ in msgs:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=ts)
        for t, _, topic, msgtype, msg in msgs:
            writer.write(conns[topic], int(round((t + latency) * 1e9)),
                         ts.serialize_cdr(msg, msgtype))
    return path / f"{path.name}.{'db3' if storage == 'sqlite3' else 'mcap'}"


# ---------------------------------------------------------------- MAVLink telemetry log

def write_tlog(log: SyntheticLog, path, velocity: str = "LOCAL_POSITION_NED",
               boot: float = 60.0, psi0: float = PSI0) -> Path:
    """Write ``log`` as a ``.tlog`` (module docstring); ``velocity`` ``LOCAL_POSITION_NED``
    or ``ODOMETRY``."""
    from pymavlink.dialects.v20 import ardupilotmega as mavlink

    vehicle, gcs = mavlink.MAVLink(None, 1, 1), mavlink.MAVLink(None, 255, 190)
    truth = _Truth(log, psi0)
    t0 = _log_t0(log)
    records = []                    # (time, order, packet bytes)

    def ms(t):
        return int(round((t - t0 + boot) * 1e3))

    def add(t, order, mav, msg):
        records.append((t, order, msg.pack(mav)))

    t_imu = log.channels["p"][0]
    e_imu = matrix_euler(truth.attitude(t_imu))
    pqr = _vel(log, "pqr")
    t_end = max(float(c[0][-1]) for c in log.channels.values())
    for t in np.arange(t0, t_end, 1.0):
        add(t, 0, vehicle, vehicle.heartbeat_encode(
            mavlink.MAV_TYPE_SUBMARINE, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 19, 4))
        add(t, 0, gcs, gcs.heartbeat_encode(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID,
                                            0, 0, 4))
    for k, t in enumerate(t_imu):
        add(t, 1, vehicle, vehicle.attitude_encode(ms(t), *e_imu[k], *pqr[k]))
    t_dvl = log.channels["u"][0]
    uvw, pqr_dvl = _vel(log, "uvw"), _vel(log, "pqr", t_dvl)
    R_dvl, p_dvl = truth.attitude(t_dvl), truth.position(t_dvl)
    for k, t in enumerate(t_dvl):
        if velocity == "ODOMETRY":
            q = matrix_quaternion(R_dvl[k])[0]
            add(t, 2, vehicle, vehicle.odometry_encode(
                int(round((t - t0 + boot) * 1e6)), mavlink.MAV_FRAME_LOCAL_NED,
                mavlink.MAV_FRAME_BODY_FRD, *p_dvl[k], (q[3], q[0], q[1], q[2]), *uvw[k],
                *pqr_dvl[k], [float("nan")] + [0.0] * 20, [float("nan")] + [0.0] * 20))
        else:
            v_ned = R_dvl[k] @ uvw[k]
            add(t, 2, vehicle, vehicle.local_position_ned_encode(ms(t), *p_dvl[k], *v_ned))
    t_cmd = log.channels["X"][0]
    tau = np.c_[_vel(log, "XYZ"), _vel(log, "KMN")]
    pwm = np.clip(np.round(PWM_NEUTRAL + tau / PWM_SCALE), 1100, 1900).astype(int)
    for k, t in enumerate(t_cmd):
        for j, name in enumerate("XYZKMN"):
            add(t, 3, vehicle, vehicle.named_value_float_encode(ms(t), name.encode(), tau[k, j]))
        add(t, 4, vehicle, vehicle.servo_output_raw_encode(
            int(round((t - t0 + boot) * 1e6)) % 2 ** 32, 0, *pwm[k], PWM_NEUTRAL, PWM_NEUTRAL))
    records.sort(key=lambda r: (r[0], r[1]))
    path = Path(path)
    with open(path, "wb") as fh:
        for t, _, packet in records:
            fh.write(struct.pack(">Q", int(round(t * 1e6))) + packet)
    return path
