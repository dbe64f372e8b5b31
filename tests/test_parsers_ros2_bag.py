"""ROS 2 bags read into FRD/NED trajectory logs: signs and frames on tiny hand-made bags,
the time rule, command topics, and errors that name the bag, the message and the topics."""
from __future__ import annotations

import math
import sys

import numpy as np
import pytest

pytest.importorskip("rosbags")

from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from auvmodel.parsers import registry  # noqa: E402
from auvmodel.parsers.errors import AuvModelError, ParseError  # noqa: E402
from auvmodel.parsers.ros2_bag import (enu_flu_to_ned_frd_euler,  # noqa: E402
                                       ned_frd_euler_to_enu_flu_quaternion, read_ros2_bag)

TS = get_typestore(Stores.ROS2_HUMBLE)
T = TS.types


def header(t: float, frame="base_link"):
    sec = int(math.floor(t))
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
        sec=sec, nanosec=int(round((t - sec) * 1e9))), frame_id=frame)


def vec(x, y, z):
    return T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))


def quat(x, y, z, w):
    return T["geometry_msgs/msg/Quaternion"](x=float(x), y=float(y), z=float(z), w=float(w))


def yaw_quat(angle):
    return quat(0, 0, math.sin(angle / 2), math.cos(angle / 2))


def odometry(t, linear=(0, 0, 0), angular=(0, 0, 0), q=(0, 0, 0, 1)):
    pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=0.0, y=0.0,
                                                                             z=0.0),
                                       orientation=quat(*q))
    return T["nav_msgs/msg/Odometry"](
        header=header(t, "odom"), child_frame_id="base_link",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=vec(*linear), angular=vec(*angular)),
            covariance=np.zeros(36)))


def imu(t, angular=(0, 0, 0), q=(0, 0, 0, 1), orientation=True):
    cov = np.zeros(9) if orientation else np.r_[-1.0, np.zeros(8)]
    return T["sensor_msgs/msg/Imu"](
        header=header(t, "imu_link"), orientation=quat(*q), orientation_covariance=cov,
        angular_velocity=vec(*angular), angular_velocity_covariance=np.zeros(9),
        linear_acceleration=vec(0, 0, 0), linear_acceleration_covariance=np.zeros(9))


def write_bag(folder, messages, storage=StoragePlugin.SQLITE3, raw=None):
    """``messages``: (topic, msgtype, receive time [s], message) in receive order;
    ``raw``: topic → bytes written instead of the serialised message."""
    with Writer(folder, version=9, storage_plugin=storage) as w:
        conns = {}
        for topic, msgtype, t, msg in messages:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=TS)
            data = raw[topic] if raw and topic in raw else TS.serialize_cdr(msg, msgtype)
            w.write(conns[topic], int(round(t * 1e9)), data)
    return folder


ODOM, IMU = "nav_msgs/msg/Odometry", "sensor_msgs/msg/Imu"


def test_forward_surge_in_flu_is_plus_u_and_left_up_flip(tmp_path):
    bag = write_bag(tmp_path / "b", [("/odom", ODOM, 1.0 + 0.1 * k,
                                      odometry(1.0 + 0.1 * k, linear=(0.5, 0.2, 0.1),
                                               angular=(0.01, 0.02, 0.03)))
                                     for k in range(3)])
    log = read_ros2_bag(bag)
    assert log.channels["u"].values == pytest.approx([0.5] * 3)
    assert log.channels["v"].values == pytest.approx([-0.2] * 3)    # left → −starboard
    assert log.channels["w"].values == pytest.approx([-0.1] * 3)    # up → −down
    assert log.channels["p"].values == pytest.approx([0.01] * 3)
    assert log.channels["q"].values == pytest.approx([-0.02] * 3)
    assert log.channels["r"].values == pytest.approx([-0.03] * 3)
    assert log.units["u"] == "m/s" and log.units["r"] == "rad/s"
    assert list(log.channels["u"].lines) == [1, 2, 3]              # message indices


def test_yaw_rate_to_starboard_is_plus_r(tmp_path):
    # turning right: about FLU z by a negative angle; the IMU's rates win over odometry's
    bag = write_bag(tmp_path / "b", [
        ("/imu", IMU, 1.0, imu(1.0, angular=(0, 0, -0.3))),
        ("/odom", ODOM, 1.0, odometry(1.0, angular=(0, 0, 9.0))),
        ("/imu", IMU, 1.02, imu(1.02, angular=(0, 0, -0.3)))])
    log = read_ros2_bag(bag)
    assert log.channels["r"].values == pytest.approx([0.3, 0.3])


