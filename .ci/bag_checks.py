"""Independent cross-checks of objloc's robot-recording paths (issue #18), driven by
.ci/bag-checks.

Subcommands:
  make   LOG N OUTDIR  -- from the first N scans of a CARMEN log: OUTDIR/sub.log (those lines),
                          a ROS 2 MCAP bag (OUTDIR/ros2/*.mcap) and a ROS 1 bag (OUTDIR/ros1.bag,
                          lz4 chunks) of the same messages, written with Python `rosbags`, and an
                          occupancy grid OUTDIR/grid.{pgm,yaml} from the whole log's corrected poses.
  grid   LOG OUTDIR    -- the grid alone.
  decode MCAP TUM GRID -- decode every message of objloc's --out-bag with mcap-ros2-support and
                          check its fields against the TUM trajectory and the grid.

The messages are made exactly as objloc's CARMEN path makes them (crates/bag/src/carmen.rs):
stamps to the nearest nanosecond, a stamp not after the previous moved 1 us past it; odometry
= the last ODOM line before each FLASER, yaw as (0, 0, sin t/2, cos t/2); ranges and angles as
float32; one identity base_link -> laser transform on /tf_static.
"""

import gzip
import math
import sys
from pathlib import Path

import numpy as np


def open_log(path):
    return gzip.open(path, "rt") if str(path).endswith(".gz") else open(path)


def read_log(path, limit=None):
    """(lines up to the limit-th FLASER, scans, max_range); scan = (ts, ranges, laser, odom)."""
    lines, scans, odom, max_range = [], [], None, None
    with open_log(path) as f:
        for line in f:
            lines.append(line)
            t = line.split()
            if not t:
                continue
            if t[0] == "ODOM":
                odom = tuple(float(v) for v in t[1:4])
            elif t[0] == "PARAM" and len(t) > 2 and t[1] == "robot_front_laser_max":
                try:
                    if float(t[2]) > 0:
                        max_range = float(t[2])
                except ValueError:
                    pass
            elif t[0] == "FLASER":
                n = int(t[1])
                ranges = [float(v) for v in t[2 : 2 + n]]
                pose = [float(v) for v in t[2 + n : 2 + n + 6]]
                try:
                    ts = float(t[2 + n + 6])
                except (IndexError, ValueError):
                    ts = float("nan")
                scans.append((ts, ranges, tuple(pose[:3]), odom))
                if limit is not None and len(scans) >= limit:
                    break
    return lines, scans, (max_range if max_range is not None else 80.0)


def round_half_away(x):
    f = math.floor(x)
    return int(f) + (1 if x - f >= 0.5 else 0)


def unique_stamps(timestamps):
    out, prev = [], None
    for ts in timestamps:
        ns = round_half_away(ts * 1e9) if math.isfinite(ts) else None
        if prev is not None and (ns is None or ns <= prev):
            ns = prev + 1000
        if ns is None:
            ns = 0
        prev = ns
        out.append(ns)
    return out


def beam_angle(b, n):
    step = math.pi / max(n, 1) if (n % 2 == 0 or n < 2) else math.pi / (n - 1)
    return -math.pi / 2.0 + b * step


def messages(ts, scans, max_range):
    """[(topic, msgtype, ns, msg)] for typestore ts."""
    T = ts.types
    scans = [s for s in scans if s[3] is not None]
    stamps = unique_stamps([s[0] for s in scans])
    is_ros1 = "seq" in T["std_msgs/msg/Header"].__dataclass_fields__

    def header(ns, frame):
        t = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        if is_ros1:
            return T["std_msgs/msg/Header"](seq=0, stamp=t, frame_id=frame)
        return T["std_msgs/msg/Header"](stamp=t, frame_id=frame)

    V3, Q = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
    out = []
    tf = T["tf2_msgs/msg/TFMessage"](
        transforms=[
            T["geometry_msgs/msg/TransformStamped"](
                header=header(stamps[0], "base_link"),
                child_frame_id="laser",
                transform=T["geometry_msgs/msg/Transform"](
                    translation=V3(x=0.0, y=0.0, z=0.0), rotation=Q(x=0.0, y=0.0, z=0.0, w=1.0)
                ),
            )
        ]
    )
    out.append(("/tf_static", "tf2_msgs/msg/TFMessage", stamps[0], tf))
    for (t, ranges, _laser, o), ns in zip(scans, stamps):
        pose = T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=o[0], y=o[1], z=0.0),
            orientation=Q(x=0.0, y=0.0, z=math.sin(o[2] / 2), w=math.cos(o[2] / 2)),
        )
        odom = T["nav_msgs/msg/Odometry"](
            header=header(ns, "odom"),
            child_frame_id="base_link",
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T["geometry_msgs/msg/Twist"](
                    linear=V3(x=0.0, y=0.0, z=0.0), angular=V3(x=0.0, y=0.0, z=0.0)
                ),
                covariance=np.zeros(36),
            ),
        )
        out.append(("/odom", "nav_msgs/msg/Odometry", ns, odom))
        n = len(ranges)
        a0 = beam_angle(0, n)
        inc = beam_angle(1, n) - a0 if n >= 2 else math.pi
        scan = T["sensor_msgs/msg/LaserScan"](
            header=header(ns, "laser"),
            angle_min=float(np.float32(a0)),
            angle_max=float(np.float32(beam_angle(max(n - 1, 0), n))),
            angle_increment=float(np.float32(inc)),
            time_increment=0.0,
            scan_time=0.0,
            range_min=0.0,
            range_max=float(np.float32(max_range)),
            ranges=np.array(ranges, dtype=np.float32),
            intensities=np.array([], dtype=np.float32),
        )
        out.append(("/scan", "sensor_msgs/msg/LaserScan", ns, scan))
    return out


