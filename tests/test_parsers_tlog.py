"""MAVLink telemetry logs (.tlog) read into trajectory logs: NED/FRD kept, NED velocities
rotated into the body frame, τ and commands, the clock rule, the vehicle's system, and
truncated or damaged files reported, never a traceback."""
from __future__ import annotations

import math
import struct
import sys
import warnings

import pytest

pytest.importorskip("pymavlink")

from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

from auvmodel.parsers import registry  # noqa: E402
from auvmodel.parsers.errors import AuvModelError, AuvModelWarning, ParseError  # noqa: E402
from auvmodel.parsers.mavlink_tlog import read_mavlink_tlog  # noqa: E402

T0 = 1_700_000_000.0       # [s] Unix time of the first record


class Tlog:
    """A hand-made .tlog: records of (time [s], packet) from systems 1 and 255."""

    def __init__(self):
        self.mav = {1: mavlink.MAVLink(None, 1, 1), 2: mavlink.MAVLink(None, 2, 1),
                    255: mavlink.MAVLink(None, 255, 190)}
        self.records = []

    def add(self, t, encode, *args, system=1):
        m = self.mav[system]
        packet = getattr(m, f"{encode}_encode")(*args).pack(m)
        self.records.append(struct.pack(">Q", int(round((T0 + t) * 1e6))) + packet)
        return self

    def attitude(self, t, roll=0.0, pitch=0.0, yaw=0.0, p=0.0, q=0.0, r=0.0, system=1):
        return self.add(t, "attitude", int(t * 1e3) + 5000, roll, pitch, yaw, p, q, r,
                        system=system)

    def write(self, path):
        path.write_bytes(b"".join(self.records))
        return path


def test_attitude_and_rates_are_kept_as_ned_frd(tmp_path):
    log = read_mavlink_tlog(Tlog().attitude(0.0, 0.1, -0.2, 1.0, 0.01, 0.02, 0.3)
                            .attitude(0.02, 0.1, -0.2, 1.0, 0.01, 0.02, 0.3)
                            .write(tmp_path / "a.tlog"))
    assert log.channels["r"].values == pytest.approx([0.3, 0.3])   # to starboard: +r
    assert log.channels["phi"].values[0] == pytest.approx(0.1)
    assert log.channels["theta"].values[0] == pytest.approx(-0.2)
    assert log.channels["psi"].values[0] == pytest.approx(1.0)
    assert log.channels["p"].times == pytest.approx([T0, T0 + 0.02])  # the tlog clock
    assert list(log.channels["p"].lines) == [1, 2]


def test_north_velocity_facing_east_is_to_port_in_the_body_frame(tmp_path):
    east = math.pi / 2
    tl = Tlog()
    for k in range(6):
        tl.attitude(0.02 * k, yaw=east)
    tl.add(0.05, "local_position_ned", 5050, 0, 0, 0, 1.0, 0.0, 0.0)    # 1 m/s north
    tl.add(0.07, "local_position_ned", 5070, 0, 0, 0, 0.0, 1.0, 0.2)    # east, sinking
    log = read_mavlink_tlog(tl.write(tmp_path / "v.tlog"))
    assert log.channels["u"].values == pytest.approx([0.0, 1.0], abs=1e-6)
    assert log.channels["v"].values == pytest.approx([-1.0, 0.0], abs=1e-6)
    assert log.channels["w"].values == pytest.approx([0.0, 0.2], abs=1e-6)
    assert list(log.channels["u"].lines) == [7, 8]


def test_body_frame_odometry_is_taken_as_it_is(tmp_path):
    tl = Tlog().attitude(0.0, yaw=2.0).attitude(0.02, yaw=2.0)
    tl.add(0.01, "odometry", 10_000, mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_BODY_FRD,
           0, 0, 0, (1, 0, 0, 0), 0.4, -0.1, 0.05, 0, 0, 0, [math.nan] + [0] * 20,
           [math.nan] + [0] * 20)
    log = read_mavlink_tlog(tl.write(tmp_path / "o.tlog"))
    assert [log.channels[k].values[0] for k in "uvw"] == pytest.approx([0.4, -0.1, 0.05])


