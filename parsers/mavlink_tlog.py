"""MAVLink telemetry logs (``.tlog``, as QGroundControl and MAVProxy save them for ArduSub).

Each record of a ``.tlog`` is an 8-byte big-endian timestamp [µs since the Unix epoch, the
ground station's receive time] followed by one MAVLink 1 or 2 packet.  The records are
framed here and each packet is decoded by ``pymavlink``'s ``ardupilotmega`` dialect (the
``logs`` extra), CRC checked.  The messages read:

* ``ATTITUDE`` — roll pitch yaw → phi theta psi, rollspeed pitchspeed yawspeed → p q r;
  MAVLink is already NED/FRD, nothing is converted;
* body velocities u v w, from the first of these the log holds (or the one named by the
  ``velocity`` role):

  - ``ODOMETRY`` (#331) — vx vy vz in its ``child_frame_id``: body (``MAV_FRAME_BODY_FRD``
    and the older body frames) as they are; ``MAV_FRAME_LOCAL_NED`` rotated as below; its
    quaternion and rates stand in for ``ATTITUDE`` when the log has none;
  - ``LOCAL_POSITION_NED`` — vx vy vz in NED, rotated into the body frame with the
    attitude of ``ATTITUDE`` interpolated (spherically) at their times: ν₁ = R(Θ)ᵀ v_NED;
    samples outside the attitude's time span are dropped;
  - ``VISION_SPEED_ESTIMATE`` — x y z in NED, rotated the same way;

* ``NAMED_VALUE_FLOAT`` named ``X Y Z K M N`` — τ [N, N m] (MAVLink has no wrench message;
  a companion computer or script sends the applied τ this way); ``tau:X=NAME`` roles
  rename them;
* commands, as logged: ``SERVO_OUTPUT_RAW`` servo1_raw..servo16_raw → ``cmd:servo1``..
  ``cmd:servo16`` [µs PWM] (``port`` p shifts them by 8 p; channels that stay 0 are not
  output and are dropped); ``RC_CHANNELS`` chan1_raw.. → ``cmd:rc1``.. [µs] (the first
  ``chancount``; 65535 means unused).

The roles of a ROS 2 bag (``odometry``, ``twist``, ``imu``, ``wrench``, ``command:K``) are
ignored in ``topics``, so that one ``--topic`` list serves both readers.

Only the vehicle's messages are read: the system that sends ``ATTITUDE`` (or, without it,
the velocities); a log with two such systems needs the ``system`` role (``system=1``).

**Time.**  ``clock="tlog"`` (the default) stamps each sample with its record's timestamp,
the receive time on the ground station's clock, the same clock for every message.
``clock="boot"`` uses the vehicle's own stamps instead (``time_boot_ms``, or ``time_usec``
for ``SERVO_OUTPUT_RAW`` and ``ODOMETRY``, ``usec`` for ``VISION_SPEED_ESTIMATE``), free of
the link's latency jitter; its 32-bit µs counters are unwrapped.

**Bad data.**  A packet whose CRC fails, or bytes that are not a record, are skipped: the
reader scans on to the next record (a MAVLink start byte after a plausible timestamp) and
reports the count of skipped packets and bytes as a warning; a last record cut short
(the file truncated) is reported the same way.  A file with nothing readable is an error.
Each sample's ``lines`` entry is the 1-based index of its record in the file, the index
every error names (``log.tlog: message N (TYPE): ...``).
"""
from __future__ import annotations

import struct
import warnings
from pathlib import Path

import numpy as np

from .errors import AuvModelError, AuvModelWarning, ParseError
from .registry import register_format
from .ros2_bag import INSTALL_HINT, STATE_ROLES, ChannelBuilder, euler_matrix, \
    matrix_euler, quaternion_matrix, role_map
from .textfile import read_bytes
from .trajectory_log import TrajectoryLog

ATTITUDE = ("phi", "theta", "psi")
VELOCITY_MESSAGES = ("ODOMETRY", "LOCAL_POSITION_NED", "VISION_SPEED_ESTIMATE")
TAU = ("X", "Y", "Z", "K", "M", "N")
USED = {"ATTITUDE", *VELOCITY_MESSAGES, "NAMED_VALUE_FLOAT", "SERVO_OUTPUT_RAW",
        "RC_CHANNELS"}