def write_bags(scans, max_range, outdir):
    from rosbags.rosbag1 import Writer as Writer1
    from rosbags.rosbag2 import StoragePlugin, Writer as Writer2
    from rosbags.typesys import Stores, get_typestore

    ts2 = get_typestore(Stores.ROS2_HUMBLE)
    with Writer2(outdir / "ros2", version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {}
        for topic, ty, ns, msg in messages(ts2, scans, max_range):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, ty, typestore=ts2)
            w.write(conns[topic], ns, ts2.serialize_cdr(msg, ty))
    ts1 = get_typestore(Stores.ROS1_NOETIC)
    if "tf2_msgs/msg/TFMessage" not in ts1.types:
        from rosbags.typesys import get_types_from_msg

        ts1.register(
            get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage")
        )
    w = Writer1(outdir / "ros1.bag")
    w.set_compression(Writer1.CompressionFormat.LZ4)
    with w:
        conns = {}
        for topic, ty, ns, msg in messages(ts1, scans, max_range):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, ty, typestore=ts1)
            w.write(conns[topic], ns, ts1.serialize_ros1(msg, ty))


def write_grid(scans, outdir, resolution=0.05, max_use=30.0):
    """Occupancy from the corrected laser poses: beam end points occupied, cells along beams
    free (sampled every half cell), everything else unknown."""
    pts_occ, pts_free = [], []
    for _ts, ranges, (x, y, th), _o in scans:
        n = len(ranges)
        r = np.array(ranges)
        a = th + np.array([beam_angle(b, n) for b in range(n)])
        hit = (r > 0.05) & (r < max_use)
        reach = np.where(hit, r, np.minimum(r, max_use))
        pts_occ.append(np.stack([x + r[hit] * np.cos(a[hit]), y + r[hit] * np.sin(a[hit])], 1))
        for k in range(n):
            s = np.arange(0.0, max(reach[k] - resolution, 0.0), resolution / 2)
            pts_free.append(np.stack([x + s * math.cos(a[k]), y + s * math.sin(a[k])], 1))
    occ, free = np.concatenate(pts_occ), np.concatenate(pts_free)
    lo = np.minimum(occ.min(0), free.min(0)) - 1.0
    hi = np.maximum(occ.max(0), free.max(0)) + 1.0
    w, h = (np.ceil((hi - lo) / resolution)).astype(int)
    grid = np.full((h, w), 128, np.uint8)  # unknown
    fi = ((free - lo) / resolution).astype(int)
    grid[fi[:, 1], fi[:, 0]] = 254
    oi = ((occ - lo) / resolution).astype(int)
    grid[oi[:, 1], oi[:, 0]] = 0
    with open(outdir / "grid.pgm", "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (w, h))
        f.write(np.flipud(grid).tobytes())  # PGM row 0 is the top
    (outdir / "grid.yaml").write_text(
        "image: grid.pgm\nresolution: %r\norigin: [%r, %r, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n" % (resolution, float(lo[0]), float(lo[1]))
    )


def read_tum(path):
    rows = []
    for line in Path(path).read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        rows.append([float(v) for v in line.split()])
    return rows


def decode(mcap_path, tum_path, grid_yaml):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    tum = read_tum(tum_path)
    counts, poses, checks = {}, [], 0
    with open(mcap_path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, m in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            stamp_ns = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec if hasattr(m, "header") else None
            if channel.topic == "/objloc/pose":
                assert schema.name == "geometry_msgs/msg/PoseWithCovarianceStamped", schema.name
                assert m.header.frame_id == "map"
                p, q = m.pose.pose.position, m.pose.pose.orientation
                c = np.array(m.pose.covariance).reshape(6, 6)
                assert np.allclose(c, c.T), "covariance not symmetric"
                assert abs(q.x**2 + q.y**2 + q.z**2 + q.w**2 - 1) < 1e-9
                assert stamp_ns == message.log_time
                poses.append((stamp_ns, p.x, p.y, q.z, q.w))
                checks += 5
            elif channel.topic == "/objloc/particles":
                assert schema.name == "geometry_msgs/msg/PoseArray"
                assert 0 < len(m.poses) <= 500, len(m.poses)
                checks += 1
            elif channel.topic == "/objloc/hypotheses":
                assert schema.name == "visualization_msgs/msg/MarkerArray"
                assert m.markers[0].action == 3, "first marker is not DELETEALL"
                for k in m.markers[1:]:
                    assert k.type == 0 and k.action == 0 and k.header.frame_id == "map"
                    assert 0 <= k.color.a <= 1
                checks += 1 + len(m.markers)
            elif channel.topic == "/map":
                assert schema.name == "nav_msgs/msg/OccupancyGrid"
                yaml = Path(grid_yaml).read_text()
                pgm = (Path(grid_yaml).parent / "grid.pgm").read_bytes().split(b"\n", 3)
                w, h = (int(v) for v in pgm[1].split())
                assert (m.info.width, m.info.height) == (w, h), (m.info.width, m.info.height, w, h)
                assert len(m.data) == w * h
                assert set(np.unique(np.array(m.data, dtype=np.int8)).tolist()) <= {-1, 0, 100}
                assert abs(m.info.resolution - 0.05) < 1e-6, yaml
                checks += 4
            elif channel.topic == "/tf":
                assert schema.name == "tf2_msgs/msg/TFMessage"
                t = m.transforms[0]
                assert t.header.frame_id == "map" and t.child_frame_id == "odom"
                checks += 1
            else:
                raise AssertionError(f"unexpected topic {channel.topic}")
    assert counts.get("/objloc/pose") == len(tum), (counts, len(tum))
    assert counts.get("/map") == 1 and counts.get("/tf") == len(tum)
    for (ns, x, y, qz, qw), row in zip(poses, tum):
        assert f"{ns / 1e9:.6f}" == f"{row[0]:.6f}", (ns, row[0])
        assert abs(x - row[1]) <= 1e-6 and abs(y - row[2]) <= 1e-6
        assert abs(qz - row[6]) <= 1e-9 and abs(qw - row[7]) <= 1e-9
        checks += 4
    total = sum(counts.values())
    print(f"decoded {total} messages on {len(counts)} topics with mcap-ros2-support; {checks} field checks passed")


def main():
    cmd = sys.argv[1]
    if cmd == "make":
        log, n, outdir = Path(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4])
        outdir.mkdir(parents=True, exist_ok=True)
        lines, scans, max_range = read_log(log, n)
        (outdir / "sub.log").write_text("".join(lines))
        write_bags(scans, max_range, outdir)
        _, all_scans, _ = read_log(log)
        write_grid(all_scans, outdir)
        print(f"{len(scans)} scans -> ros2 MCAP, ros1 bag, sub.log; grid from {len(all_scans)} scans")
    elif cmd == "grid":
        log, outdir = Path(sys.argv[2]), Path(sys.argv[3])
        outdir.mkdir(parents=True, exist_ok=True)
        _, all_scans, _ = read_log(log)
        write_grid(all_scans, outdir)
    elif cmd == "fixtures":
        # The tiny committed fixtures of crates/bag/tests/data: a made-up 6-scan CARMEN log
        # (8 beams, one repeated timestamp, a no-return range) and the bags of it.
        outdir = Path(sys.argv[2])
        outdir.mkdir(parents=True, exist_ok=True)
        lines = ["# objloc test fixture: made-up values\n", "PARAM robot_front_laser_max 50.0\n"]
        for k in range(6):
            ts = 1000.25 + 0.1 * k if k != 3 else 1000.25 + 0.1 * 2  # scan 3 repeats scan 2's stamp
            lines.append("ODOM %.6f %.6f %.6f 0 0 0 %.6f host %.6f\n" % (0.1 * k, 0.02 * k, 0.01 * k, ts - 0.01, ts))
            ranges = [1.0 + 0.37 * b + 0.011 * k for b in range(8)]
            ranges[5] = 81.83 if k % 2 else ranges[5]
            lines.append(
                "FLASER 8 %s %.6f %.6f %.6f %.6f %.6f %.6f %.6f host %.6f\n"
                % (" ".join("%.3f" % r for r in ranges), 2 + 0.1 * k, 3 + 0.02 * k, 0.5 + 0.01 * k, 0.1 * k, 0.02 * k, 0.01 * k, ts, ts)
            )
        (outdir / "tiny.log").write_text("".join(lines))
        _, scans, max_range = read_log(outdir / "tiny.log")
        write_bags(scans, max_range, outdir)
        for p in (outdir / "ros2").glob("*.mcap"):
            p.rename(outdir / "tiny.mcap")
        for p in (outdir / "ros2").iterdir():
            p.unlink()
        (outdir / "ros2").rmdir()
        (outdir / "ros1.bag").rename(outdir / "tiny.bag")
    elif cmd == "decode":
        decode(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        raise SystemExit(f"unknown subcommand {cmd}")


if __name__ == "__main__":
    main()
