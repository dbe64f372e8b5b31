"""ROS 2 bags (``.db3``, ``.mcap`` or a bag folder) as free-running logs, read with ``rosbags``.

No ROS install is needed: the ``rosbags`` package (the ``logs`` extra) reads both storage
formats, a bag folder with its ``metadata.yaml`` or the storage file alone.  The messages
read, by role:

=============  ============================  ==========================================
role           message type                  channels
=============  ============================  ==========================================
``odometry``   ``nav_msgs/msg/Odometry``     u v w (and p q r without an IMU) from the
                                             twist, phi theta psi from the pose
``twist``      ``geometry_msgs/msg/          u v w (and p q r without an IMU)
               TwistStamped``
``imu``        ``sensor_msgs/msg/Imu``       p q r from the angular velocity, phi theta
                                             psi from the orientation (when given:
                                             ``orientation_covariance[0] != -1``)
``wrench``     ``geometry_msgs/msg/          X Y Z K M N (τ)
               WrenchStamped``
``command:K``  ``std_msgs/msg/Float64`` /    ``cmd:K`` (``Float64MultiArray``: the keys
               ``Float32`` / ``Float64Multi  ``K1,K2,...`` name the elements in order; one
               Array`` / ``Float32Multi      key K names them ``cmd:K1``, ``cmd:K2``...)
               Array``
=============  ============================  ==========================================

The roles of a telemetry log (``velocity``, ``system``, ``tau:C``) are ignored, so that one
``--topic`` list serves a bag and a ``.tlog`` read together; any other unknown role is an
error.  A role without a topic in the ``topics`` option is found by its message type when exactly
one topic of the bag has that type (two ``Imu`` topics: an error listing both).  Command
topics are found only when named, or when a ``Float64`` topic's name ends in
``cmd_thrust`` (the gz-sim thruster plugin's ``/model/M/joint/J/cmd_thrust``: key ``J``).
Velocities u v w come from ``twist`` when that role is named, else from ``odometry``, else
from ``twist``; p q r and the attitude from ``imu`` when present, else from the same
message as u v w.

**Frames.**  ROS uses REP 103: body axes forward–left–up (FLU), world east–north–up (ENU).
The tool uses Fossen's body forward–right–down (FRD) and world north–east–down (NED), so the
boundary converts: body vectors (velocities, rates, forces, moments) keep x and flip y and
z — ``v``, ``w``, ``q``, ``r``, ``Y``, ``Z``, ``M``, ``N`` change sign; the orientation
R_ENU←FLU becomes R_NED←FRD = T · R_ENU←FLU · diag(1, −1, −1) with T swapping x, y and
flipping z, and is then written as ZYX Euler angles phi theta psi (ENU yaw 0, facing east,
is psi = 90°).  The twist of an ``Odometry`` is taken in its ``child_frame_id`` (the body,
REP 105); that of a ``TwistStamped`` and a ``WrenchStamped`` in their header frame, which
must be the body.  Angles are unwrapped (continuous), so that interpolation between two
samples never crosses ±180°.

**Time.**  Each sample is stamped with its message's header stamp; a message whose stamp
is zero (not filled in) and a message without a header (``Float64``) take the bag's
receive time.  Times are seconds since the Unix epoch, samples sorted by time per channel.

Command values are kept as logged: the unit is ``N`` for a topic whose name ends in
``cmd_thrust``, else ``1`` (as the topic carries it); a topic named ``TOPIC [UNIT]`` in the
``topics`` option states its unit.  Each sample's ``lines`` entry is the 1-based index of
its message in the bag (time order), the index every error names.
"""
from __future__ import annotations

import math
from pathlib import Path
from collections.abc import Iterable, Mapping

import numpy as np

from .errors import AuvModelError, ParseError
from .registry import register_format
from .trajectory_log import Channel, TrajectoryLog

INSTALL_HINT = "install the logs extra: pip install 'auvmodel[logs]'"
STATE_ROLES = {"odometry": "nav_msgs/msg/Odometry",
               "twist": "geometry_msgs/msg/TwistStamped",
               "imu": "sensor_msgs/msg/Imu",
               "wrench": "geometry_msgs/msg/WrenchStamped"}