PLAUSIBLE = 3 * 86400.0          # [s] a resynchronised timestamp within 3 days of the last
V1, V2 = 0xFE, 0xFD
BODY_FRAMES = ("MAV_FRAME_BODY_FRD", "MAV_FRAME_BODY_NED", "MAV_FRAME_BODY_OFFSET_NED")
NED_FRAMES = ("MAV_FRAME_LOCAL_NED", "MAV_FRAME_LOCAL_OFFSET_NED")


def _dialect():
    try:
        from pymavlink.dialects.v20 import ardupilotmega
    except ImportError:
        raise AuvModelError("reading MAVLink telemetry logs needs the pymavlink package",
                            hint=INSTALL_HINT) from None
    return ardupilotmega


def _packet_size(raw: bytes, at: int) -> int | None:
    """Length of the MAVLink packet starting at ``at`` (None: not a start byte or cut)."""
    if at + 2 > len(raw):
        return None
    magic, n = raw[at], raw[at + 1]
    if magic == V1:
        return 8 + n
    if magic == V2:
        if at + 3 > len(raw):
            return None
        return 12 + n + (13 if raw[at + 2] & 0x01 else 0)
    return None


def _msgid(raw: bytes, at: int) -> int:
    if raw[at] == V1:
        return raw[at + 5]
    return raw[at + 7] | raw[at + 8] << 8 | raw[at + 9] << 16


class _Records:
    """The (index, timestamp [s], message) of each good record; skipped data counted."""

    def __init__(self, raw: bytes, mav, wanted_ids: set[int]):
        self.raw, self.mav, self.wanted = raw, mav, wanted_ids
        self.bad_packets = 0
        self.skipped_bytes = 0
        self.truncated_at: int | None = None
        self.records = 0

    def _plausible(self, at: int, last_t: float | None) -> bool:
        raw = self.raw
        if at + 9 > len(raw) or raw[at + 8] not in (V1, V2):
            return False
        t = struct.unpack_from(">Q", raw, at)[0] * 1e-6
        return last_t is None or abs(t - last_t) <= PLAUSIBLE

    def _resync(self, start: int, last_t: float | None) -> int:
        """The next offset ≥ start that looks like a record, or len(raw)."""
        raw = self.raw
        j = start
        while j < len(raw):
            k1, k2 = raw.find(bytes([V1]), j + 8), raw.find(bytes([V2]), j + 8)
            ks = [k for k in (k1, k2) if k >= 0]
            if not ks:
                return len(raw)
            j = min(ks) - 8
            if self._plausible(j, last_t) and self._decodes(j):
                return j
            j += 1
        return len(raw)

    def _decodes(self, at: int) -> bool:
        size = _packet_size(self.raw, at + 8)
        if size is None or at + 8 + size > len(self.raw):
            return False
        try:
            self.mav.decode(bytearray(self.raw[at + 8:at + 8 + size]))
        except Exception:       # pymavlink's MAVError and struct errors alike
            return False
        return True

    def __iter__(self):
        raw, pos, last_t = self.raw, 0, None
        while pos < len(raw):
            if len(raw) - pos < 8 + 8:          # shorter than the smallest record
                self.truncated_at = pos
                return
            size = _packet_size(raw, pos + 8)
            if size is None:
                nxt = self._resync(pos + 1, last_t)
                self.skipped_bytes += nxt - pos
                pos = nxt
                continue
            end = pos + 8 + size
            if end > len(raw):
                self.truncated_at = pos
                return
            t = struct.unpack_from(">Q", raw, pos)[0] * 1e-6
            self.records += 1
            index = self.records
            if _msgid(raw, pos + 8) not in self.wanted:
                pos, last_t = end, t
                continue
            try:
                msg = self.mav.decode(bytearray(raw[pos + 8:end]))
            except Exception:   # CRC or length error: a damaged packet
                self.bad_packets += 1
                pos = self._resync(pos + 1, last_t)
                continue
            pos, last_t = end, t
            yield index, t, msg


def _unwrap_us(values: np.ndarray) -> np.ndarray:
    """A 32-bit µs counter made monotonic across its wraps (every 71.6 min)."""
    d = np.diff(values)
    wraps = np.r_[0, np.cumsum(d < -2.0 ** 31)]
    return values + wraps * 2.0 ** 32