def test_named_twist_gives_the_velocities_over_odometry(tmp_path):
    tw = T["geometry_msgs/msg/TwistStamped"](header=header(1.0), twist=T[
        "geometry_msgs/msg/Twist"](linear=vec(0.3, -0.1, 0.2), angular=vec(0, 0, 0.1)))
    bag = write_bag(tmp_path / "b", [
        ("/dvl", "geometry_msgs/msg/TwistStamped", 1.0, tw),
        ("/odom", ODOM, 1.0, odometry(1.0, linear=(9, 9, 9), q=(0, 0, 0, 1)))])
    log = read_ros2_bag(bag, topics={"twist": "/dvl"})
    assert [log.channels[k].values[0] for k in "uvwr"] == pytest.approx([0.3, 0.1, -0.2,
                                                                        -0.1])
    assert log.channels["psi"].values == pytest.approx([math.pi / 2])   # odometry's pose
    # without the choice, odometry's twist is the one used
    assert read_ros2_bag(bag).channels["u"].values == pytest.approx([9.0])


def test_enu_yaw_zero_facing_east_is_ned_psi_90_degrees(tmp_path):
    bag = write_bag(tmp_path / "b", [
        ("/odom", ODOM, 1.0, odometry(1.0, q=(0, 0, 0, 1))),                       # east
        ("/odom", ODOM, 2.0, odometry(2.0, q=(0, 0, math.sin(math.pi / 4),
                                               math.cos(math.pi / 4))))])          # north
    log = read_ros2_bag(bag)
    assert np.degrees(log.channels["psi"].values) == pytest.approx([90.0, 0.0], abs=1e-9)
    assert log.channels["phi"].values == pytest.approx([0.0, 0.0], abs=1e-12)


def test_roll_and_pitch_of_flu_orientations():
    a = math.radians(10.0)
    # about FLU x by +a: the left side up, starboard down: FRD roll +a
    e = enu_flu_to_ned_frd_euler([(math.sin(a / 2), 0, 0, math.cos(a / 2))])[0]
    assert np.degrees(e) == pytest.approx([10.0, 0.0, 90.0], abs=1e-9)
    # about FLU y (left) by +a: the nose down: FRD pitch −a
    e = enu_flu_to_ned_frd_euler([(0, math.sin(a / 2), 0, math.cos(a / 2))])[0]
    assert np.degrees(e) == pytest.approx([0.0, -10.0, 90.0], abs=1e-9)


def test_euler_round_trip_through_enu_quaternions():
    e = np.radians([[5.0, -20.0, 170.0], [-30.0, 40.0, -60.0], [0.0, 0.0, 0.0]])
    back = enu_flu_to_ned_frd_euler(ned_frd_euler_to_enu_flu_quaternion(e))
    assert back == pytest.approx(e, abs=1e-12)


def test_header_stamp_wins_and_zero_stamp_takes_the_receive_time(tmp_path):
    late = odometry(5.0, linear=(1, 0, 0))
    late.header.stamp.sec, late.header.stamp.nanosec = 0, 0       # stamp not filled in
    bag = write_bag(tmp_path / "b", [("/odom", ODOM, 4.25, odometry(4.0, linear=(1, 0, 0))),
                                     ("/odom", ODOM, 5.5, late)])
    log = read_ros2_bag(bag)
    assert log.channels["u"].times == pytest.approx([4.0, 5.5])


def test_wrench_is_turned_into_frd(tmp_path):
    w = T["geometry_msgs/msg/WrenchStamped"](header=header(1.0), wrench=T[
        "geometry_msgs/msg/Wrench"](force=vec(10, 2, 3), torque=vec(0.1, 0.2, 0.3)))
    log = read_ros2_bag(write_bag(tmp_path / "b", [
        ("/wrench", "geometry_msgs/msg/WrenchStamped", 1.0, w)]))
    got = [log.channels[k].values[0] for k in "XYZKMN"]
    assert got == pytest.approx([10, -2, -3, 0.1, -0.2, -0.3])
    assert log.units["X"] == "N" and log.units["N"] == "N m"


def test_command_topics_found_by_name_or_named_by_the_user(tmp_path):
    f64, arr = T["std_msgs/msg/Float64"], T["std_msgs/msg/Float64MultiArray"]
    layout = T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
    bag = write_bag(tmp_path / "b", [
        ("/model/rov/joint/thr1_joint/cmd_thrust", "std_msgs/msg/Float64", 1.0,
         f64(data=12.5)),
        ("/rpm", "std_msgs/msg/Float64", 1.0, f64(data=300.0)),
        ("/pwm", "std_msgs/msg/Float64MultiArray", 1.0,
         arr(layout=layout, data=np.array([1500.0, 1600.0]))),
        ("/rpm", "std_msgs/msg/Float64", 1.1, f64(data=310.0))])
    log = read_ros2_bag(bag, topics={"command:aft": "/rpm [rad/s]",
                                     "command:left,right": "/pwm [us]"})
    assert log.channels["cmd:thr1_joint"].values == pytest.approx([12.5])
    assert log.units["cmd:thr1_joint"] == "N"
    assert log.channels["cmd:aft"].values == pytest.approx([300.0, 310.0])
    assert log.units["cmd:aft"] == "rad/s"
    assert log.channels["cmd:left"].values == pytest.approx([1500.0])
    assert log.channels["cmd:right"].values == pytest.approx([1600.0])
    # the command line's ROLE=NAME strings work the same, one key names the elements
    log = read_ros2_bag(bag, topics=["command:pwm=/pwm"])
    assert set(log.channels) >= {"cmd:pwm1", "cmd:pwm2"} and log.units["cmd:pwm1"] == "1"


