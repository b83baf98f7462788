"""ROS 1 and ROS 2 bags, read with the pure-Python `rosbags` library: an image topic (raw or
compressed) and a pose topic (PoseStamped, PoseWithCovarianceStamped, Odometry or TF)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from topobench_sim.adapters.core import (MAX_GAP_S, TIME_OPTIONS, Format, ImportReport, Option, PoseTrack, associate,
                                         check_track, default_intrinsics, write_imported, yaw_from_travel)
from topobench_sim.errors import InputError
from topobench_sim.extras import require

IMAGE_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")
POSE_TYPES = ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseWithCovarianceStamped", "nav_msgs/msg/Odometry",
              "tf2_msgs/msg/TFMessage")


def _stamp(msg, fallback_ns: int) -> float:
    h = getattr(msg, "header", None)
    if h is not None and (h.stamp.sec or h.stamp.nanosec):
        return h.stamp.sec + h.stamp.nanosec * 1e-9
    return fallback_ns * 1e-9


def _pose(msg):
    if hasattr(msg, "transforms"):
        if not msg.transforms:
            return None
        tr = msg.transforms[0]
        p, q = tr.transform.translation, tr.transform.rotation
        return tr.header.stamp.sec + tr.header.stamp.nanosec * 1e-9, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)
    pose = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
    return None, (pose.position.x, pose.position.y, pose.position.z), (pose.orientation.x, pose.orientation.y,
                                                                         pose.orientation.z, pose.orientation.w)


def _decode(msg, msgtype: str) -> np.ndarray:
    if msgtype.endswith("CompressedImage"):
        img = cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_COLOR)
        if img is None:
            raise ValueError("undecodable compressed image")
        return img
    data = np.frombuffer(msg.data, np.uint8)
    enc = msg.encoding.lower()
    if enc in ("rgb8", "bgr8"):
        img = data.reshape(msg.height, msg.step)[:, : msg.width * 3].reshape(msg.height, msg.width, 3)
        return img[:, :, ::-1] if enc == "rgb8" else img
    if enc in ("mono8", "8uc1"):
        return cv2.cvtColor(data.reshape(msg.height, msg.step)[:, : msg.width], cv2.COLOR_GRAY2BGR)
    bayer = {"bayer_gbrg8": cv2.COLOR_BayerGR2BGR, "bayer_rggb8": cv2.COLOR_BayerBG2BGR,
             "bayer_bggr8": cv2.COLOR_BayerRG2BGR, "bayer_grbg8": cv2.COLOR_BayerGB2BGR}
    if enc in bayer:
        return cv2.cvtColor(data.reshape(msg.height, msg.step)[:, : msg.width], bayer[enc])
    raise ValueError(f"unsupported image encoding {msg.encoding!r}")


def _topics(reader, path: Path, image_topic: str | None, pose_topic: str | None):
    """The image and pose connections: the named topics, else the first of a known message type."""
    cons = reader.connections
    img_con = [c for c in cons if (c.topic == image_topic if image_topic else c.msgtype in IMAGE_TYPES)]
    pose_con = [c for c in cons if (c.topic == pose_topic if pose_topic else c.msgtype in POSE_TYPES)]
    topics = ", ".join(sorted({f"{c.topic} ({c.msgtype})" for c in cons}))
    if not img_con:
        raise InputError(path, f"no image topic{' ' + image_topic if image_topic else ''}", f"topics: {topics}")
    if not pose_con:
        raise InputError(path, f"no pose topic{' ' + pose_topic if pose_topic else ''}", f"topics: {topics}")
    return img_con[0], pose_con[0]


def _messages(reader, img_con, pose_con, tmp: Path, path: Path):
    """Images (written as PNGs under `tmp`) and poses of the two topics, with their time stamps."""
    img_t, files, pose_t, xyz, quat = [], [], [], [], []
    for con, t_ns, raw in reader.messages(connections=[img_con, pose_con]):
        msg = reader.deserialize(raw, con.msgtype)
        if con is img_con or con.id == img_con.id:
            try:
                img = _decode(msg, con.msgtype)
            except ValueError as exc:
                raise InputError(path, f"topic {con.topic}: {exc}") from None
            f = tmp / f"{len(files):06d}.png"
            cv2.imwrite(str(f), img)
            img_t.append(_stamp(msg, t_ns))
            files.append(f)
        else:
            got = _pose(msg)
            if got is None:
                continue
            stamp, p, q = got
            pose_t.append(stamp if stamp is not None else _stamp(msg, t_ns))
            xyz.append(p)
            quat.append(q)
    return np.array(img_t), files, pose_t, xyz, quat


def import_rosbag(path: Path, out: Path, *, image_topic: str | None = None, pose_topic: str | None = None,
                  force: bool = False, stride_m: float | None = None, report: ImportReport | None = None,
                  max_gap: float = MAX_GAP_S, time_offset: float = 0.0, **_):
    """Import one bag (a ROS 1 `.bag` file or a ROS 2 bag folder)."""
    require("ros", "topobench import rosbag")
    from rosbags.highlevel import AnyReader

    path = Path(path)
    if not path.exists():
        raise InputError(path, "bag not found", "a ROS 1 .bag file or a ROS 2 bag folder")
    report = report or ImportReport()
    try:
        reader = AnyReader([path])
        reader.open()
    except Exception as exc:  # rosbags raises its own error types for damaged bags
        raise InputError(path, f"not a readable bag: {str(exc).splitlines()[0][:160]}") from None
    with tempfile.TemporaryDirectory() as tmp:
        try:
            img_con, pose_con = _topics(reader, path, image_topic, pose_topic)
            report.found = f"{'ROS 2' if path.is_dir() else 'ROS 1'} bag: images {img_con.topic}, poses {pose_con.topic}"
            it, files, pose_t, xyz, quat = _messages(reader, img_con, pose_con, Path(tmp), path)
        finally:
            reader.close()
        order = np.argsort(pose_t, kind="stable")
        pt, pxyz, pq = np.array(pose_t)[order], np.array(xyz)[order], np.array(quat)[order]
        check_track(pt, pxyz, path, pq)
        has_rot = np.linalg.norm(pq, axis=1).min() > 0.5
        track = PoseTrack(pt, pxyz, Rotation.from_quat(pq) if has_rot else None)
        if np.any(np.diff(it) < 0):
            raise InputError(path, f"topic {img_con.topic}: image time stamps out of order")
        keep, kxyz, yaw = associate(it, track, max_gap, report, time_offset)
        kept = [f for f, k in zip(files, keep) if k]
        if np.isnan(yaw).all():
            yaw = yaw_from_travel(kxyz)
        h, w = cv2.imread(str(kept[0])).shape[:2] if kept else (0, 0)
        return write_imported(out, path.stem, path.stem, "unknown", f"bag {path.name}", "see dataset", it[keep], kept,
                              kxyz, yaw, default_intrinsics(w, h), force=force, stride_m=stride_m, report=report)


FORMATS = (
    Format("rosbag", import_rosbag, "any ROS 1 .bag or ROS 2 bag folder (images and poses by topic)",
           (Option("image_topic", "image topic (default: the first of a known image type)"),
            Option("pose_topic", "pose topic (default: the first of a known pose type)")) + TIME_OPTIONS),
)