def _boot_time(msg) -> float:
    if hasattr(msg, "time_boot_ms"):
        return msg.time_boot_ms * 1e-3
    if hasattr(msg, "time_usec"):
        return msg.time_usec * 1e-6
    return msg.usec * 1e-6


def _name(msg) -> str:
    n = msg.name
    if isinstance(n, bytes):
        n = n.decode("ascii", "replace")
    return n.rstrip("\x00").strip()


def read_mavlink_tlog(path: str | Path, topics=None, clock: str | None = None
                      ) -> TrajectoryLog:
    """Read a ``.tlog`` (module docstring) into a trajectory log, NED/FRD, SI units.

    ``topics``: role → name, a mapping or ``ROLE=NAME`` strings: ``velocity`` (one of
    ODOMETRY, LOCAL_POSITION_NED, VISION_SPEED_ESTIMATE), ``system`` (the vehicle's
    MAVLink system id), ``tau:X`` .. ``tau:N`` (the NAMED_VALUE_FLOAT name of that
    component).  ``clock``: ``tlog`` (default) or ``boot``.

    Raises
    ------
    ParseError : not a telemetry log, nothing readable, a bad option, two vehicles
        without a ``system`` choice, no vehicle messages.
    AuvModelError : the ``pymavlink`` package is not installed.
    """
    path = str(path)
    dialect = _dialect()
    roles = role_map(topics, path)
    clock = clock or "tlog"
    if clock not in ("tlog", "boot"):
        raise ParseError(f"option clock: {clock!r} is neither 'tlog' nor 'boot'", path)
    # a bag's roles are ignored: one --topic list serves a bag and a .tlog read together
    roles = {k: v for k, v in roles.items()
             if k not in STATE_ROLES and not k.startswith("command:")}
    unknown = sorted(set(roles) - {"velocity", "system", *(f"tau:{c}" for c in TAU)})
    if unknown:
        raise ParseError(f"option topics: unknown role {unknown[0]!r}", path,
                         hint="roles are velocity, system, tau:X .. tau:N")
    velocity = roles.get("velocity")
    if velocity is not None and velocity.upper() not in VELOCITY_MESSAGES:
        raise ParseError(f"option topics: velocity={velocity} is not one of "
                         f"{', '.join(VELOCITY_MESSAGES)}", path)
    tau_names = {roles.get(f"tau:{c}", c): c for c in TAU}
    raw = read_bytes(path)
    if not raw:
        raise ParseError("the file is empty", path, hint="save the telemetry log again")
    mav = dialect.MAVLink(None)
    ids = {getattr(dialect, f"MAVLINK_MSG_ID_{m}") for m in USED}
    records = _Records(raw, mav, ids)
    by_type: dict[str, list] = {}
    for index, t, msg in records:
        by_type.setdefault(msg.get_type(), []).append((index, t, msg))
    _report_bad(path, records)
    if records.records == 0:
        raise ParseError("no MAVLink record in the file (not a .tlog?)", path,
                         hint="save the telemetry log from QGroundControl or MAVProxy")
    system = _vehicle(path, by_type, roles.get("system"))
    for k in list(by_type):
        by_type[k] = [r for r in by_type[k] if r[2].get_srcSystem() == system]
    stamp = _clock(path, clock, by_type)
    out = ChannelBuilder()
    att = by_type.get("ATTITUDE", [])
    for (index, _, m), t in zip(att, stamp.get("ATTITUDE", [])):
        out.add_vector(ATTITUDE, t, (m.roll, m.pitch, m.yaw), index)
        out.add_vector("pqr", t, (m.rollspeed, m.pitchspeed, m.yawspeed), index)
    _velocities(path, dialect, by_type, stamp, velocity, out)
    for (index, _, m), t in zip(by_type.get("NAMED_VALUE_FLOAT", []),
                                stamp.get("NAMED_VALUE_FLOAT", [])):
        c = tau_names.get(_name(m))
        if c is not None:
            out.add(c, t, float(m.value), index, "N" if c in "XYZ" else "N m")
    _commands(by_type, stamp, out)
    if not out.samples:
        raise ParseError(f"no ATTITUDE, velocity, NAMED_VALUE_FLOAT or command message "
                         f"from system {system}", path,
                         hint="the log holds " + ", ".join(sorted(by_type)))
    log = out.log(path, "mavlink-tlog")
    return _drop_idle_commands(log)