COMMAND_TYPES = ("std_msgs/msg/Float64", "std_msgs/msg/Float32",
                 "std_msgs/msg/Float64MultiArray", "std_msgs/msg/Float32MultiArray")
SI_UNITS = {**dict.fromkeys("uvw", "m/s"), **dict.fromkeys("pqr", "rad/s"),
            **dict.fromkeys("XYZ", "N"), **dict.fromkeys("KMN", "N m"),
            **dict.fromkeys(("phi", "theta", "psi"), "rad")}
ATTITUDE = ("phi", "theta", "psi")
TLOG_ROLES = ("velocity", "system")          # with tau:C, the roles of mavlink_tlog

# R_NED←ENU (x ↔ y, z flipped) and R_FLU←FRD (y and z flipped)
NED_FROM_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
FLU_FROM_FRD = np.diag([1.0, -1.0, -1.0])


# ---------------------------------------------------------------- frames (pure numpy)

def flu_to_frd(xyz) -> np.ndarray:
    """A body vector (or n×3 vectors) from FLU to FRD axes: y and z flip sign (its own
    inverse)."""
    return np.asarray(xyz, float) * np.array([1.0, -1.0, -1.0])


def quaternion_matrix(q) -> np.ndarray:
    """Rotation matrices (n×3×3) of quaternions given as (x, y, z, w) rows, normalised."""
    q = np.atleast_2d(np.asarray(q, float))
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)],
        axis=1)


def matrix_euler(R) -> np.ndarray:
    """ZYX Euler angles (phi, theta, psi) [rad] of rotation matrices (n×3×3), R = Rz Ry Rx."""
    R = np.asarray(R, float).reshape(-1, 3, 3)
    phi = np.arctan2(R[:, 2, 1], R[:, 2, 2])
    theta = -np.arcsin(np.clip(R[:, 2, 0], -1.0, 1.0))
    psi = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    return np.stack([phi, theta, psi], axis=1)


def euler_matrix(euler) -> np.ndarray:
    """R = Rz(psi) Ry(theta) Rx(phi) (n×3×3) of ZYX Euler angles given as n×3 rows."""
    e = np.atleast_2d(np.asarray(euler, float))
    cf, sf = np.cos(e[:, 0]), np.sin(e[:, 0])
    ct, st = np.cos(e[:, 1]), np.sin(e[:, 1])
    cp, sp = np.cos(e[:, 2]), np.sin(e[:, 2])
    return np.stack([
        np.stack([cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf], -1),
        np.stack([sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf], -1),
        np.stack([-st, ct * sf, ct * cf], -1)], axis=1)


def enu_flu_to_ned_frd_euler(q) -> np.ndarray:
    """(phi, theta, psi) in NED/FRD of orientations given as ENU←FLU quaternions (x, y, z, w)."""
    return matrix_euler(NED_FROM_ENU @ quaternion_matrix(q) @ FLU_FROM_FRD)


def ned_frd_euler_to_enu_flu_quaternion(euler) -> np.ndarray:
    """ENU←FLU quaternions (x, y, z, w), w ≥ 0, of NED/FRD ZYX Euler angles (the inverse)."""
    R = NED_FROM_ENU.T @ euler_matrix(euler) @ FLU_FROM_FRD.T
    return matrix_quaternion(R)


def matrix_quaternion(R) -> np.ndarray:
    """Quaternions (x, y, z, w) with w ≥ 0 of rotation matrices (n×3×3)."""
    R = np.asarray(R, float).reshape(-1, 3, 3)
    out = np.empty((R.shape[0], 4))
    for k, m in enumerate(R):
        tr = m[0, 0] + m[1, 1] + m[2, 2]
        if tr > 0:
            s = 2.0 * math.sqrt(tr + 1.0)
            q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s,
                 0.25 * s]
        else:
            i = int(np.argmax(np.diag(m)))
            j, l = (i + 1) % 3, (i + 2) % 3
            s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[l, l])
            q = [0.0] * 4
            q[i] = 0.25 * s
            q[j] = (m[j, i] + m[i, j]) / s
            q[l] = (m[l, i] + m[i, l]) / s
            q[3] = (m[l, j] - m[j, l]) / s
        out[k] = q if q[3] >= 0 else [-v for v in q]
    return out