def test_mcap_file_and_sqlite_file_and_folder_read_alike(tmp_path):
    msgs = [("/odom", ODOM, 1.0 + 0.1 * k, odometry(1.0 + 0.1 * k, linear=(0.1 * k, 0, 0)))
            for k in range(4)]
    a = read_ros2_bag(write_bag(tmp_path / "s", msgs))
    b = read_ros2_bag(tmp_path / "s" / "s.db3")
    c = read_ros2_bag(write_bag(tmp_path / "m", msgs, StoragePlugin.MCAP) / "m.mcap")
    assert a.isclose(b) and a.isclose(c)
    assert registry.read(tmp_path / "m" / "m.mcap").format == "ros2-bag"


def test_binary_bag_files_are_detected_by_suffix_without_reading_them(tmp_path):
    for name in ("x.mcap", "x.db3"):
        p = tmp_path / name
        p.write_bytes(bytes(range(256)) * 8)        # not text, not a bag
        assert registry.detect(p).name == "ros2-bag"
    assert "ros2-bag" in registry.formats()


def test_unknown_topic_lists_the_topics_present(tmp_path):
    bag = write_bag(tmp_path / "b", [("/odom", ODOM, 1.0, odometry(1.0))])
    with pytest.raises(ParseError) as e:
        read_ros2_bag(bag, topics={"odometry": "/bluerov/odom"})
    assert str(bag) in str(e.value) and "/bluerov/odom" in str(e.value)
    assert "/odom (nav_msgs/msg/Odometry)" in str(e.value)
    with pytest.raises(ParseError, match="unknown role 'dvl'"):
        read_ros2_bag(bag, topics=["dvl=/odom"])
    # a telemetry log's roles are left to its reader
    assert "u" in read_ros2_bag(bag, topics=["velocity=ODOMETRY", "tau:X=tx", "system=1"]
                                ).channels
    with pytest.raises(ParseError, match="not ROLE=NAME"):
        read_ros2_bag(bag, topics=["/odom"])
    with pytest.raises(ParseError, match="holds nav_msgs/msg/Odometry, not sensor_msgs"):
        read_ros2_bag(bag, topics={"imu": "/odom"})


def test_two_topics_of_one_type_need_a_choice(tmp_path):
    bag = write_bag(tmp_path / "b", [("/imu_a", IMU, 1.0, imu(1.0, angular=(0, 0, 1))),
                                     ("/imu_b", IMU, 1.0, imu(1.0, angular=(0, 0, 2)))])
    with pytest.raises(ParseError, match="2 topics of type sensor_msgs/msg/Imu: /imu_a, "
                                         "/imu_b.*--topic imu=TOPIC"):
        read_ros2_bag(bag)
    log = read_ros2_bag(bag, topics={"imu": "/imu_b"})
    assert log.channels["r"].values == pytest.approx([-2.0])


def test_empty_bag_and_not_a_bag_name_the_path(tmp_path):
    with Writer(tmp_path / "empty", version=9) as w:
        w.add_connection("/odom", ODOM, typestore=TS)
    with pytest.raises(ParseError, match="holds no messages") as e:
        read_ros2_bag(tmp_path / "empty")
    assert str(tmp_path / "empty") in str(e.value)
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 10)
    with pytest.raises(ParseError, match="not a readable ROS 2 bag") as e:
        read_ros2_bag(junk)
    assert str(e.value).startswith(str(junk))
    with pytest.raises(ParseError, match="file not found"):
        read_ros2_bag(tmp_path / "absent.db3")


def test_undecodable_message_names_its_index_and_topic(tmp_path):
    bag = write_bag(tmp_path / "b", [("/imu", IMU, 1.0, imu(1.0)),
                                     ("/odom", ODOM, 1.1, odometry(1.1))],
                    raw={"/odom": b"\x00\x01\x00\x00\x05"})
    with pytest.raises(ParseError) as e:
        read_ros2_bag(bag)
    assert str(e.value).startswith(f"{bag}: message 2 on /odom: cannot decode "
                                   "nav_msgs/msg/Odometry")


def test_missing_rosbags_gives_the_install_hint(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "rosbags.rosbag2", None)
    with pytest.raises(AuvModelError, match=r"pip install 'auvmodel\[logs\]'"):
        read_ros2_bag(tmp_path / "x.mcap")