def _report_bad(path: str, records: _Records) -> None:
    parts = []
    if records.bad_packets:
        parts.append(f"{records.bad_packets} damaged packet(s) skipped")
    if records.skipped_bytes:
        parts.append(f"{records.skipped_bytes} byte(s) that are not records skipped")
    if records.truncated_at is not None:
        parts.append(f"the last record, at byte {records.truncated_at}, is cut short "
                     "(file truncated)")
    if parts:
        warnings.warn(f"{path}: after message {records.records}: " + "; ".join(parts)
                      + "; the rest was read", AuvModelWarning, stacklevel=3)


def _vehicle(path: str, by_type: dict, chosen: str | None) -> int:
    if chosen is not None:
        try:
            return int(chosen)
        except ValueError:
            raise ParseError(f"option topics: system={chosen} is not a number", path) \
                from None
    for kind in ("ATTITUDE", *VELOCITY_MESSAGES):
        systems = sorted({r[2].get_srcSystem() for r in by_type.get(kind, [])})
        if len(systems) > 1:
            raise ParseError(f"{len(systems)} systems send {kind}: "
                             f"{', '.join(map(str, systems))}", path,
                             hint="name the vehicle with --topic system=ID")
        if systems:
            return systems[0]
    counts = {}
    for rows in by_type.values():
        for r in rows:
            counts[r[2].get_srcSystem()] = counts.get(r[2].get_srcSystem(), 0) + 1
    if not counts:
        raise ParseError("no ATTITUDE, velocity, NAMED_VALUE_FLOAT or command message in "
                         "the log", path, hint="log the vehicle's telemetry stream")
    return max(counts, key=counts.get)


def _clock(path: str, clock: str, by_type: dict) -> dict[str, np.ndarray]:
    out = {}
    for kind, rows in by_type.items():
        if clock == "tlog":
            out[kind] = np.array([t for _, t, _ in rows])
            continue
        if kind in ("SERVO_OUTPUT_RAW",):
            t = _unwrap_us(np.array([m.time_usec for _, _, m in rows], float)) * 1e-6
        else:
            t = np.array([_boot_time(m) for _, _, m in rows])
        out[kind] = t
    return out


def _attitude_at(path: str, by_type: dict, stamp: dict, t: np.ndarray
                 ) -> tuple[np.ndarray | None, np.ndarray]:
    """R(Θ) (n×3×3) at times ``t``, slerped between ATTITUDE samples, and the mask of the
    times inside their span."""
    att = by_type.get("ATTITUDE", [])
    if len(att) < 2:
        return None, np.zeros(t.size, bool)
    from scipy.spatial.transform import Rotation, Slerp

    ta = stamp["ATTITUDE"]
    order = np.argsort(ta, kind="stable")
    ta = ta[order]
    keep = np.r_[True, np.diff(ta) > 0]             # Slerp needs increasing times
    e = np.array([(m.roll, m.pitch, m.yaw) for _, _, m in att])[order][keep]
    ta = ta[keep]
    rot = Rotation.from_matrix(euler_matrix(e))
    inside = (t >= ta[0]) & (t <= ta[-1])
    if not inside.any():
        return None, inside
    return Slerp(ta, rot)(t[inside]).as_matrix(), inside


