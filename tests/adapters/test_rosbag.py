"""ROS 1 and ROS 2 bags written here with `rosbags`, then imported."""

from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from topobench_sim.io.traversal import read_traversal

from .test_interchange import _truth

from tests.conftest import topobench as run  # in-process: the CLI without process start-up



def _write_bag(path: Path, ros2: bool, compressed: bool) -> np.ndarray:
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE if ros2 else Stores.ROS1_NOETIC)
    T = ts.types
    t, xyz, yaw = _truth(80)
    q = Rotation.from_euler("z", yaw[:, None]).as_quat()

    def header(sec_f):
        sec = int(sec_f)
        stamp = T["builtin_interfaces/msg/Time"](sec=sec, nanosec=int(round((sec_f - sec) * 1e9)))
        kw = dict(stamp=stamp, frame_id="map")
        if not ros2:
            kw["seq"] = 0
        return T["std_msgs/msg/Header"](**kw)

    ser = (lambda m, ty: ts.serialize_cdr(m, ty)) if ros2 else (lambda m, ty: ts.serialize_ros1(m, ty))
    if ros2:
        from rosbags.rosbag2 import Writer
        writer = Writer(path, version=8)
    else:
        from rosbags.rosbag1 import Writer
        writer = Writer(path)
    img_type = "sensor_msgs/msg/CompressedImage" if compressed else "sensor_msgs/msg/Image"
    stamps = t[2:-2:3] + 0.05
    with writer as w:
        ci = w.add_connection("/d400/color/image_raw", img_type, typestore=ts)
        cp = w.add_connection("/gt", "geometry_msgs/msg/PoseStamped", typestore=ts)
        P = T["geometry_msgs/msg/Pose"]
        for ti, p, qq in zip(t, xyz, q):
            pose = P(position=T["geometry_msgs/msg/Point"](x=p[0], y=p[1], z=p[2]),
                     orientation=T["geometry_msgs/msg/Quaternion"](x=qq[0], y=qq[1], z=qq[2], w=qq[3]))
            w.write(cp, int(ti * 1e9), ser(T["geometry_msgs/msg/PoseStamped"](header=header(ti), pose=pose),
                                           "geometry_msgs/msg/PoseStamped"))
        for k, ti in enumerate(stamps):
            img = np.full((24, 32, 3), 20 * k % 250, np.uint8)
            if compressed:
                data = np.frombuffer(cv2.imencode(".png", img)[1].tobytes(), np.uint8)
                msg = T[img_type](header=header(ti), format="png", data=data)
            else:
                msg = T[img_type](header=header(ti), height=24, width=32, encoding="bgr8", is_bigendian=0, step=96,
                                  data=img.reshape(-1))
            w.write(ci, int(ti * 1e9), ser(msg, img_type))
    return stamps


@pytest.mark.parametrize("ros2,compressed", [(False, False), (True, True)])
def test_bag_import(tmp_path, ros2, compressed):
    bag = tmp_path / ("office-bag" if ros2 else "office.bag")
    stamps = _write_bag(bag, ros2, compressed)
    out = tmp_path / "trav"
    r = run("import", "rosbag", str(bag), "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert ("ROS 2" if ros2 else "ROS 1") in r.stdout and "/gt" in r.stdout
    trav = read_traversal(out)
    t, xyz, _ = _truth(80)
    ft = np.array([f.t for f in trav.frames])
    np.testing.assert_allclose(ft, stamps, atol=1e-6)
    np.testing.assert_allclose([f.x for f in trav.frames], np.interp(ft, t, xyz[:, 0]), atol=1e-6)
    np.testing.assert_allclose([f.y for f in trav.frames], np.interp(ft, t, xyz[:, 1]), atol=1e-6)
    assert cv2.imread(str(out / trav.frames[1].image)).shape == (24, 32, 3)


def test_bag_without_a_pose_topic(tmp_path):
    bag = tmp_path / "x.bag"
    _write_bag(bag, False, False)
    r = run("import", "rosbag", str(bag), "--out", str(tmp_path / "t"), "--image-topic", "/nope")
    assert r.returncode == 2 and "no image topic /nope" in r.stderr and not (tmp_path / "t").exists()