# ---------------------------------------------------------------- options and channels

def role_map(topics, path: str, option: str = "topics") -> dict[str, str]:
    """The ``topics`` option as role → name: a mapping, or ``ROLE=NAME`` strings (the
    command line's repeatable ``--topic``)."""
    if topics is None:
        return {}
    if isinstance(topics, Mapping):
        return {str(k).strip(): str(v).strip() for k, v in topics.items()}
    if isinstance(topics, str):
        topics = [topics]
    out = {}
    for item in topics:
        role, sep, name = str(item).partition("=")
        if not sep or not role.strip() or not name.strip():
            raise ParseError(f"option {option}: {item!r} is not ROLE=NAME", path,
                             hint="e.g. odometry=/bluerov/odom or command:thr1=/thr1/cmd")
        out[role.strip()] = name.strip()
    return out


def split_unit(name: str) -> tuple[str, str | None]:
    """``"TOPIC [UNIT]"`` → (TOPIC, UNIT); a name without brackets has no unit."""
    s = name.strip()
    if s.endswith("]") and "[" in s:
        topic, _, unit = s[:-1].rpartition("[")
        return topic.strip(), unit.strip()
    return s, None


class ChannelBuilder:
    """Samples collected per channel, in any order; :meth:`log` sorts them by time."""

    def __init__(self):
        self.samples: dict[str, list[tuple[float, float, int]]] = {}
        self.units: dict[str, str] = {}

    def add(self, name: str, t: float, value: float, index: int, unit: str) -> None:
        self.samples.setdefault(name, []).append((t, value, index))
        self.units.setdefault(name, unit)

    def add_vector(self, names: Iterable[str], t: float, values, index: int) -> None:
        for n, v in zip(names, values):
            self.add(n, t, float(v), index, SI_UNITS[n])

    def log(self, path: str, fmt: str, unwrap: tuple[str, ...] = ("phi", "theta", "psi")
            ) -> TrajectoryLog:
        channels = {}
        for name, rows in self.samples.items():
            a = np.array([(t, v) for t, v, _ in rows], float)
            idx = np.array([i for _, _, i in rows], np.int64)
            order = np.argsort(a[:, 0], kind="stable")
            values = a[order, 1]
            if name in unwrap:
                values = np.unwrap(values)
            channels[name] = Channel(name, a[order, 0], values, idx[order])
        return TrajectoryLog(path, channels, dict(self.units), None, fmt)


# ---------------------------------------------------------------- the reader

def _rosbags():
    try:
        from rosbags.rosbag2 import Reader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise AuvModelError("reading ROS 2 bags needs the rosbags package",
                            hint=INSTALL_HINT) from None
    return Reader, get_typestore(Stores.ROS2_HUMBLE)


def _topic_list(present: Mapping[str, str]) -> str:
    return ", ".join(f"{t} ({m})" for t, m in sorted(present.items())) or "none"