def _velocities(path, dialect, by_type, stamp, choice, out: ChannelBuilder) -> None:
    kinds = [choice.upper()] if choice else [k for k in VELOCITY_MESSAGES if by_type.get(k)]
    if not kinds or not by_type.get(kinds[0]):
        if choice:
            raise ParseError(f"option topics: velocity={choice}: the log has no "
                             f"{choice.upper()} message from the vehicle", path,
                             hint="it holds " + ", ".join(sorted(by_type)))
        return
    kind = kinds[0]
    rows, t = by_type[kind], stamp[kind]
    if kind == "ODOMETRY":
        body = {getattr(dialect, f) for f in BODY_FRAMES if hasattr(dialect, f)}
        ned = {getattr(dialect, f) for f in NED_FRAMES if hasattr(dialect, f)}
        vb, tb, ib, vn, tn, i_n = [], [], [], [], [], []
        for (index, _, m), tk in zip(rows, t):
            v = (m.vx, m.vy, m.vz)
            if m.child_frame_id in body:
                vb.append(v), tb.append(tk), ib.append(index)
            elif m.child_frame_id in ned:
                vn.append(v), tn.append(tk), i_n.append(index)
            else:
                raise ParseError(f"message {index} (ODOMETRY): velocities in frame "
                                 f"{m.child_frame_id}, neither a body nor a local NED "
                                 "frame", path, hint="send them in MAV_FRAME_BODY_FRD")
        for v, tk, index in zip(vb, tb, ib):
            out.add_vector("uvw", tk, v, index)
        if vn:
            _rotated(path, by_type, stamp, np.array(tn), np.array(vn), i_n, kind, out)
        if not by_type.get("ATTITUDE"):
            for (index, _, m), tk in zip(rows, t):
                e = matrix_euler(quaternion_matrix([(m.q[1], m.q[2], m.q[3], m.q[0])]))[0]
                out.add_vector(ATTITUDE, tk, e, index)
                out.add_vector("pqr", tk, (m.rollspeed, m.pitchspeed, m.yawspeed), index)
        return
    if kind == "LOCAL_POSITION_NED":
        v = np.array([(m.vx, m.vy, m.vz) for _, _, m in rows])
    else:
        v = np.array([(m.x, m.y, m.z) for _, _, m in rows])
    _rotated(path, by_type, stamp, np.asarray(t), v, [r[0] for r in rows], kind, out)


def _rotated(path, by_type, stamp, t, v_ned, indices, kind, out: ChannelBuilder) -> None:
    R, inside = _attitude_at(path, by_type, stamp, t)
    if R is None:
        raise ParseError(f"message {indices[0]} ({kind}): NED velocities need the attitude "
                         "to be turned into the body frame, and the log has no ATTITUDE "
                         "over their times", path,
                         hint="stream ATTITUDE, or send ODOMETRY in MAV_FRAME_BODY_FRD")
    vb = np.einsum("nji,nj->ni", R, v_ned[inside])          # Rᵀ v
    for tk, vk, index in zip(t[inside], vb, np.asarray(indices)[inside]):
        out.add_vector("uvw", float(tk), vk, int(index))


def _commands(by_type, stamp, out: ChannelBuilder) -> None:
    for (index, _, m), t in zip(by_type.get("SERVO_OUTPUT_RAW", []),
                                stamp.get("SERVO_OUTPUT_RAW", [])):
        base = 8 * int(getattr(m, "port", 0))
        for k in range(1, 17 if base == 0 else 9):
            value = getattr(m, f"servo{k}_raw", None)
            if value is not None:
                out.add(f"cmd:servo{base + k}", t, float(value), index, "us")
    for (index, _, m), t in zip(by_type.get("RC_CHANNELS", []), stamp.get("RC_CHANNELS", [])):
        for k in range(1, min(int(m.chancount), 18) + 1):
            value = getattr(m, f"chan{k}_raw")
            if value != 65535:
                out.add(f"cmd:rc{k}", t, float(value), index, "us")


def _drop_idle_commands(log: TrajectoryLog) -> TrajectoryLog:
    """Servo channels that stay 0 are outputs not configured: dropped."""
    keep = {k: c for k, c in log.channels.items()
            if not (k.startswith("cmd:servo") and not np.any(c.values))}
    if len(keep) == len(log.channels):
        return log
    return TrajectoryLog(log.path, keep, {k: u for k, u in log.units.items() if k in keep},
                         log.header_line, log.format)


register_format("mavlink-tlog", (".tlog",), read_mavlink_tlog, None,
                description="MAVLink telemetry log (pymavlink, ardupilotmega): ATTITUDE, "
                            "ODOMETRY / LOCAL_POSITION_NED / VISION_SPEED_ESTIMATE, "
                            "NAMED_VALUE_FLOAT tau, SERVO_OUTPUT_RAW and RC_CHANNELS commands",
                family="trajectory-log")