def test_vision_speed_estimate_is_rotated_when_chosen(tmp_path):
    tl = Tlog().attitude(0.0, yaw=math.pi).attitude(0.1, yaw=math.pi)       # facing south
    tl.add(0.05, "vision_speed_estimate", 5_050_000, 0.5, 0.0, 0.0)           # north
    tl.add(0.05, "local_position_ned", 5050, 0, 0, 0, 9.0, 9.0, 9.0)
    log = read_mavlink_tlog(tl.write(tmp_path / "vse.tlog"),
                            topics={"velocity": "VISION_SPEED_ESTIMATE"})
    assert [log.channels[k].values[0] for k in "uvw"] == pytest.approx([-0.5, 0, 0],
                                                                      abs=1e-6)


def test_odometry_in_a_foreign_frame_names_the_message(tmp_path):
    tl = Tlog().attitude(0.0)
    tl.add(0.01, "odometry", 10_000, mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_GLOBAL,
           0, 0, 0, (1, 0, 0, 0), 0.4, 0, 0, 0, 0, 0, [0] * 21, [0] * 21)
    p = tl.write(tmp_path / "o.tlog")
    with pytest.raises(ParseError) as e:
        read_mavlink_tlog(p)
    assert str(e.value).startswith(f"{p}: message 2 (ODOMETRY): velocities in frame")


def test_ned_velocity_without_attitude_is_an_error(tmp_path):
    p = Tlog().add(0.0, "local_position_ned", 0, 0, 0, 0, 1, 0, 0).write(tmp_path / "n.tlog")
    with pytest.raises(ParseError, match=r"message 1 \(LOCAL_POSITION_NED\): NED velocities "
                                         "need the attitude"):
        read_mavlink_tlog(p)


def test_tau_from_named_values_and_commands_as_logged(tmp_path):
    tl = Tlog().attitude(0.0)
    for c, v in zip("XYZKMN", (10.0, -2.0, 3.0, 0.1, 0.2, -0.3)):
        tl.add(0.0, "named_value_float", 5000, c.encode(), v)
    tl.add(0.0, "named_value_float", 5000, b"depth_set", 4.0)              # not τ: ignored
    tl.add(0.0, "servo_output_raw", 5_000_000, 0, 1500, 1600, 1400, 1500, 1500, 1500, 0, 0)
    tl.add(0.0, "rc_channels", 5000, 4, 1500, 1550, 1450, 1900, *([65535] * 14), 255)
    log = read_mavlink_tlog(tl.write(tmp_path / "t.tlog"))
    assert [log.channels[c].values[0] for c in "XYZKMN"] == \
        pytest.approx([10.0, -2.0, 3.0, 0.1, 0.2, -0.3])
    assert log.units["X"] == "N" and log.units["K"] == "N m"
    assert log.channels["cmd:servo2"].values == pytest.approx([1600.0])
    assert log.units["cmd:servo2"] == "us"
    assert "cmd:servo7" not in log.channels                       # never output: dropped
    assert [log.channels[f"cmd:rc{k}"].values[0] for k in (1, 4)] == pytest.approx([1500,
                                                                                   1900])
    assert "cmd:rc5" not in log.channels                          # beyond chancount
    # other names for the τ components
    tl2 = Tlog().attitude(0.0).add(0.0, "named_value_float", 5000, b"tauX", 7.0)
    log = read_mavlink_tlog(tl2.write(tmp_path / "t2.tlog"), topics=["tau:X=tauX"])
    assert log.channels["X"].values == pytest.approx([7.0])


def test_a_bags_roles_are_ignored_so_one_topic_list_serves_both(tmp_path):
    p = Tlog().attitude(0.0, r=0.2).write(tmp_path / "r.tlog")
    log = read_mavlink_tlog(p, topics=["odometry=/rov/odom", "command:thr1=/thr1/cmd",
                                       "system=1"])
    assert log.channels["r"].values == pytest.approx([0.2])