def _resolve(path: str, present: dict[str, str], roles: dict[str, str]
             ) -> tuple[dict[str, str], dict[str, tuple[str, str, list[str]]]]:
    """(state role → topic, command topic → (msgtype, unit, keys)) from the option and the
    message types of the bag."""
    state, commands = {}, {}
    for role, name in roles.items():
        base = role.partition(":")[0]
        if role in TLOG_ROLES or base == "tau":
            continue        # a telemetry log's role: one --topic list serves both readers
        if role in STATE_ROLES:
            topic = name
            expect = (STATE_ROLES[role],)
        elif base == "command" and role.partition(":")[2]:
            topic, unit = split_unit(name)
            expect = COMMAND_TYPES
        else:
            raise ParseError(f"option topics: unknown role {role!r}", path,
                             hint="roles are " + ", ".join(STATE_ROLES) + ", command:KEY")
        if topic not in present:
            raise ParseError(f"option topics: {role}: the bag has no topic {topic!r}", path,
                             hint=f"its topics are {_topic_list(present)}")
        if present[topic] not in expect:
            raise ParseError(f"option topics: {role}: {topic} holds {present[topic]}, not "
                             f"{' or '.join(expect)}", path)
        if role in STATE_ROLES:
            state[role] = topic
        else:
            keys = [k.strip() for k in role.partition(":")[2].split(",") if k.strip()]
            commands[topic] = (present[topic], unit or _default_unit(topic), keys)
    for role, msgtype in STATE_ROLES.items():
        if role in state:
            continue
        found = sorted(t for t, m in present.items() if m == msgtype)
        if len(found) > 1:
            raise ParseError(f"{len(found)} topics of type {msgtype}: {', '.join(found)}",
                             path, hint=f"name one with --topic {role}=TOPIC")
        if found:
            state[role] = found[0]
    named = {t for t in commands}
    for topic, msgtype in sorted(present.items()):
        if topic in named or msgtype != "std_msgs/msg/Float64" \
                or not topic.endswith("cmd_thrust"):
            continue
        parts = [p for p in topic.split("/") if p]
        key = parts[-2] if len(parts) >= 2 else topic.strip("/")
        commands[topic] = (msgtype, "N", [key])
    return state, commands


def _default_unit(topic: str) -> str:
    return "N" if topic.endswith("cmd_thrust") else "1"


def _stamp(msg, receive_ns: int) -> float:
    header = getattr(msg, "header", None)
    if header is not None and (header.stamp.sec or header.stamp.nanosec):
        return header.stamp.sec + header.stamp.nanosec * 1e-9
    return receive_ns * 1e-9


def _xyz(v) -> tuple[float, float, float]:
    return (v.x, v.y, v.z)


def _orientation_euler(o) -> np.ndarray | None:
    q = (o.x, o.y, o.z, o.w)
    if not any(q):                     # an orientation not filled in
        return None
    return enu_flu_to_ned_frd_euler(q)[0]


def read_ros2_bag(path: str | Path, topics=None) -> TrajectoryLog:
    """Read a ROS 2 bag (module docstring) into a trajectory log in FRD/NED, SI units.

    ``topics``: role → topic (a mapping or ``ROLE=TOPIC`` strings); roles ``odometry``,
    ``twist``, ``imu``, ``wrench``, ``command:KEY``.

    Raises
    ------
    ParseError : not a readable bag, an empty bag, an unknown role or topic, a topic of
        the wrong type, two topics of one type without a choice, a message that cannot be
        decoded (``bag: message N on TOPIC: ...``), nothing to read.
    AuvModelError : the ``rosbags`` package is not installed.
    """
    path = str(path)
    Reader, store = _rosbags()
    roles = role_map(topics, path)
    if not Path(path).exists():
        raise ParseError("file not found", path, hint="check the path")
    try:
        reader = Reader(Path(path))
        reader.open()
    except AuvModelError:
        raise
    except Exception as exc:       # rosbags, sqlite3 and mcap each raise their own errors
        raise ParseError(f"not a readable ROS 2 bag ({exc})", path,
                         hint="give the bag folder (with metadata.yaml), its .db3 or .mcap "
                              "file") from None
    try:
        present = {c.topic: c.msgtype for c in reader.connections}
        if not present or reader.message_count == 0:
            raise ParseError("the bag holds no messages", path,
                             hint="record the navigation and command topics")
        state, commands = _resolve(path, present, roles)
        out = ChannelBuilder()
        _collect(path, reader, store, state, commands, set(roles), out)
    finally:
        reader.close()
    if not out.samples:
        raise ParseError("no odometry, twist, IMU, wrench or command topic in the bag", path,
                         hint=f"its topics are {_topic_list(present)}; name them with "
                              "--topic ROLE=TOPIC")
    return out.log(path, "ros2-bag")


def _collect(path, reader, store, state, commands, named, out: ChannelBuilder) -> None:
    linear_role = ("twist" if "twist" in named or "odometry" not in state and "twist" in state
                   else "odometry" if "odometry" in state else None)
    angular_role = "imu" if "imu" in state else linear_role
    by_topic = {t: r for r, t in state.items()}
    attitude = {"imu": ChannelBuilder(), "odometry": ChannelBuilder()}
    index = 0
    try:
        for conn, receive_ns, raw in reader.messages():
            index += 1
            role = by_topic.get(conn.topic)
            if role is None and conn.topic not in commands:
                continue
            where = f"message {index} on {conn.topic}"
            try:
                msg = store.deserialize_cdr(raw, conn.msgtype)
            except Exception as exc:   # a truncated or foreign-type message
                raise ParseError(f"{where}: cannot decode {conn.msgtype} ({exc})", path,
                                 hint="the bag may be cut short or its types differ from "
                                      "the standard ones") from None
            t = _stamp(msg, receive_ns)
            if not math.isfinite(t):
                raise ParseError(f"{where}: the time stamp is not a number", path)
            if conn.topic in commands:
                _command(path, where, msg, t, index, commands[conn.topic], out)
            elif role in ("odometry", "twist"):
                tw = msg.twist.twist if role == "odometry" else msg.twist
                if role == linear_role:
                    out.add_vector("uvw", t, flu_to_frd(_xyz(tw.linear)), index)
                if role == angular_role:
                    out.add_vector("pqr", t, flu_to_frd(_xyz(tw.angular)), index)
                if role == "odometry":
                    e = _orientation_euler(msg.pose.pose.orientation)
                    if e is not None:
                        attitude["odometry"].add_vector(ATTITUDE, t, e, index)
            elif role == "imu":
                if msg.angular_velocity_covariance[0] != -1:
                    out.add_vector("pqr", t, flu_to_frd(_xyz(msg.angular_velocity)), index)
                e = (_orientation_euler(msg.orientation)
                     if msg.orientation_covariance[0] != -1 else None)
                if e is not None:
                    attitude["imu"].add_vector(ATTITUDE, t, e, index)
            elif role == "wrench":
                out.add_vector("XYZ", t, flu_to_frd(_xyz(msg.wrench.force)), index)
                out.add_vector("KMN", t, flu_to_frd(_xyz(msg.wrench.torque)), index)
    except AuvModelError:
        raise
    except Exception as exc:           # storage-level damage met while streaming
        raise ParseError(f"message {index + 1}: the bag cannot be read on ({exc})", path,
                         hint="the bag may be cut short; re-record or repair it "
                              "(ros2 bag reindex)") from None
    # the IMU's attitude when it gives one, else the odometry's
    best = attitude["imu"] if attitude["imu"].samples else attitude["odometry"]
    out.samples.update(best.samples)
    out.units.update(best.units)


def _command(path, where, msg, t, index, spec, out: ChannelBuilder) -> None:
    msgtype, unit, keys = spec
    if msgtype.endswith("MultiArray"):
        data = list(msg.data)
        if len(keys) == 1 and len(data) > 1:
            names = [f"{keys[0]}{i + 1}" for i in range(len(data))]
        else:
            names = keys
        if len(names) != len(data):
            raise ParseError(f"{where}: {len(data)} values, the option names {len(keys)} "
                             f"({','.join(keys)})", path,
                             hint="name one key per element, in order")
        for k, v in zip(names, data):
            out.add(f"cmd:{k}", t, float(v), index, unit)
    else:
        out.add(f"cmd:{keys[0]}", t, float(msg.data), index, unit)


register_format("ros2-bag", (".db3", ".mcap"), read_ros2_bag, None,
                description="ROS 2 bag (rosbags; .db3/.mcap or the bag folder): Odometry, "
                            "TwistStamped, Imu, WrenchStamped, command topics; FLU/ENU "
                            "converted to FRD/NED",
                family="trajectory-log")