def test_boot_clock_uses_the_vehicle_stamps(tmp_path):
    tl = Tlog().attitude(0.0).attitude(0.1)
    log = read_mavlink_tlog(tl.write(tmp_path / "c.tlog"), clock="boot")
    assert log.channels["p"].times == pytest.approx([5.0, 5.1])
    with pytest.raises(ParseError, match="option clock"):
        read_mavlink_tlog(tmp_path / "c.tlog", clock="gps")


def test_only_the_vehicle_is_read_and_two_vehicles_need_a_choice(tmp_path):
    tl = Tlog().attitude(0.0, r=0.1).add(0.0, "heartbeat", 6, 8, 0, 0, 4, system=255)
    log = read_mavlink_tlog(tl.write(tmp_path / "g.tlog"))
    assert log.channels["r"].values == pytest.approx([0.1])
    tl.attitude(0.01, r=0.7, system=2)
    p = tl.write(tmp_path / "two.tlog")
    with pytest.raises(ParseError, match="2 systems send ATTITUDE: 1, 2.*--topic system=ID"):
        read_mavlink_tlog(p)
    assert read_mavlink_tlog(p, topics={"system": "2"}).channels["r"].values == \
        pytest.approx([0.7])


def test_truncated_file_is_reported_and_the_rest_read(tmp_path):
    tl = Tlog()
    for k in range(5):
        tl.attitude(0.02 * k, r=0.1 * k)
    p = tmp_path / "cut.tlog"
    p.write_bytes(b"".join(tl.records)[:-7])
    with pytest.warns(AuvModelWarning, match="after message 4: the last record, at byte "
                                             r"\d+, is cut short"):
        log = read_mavlink_tlog(p)
    assert log.channels["r"].values == pytest.approx([0.0, 0.1, 0.2, 0.3])


def test_damaged_packet_is_skipped_and_counted(tmp_path):
    tl = Tlog()
    for k in range(5):
        tl.attitude(0.02 * k, r=0.1 * k)
    bad = bytearray(tl.records[2])
    bad[-5] ^= 0xFF                                         # payload byte: CRC fails
    tl.records[2] = bytes(bad)
    tl.records.insert(4, b"\x00garbage\x17")                # bytes that are no record
    with pytest.warns(AuvModelWarning) as w:
        log = read_mavlink_tlog(tl.write(tmp_path / "bad.tlog"))
    text = str(w[0].message)
    assert "1 damaged packet(s) skipped" in text and "byte(s) that are not records" in text
    assert log.channels["r"].values == pytest.approx([0.0, 0.1, 0.3, 0.4])


def test_not_a_tlog_and_empty_file_are_errors_naming_the_path(tmp_path):
    junk = tmp_path / "junk.tlog"
    junk.write_bytes(b"this is not a telemetry log\n" * 10)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AuvModelWarning)
        with pytest.raises(ParseError, match="no MAVLink record") as e:
            read_mavlink_tlog(junk)
    assert str(e.value).startswith(str(junk))
    (tmp_path / "empty.tlog").write_bytes(b"")
    with pytest.raises(ParseError, match="the file is empty"):
        read_mavlink_tlog(tmp_path / "empty.tlog")
    with pytest.raises(ParseError, match="unknown role 'dvl'"):
        read_mavlink_tlog(junk, topics={"dvl": "ODOMETRY"})


def test_binary_tlog_is_detected_by_suffix(tmp_path):
    p = Tlog().attitude(0.0).write(tmp_path / "x.tlog")
    assert registry.detect(p).name == "mavlink-tlog"
    assert registry.read(p).format == "mavlink-tlog"


def test_missing_pymavlink_gives_the_install_hint(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pymavlink.dialects.v20", None)
    with pytest.raises(AuvModelError, match=r"pip install 'auvmodel\[logs\]'"):
        read_mavlink_tlog(tmp_path / "x.tlog")
