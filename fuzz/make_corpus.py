#!/usr/bin/env python3
"""Writes the fuzz seed corpus: tiny valid and invalid files of every format objloc reads.

Run from the repository root: `python3 fuzz/make_corpus.py`. Every file is generated here (no
third-party data). Files named valid_* must parse; invalid_* must be refused with an error.
Multi-file inputs are joined with NUL bytes (see fuzz/parsers.rs).
"""
import os, struct, zlib, json, sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")
DS = sys.argv[1] if len(sys.argv) > 1 else None  # a tiny simulated dataset dir (optional)
MODELS = sys.argv[2] if len(sys.argv) > 2 else None  # a tiny model library.json (optional)

def put(target, name, data):
    d = os.path.join(ROOT, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())

V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]

# PLY
hdr = "ply\nformat {}\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
put("ply", "valid_ascii.ply", hdr.format("ascii 1.0") + "".join("%d %d %d\n" % v for v in V) + "".join("3 %d %d %d\n" % f for f in F))
body = b"".join(struct.pack("<3f", *v) for v in V) + b"".join(struct.pack("<B3i", 3, *f) for f in F)
put("ply", "valid_binary.ply", hdr.format("binary_little_endian 1.0").encode() + body)
put("ply", "invalid_huge_count.ply", hdr.format("binary_little_endian 1.0").replace("vertex 4", "vertex 1000000000000").encode() + body)
put("ply", "invalid_truncated.ply", (hdr.format("binary_little_endian 1.0").encode() + body)[:-9])
put("ply", "invalid_index.ply", hdr.format("ascii 1.0") + "".join("%d %d %d\n" % v for v in V) + "3 0 1 2\n3 0 1 9\n3 0 1 2\n3 0 1 2\n")
# OBJ
obj = "".join("v %d %d %d\n" % v for v in V) + "".join("f %d %d %d\n" % tuple(i + 1 for i in f) for f in F)
put("obj", "valid.obj", obj)
put("obj", "invalid_index.obj", obj + "f 1 2 99\n")
put("obj", "invalid_word.obj", "v 0 zero 0\n")
# OFF
off = "OFF\n4 4 0\n" + "".join("%d %d %d\n" % v for v in V) + "".join("3 %d %d %d\n" % f for f in F)
put("off", "valid.off", off)
put("off", "invalid_huge.off", "OFF\n1000000000 1 0\n0 0 0\n")
put("off", "invalid_big_face.off", "OFF\n4 1 0\n" + "".join("%d %d %d\n" % v for v in V) + "4000000000 0 1 2\n")
# STL
tri = lambda f: [V[i] for i in f]
asc = "solid t\n" + "".join("facet normal 0 0 0\nouter loop\n" + "".join("vertex %d %d %d\n" % p for p in tri(f)) + "endloop\nendfacet\n" for f in F) + "endsolid t\n"
put("stl", "valid_ascii.stl", asc)
binstl = b"\0" * 80 + struct.pack("<I", 4) + b"".join(struct.pack("<12fH", 0, 0, 0, *[c for p in tri(f) for c in p], 0) for f in F)
put("stl", "valid_binary.stl", binstl)
put("stl", "invalid_count.stl", b"\0" * 80 + struct.pack("<I", 1000000000) + binstl[84:134])
put("stl", "invalid_cut.stl", asc[:60])

# PNG (16-bit grayscale)
def png(w, h, depth, color, raw, ihdr_wh=None):
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    W, H = ihdr_wh or (w, h)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, depth, color, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
rows16 = b"".join(b"\0" + b"".join(struct.pack(">H", 1000 * (x + y)) for x in range(3)) for y in range(2))
put("png16", "valid_3x2.png", png(3, 2, 16, 0, rows16))
put("png16", "invalid_huge.png", png(3, 2, 16, 0, rows16, (1000000, 1000000)))
put("png16", "invalid_rgb8.png", png(2, 2, 8, 2, b"".join(b"\0" + b"\x07" * 6 for _ in range(2))))
put("png16", "invalid_truncated.png", png(3, 2, 16, 0, rows16)[:40])

# CARMEN
put("carmen", "valid.clf", "# a tiny log\nPARAM robot_front_laser_max 50.0 h 0\nODOM 1 2 0.1 0 0 0 5.0 h 5.0\nFLASER 3 1.0 2.0 1.5 1 2 0.1 1 2 0.1 6.0 h 6.0\nODOM 1.1 2 0.1 0 0 0 7.0 h 7.0\nFLASER 3 1.1 2.1 1.4 1.1 2 0.1 1.1 2 0.1 8.0 h 8.0\n")
put("carmen", "invalid_beams.clf", "FLASER 1000000000 1.0\n")
put("carmen", "invalid_number.clf", "ODOM 0 0 0\nFLASER 3 1.0 x 2.0 0 0 0 0 0 0 1 h 1\n")
put("carmen", "invalid_binary.clf", bytes(range(256)))

# Object map
omap = {"version": 1, "bounds": {"min": [0.0, 0.0], "max": [4.0, 3.0]}, "objects": [
    {"id": 1, "class": "chair_a", "x": 3.0, "y": 2.0, "theta": 0.5, "radius": 0.3},
    {"id": 2, "class": "table", "x": 1.0, "y": 2.5, "theta": 0.0, "radius": 0.4}]}
put("object_map", "valid.json", json.dumps(omap))
put("object_map", "invalid_nested.json", "[" * 5000)
put("object_map", "invalid_type.json", json.dumps(dict(omap, objects="many")))
put("object_map", "invalid_bounds.json", json.dumps(dict(omap, bounds={"min": [5.0, 0.0], "max": [4.0, 3.0]})))

# Occupancy grid: YAML, NUL, PGM
yaml = "image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
pgm = b"P5\n4 3\n255\n" + bytes([254, 254, 0, 205] * 3)
put("occupancy_grid", "valid", yaml.encode() + b"\0" + pgm)
put("occupancy_grid", "invalid_huge_pgm", yaml.encode() + b"\0" + b"P5\n1000000 1000000\n255\n\0\0")
put("occupancy_grid", "invalid_no_resolution", b"image: map.pgm\n\0" + pgm)
put("occupancy_grid", "invalid_maxval", yaml.encode() + b"\0" + b"P5\n4 3\n0\n" + bytes(12))

# World: TOML, NUL, map.json
world = """version = 1
name = "tiny"
map_file = "map.json"

[path]
waypoints = [[0.5, 0.5], [2.0, 0.8]]
step_length = 0.5
max_turn_deg = 25.0
"""
put("world", "valid_map_file", world.encode() + b"\0" + json.dumps(omap).encode())
put("world", "invalid_step", world.replace("0.5\nmax", "0.0\nmax").encode() + b"\0" + json.dumps(omap).encode())
put("world", "invalid_toml", b"version = [1\n")
put("world", "invalid_one_waypoint", world.replace("[[0.5, 0.5], [2.0, 0.8]]", "[[0.5, 0.5]]").encode() + b"\0" + json.dumps(omap).encode())

# Dataset: dataset.json, map.json, odometry.tum, observations.json, groundtruth.tum joined by NUL
if DS:
    names = ["dataset.json", "map.json", "odometry.tum", "observations.json", "groundtruth.tum"]
    parts = [open(os.path.join(DS, n), "rb").read() for n in names]
    put("dataset", "valid", b"\0".join(parts))
    put("dataset", "invalid_version", b"\0".join([parts[0].replace(b'"version": 1', b'"version": 7')] + parts[1:]))
    put("dataset", "invalid_odometry", b"\0".join(parts[:2] + [b"0 1 2 three\n"] + parts[3:]))
    put("dataset", "invalid_missing_files", parts[0])

# Object models
if MODELS:
    lib = open(MODELS, "rb").read()
    put("object_model", "valid_library.json", lib)
    put("object_model", "invalid_truncated.json", lib[: len(lib) // 2])
    put("object_model", "invalid_version.json", lib.replace(b'"version":1', b'"version":9', 1))
put("object_model", "invalid_empty.json", "{}")

# Recordings: the bag crate's fixtures (written by Python rosbags from tiny.log, see
# .ci/bag_checks.py fixtures) and damaged copies of them.
BAGDATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates", "bag", "tests", "data")
tiny_mcap = open(os.path.join(BAGDATA, "tiny.mcap"), "rb").read()
tiny_bag = open(os.path.join(BAGDATA, "tiny.bag"), "rb").read()
put("mcap", "valid_tiny.mcap", tiny_mcap)
put("mcap", "invalid_truncated.mcap", tiny_mcap[: len(tiny_mcap) * 2 // 3])
# The fixture (written by rosbags) has no CRCs (0: not computed), so a flipped byte in it is
# not detectable; its messages re-written with Python mcap's CRCs, then one byte of the chunk's
# records flipped, make a chunk whose CRC no longer matches.
import io
from mcap.reader import make_reader
from mcap.writer import Writer, CompressionType
buf = io.BytesIO()
w = Writer(buf, compression=CompressionType.NONE, enable_crcs=True)
w.start(profile="ros2", library="make_corpus")
ids = {}
for schema, channel, message in make_reader(io.BytesIO(tiny_mcap)).iter_messages():
    if channel.topic not in ids:
        sid = w.register_schema(schema.name, schema.encoding, schema.data)
        ids[channel.topic] = w.register_channel(channel.topic, channel.message_encoding, sid)
    w.add_message(ids[channel.topic], message.log_time, message.data, message.publish_time, message.sequence)
w.finish()
with_crc = buf.getvalue()
put("mcap", "valid_with_crcs.mcap", with_crc)
crc = bytearray(with_crc)
crc[len(crc) // 3] ^= 0x40
put("mcap", "invalid_chunk_crc.mcap", bytes(crc))
# After the magic, a Header record that claims 2^62 bytes.
put("mcap", "invalid_huge_record.mcap", tiny_mcap[:8] + b"\x01" + struct.pack("<Q", 1 << 62) + b"\0" * 16)
put("mcap", "invalid_not_mcap.mcap", tiny_bag[:200])

put("ros1_bag", "valid_tiny.bag", tiny_bag)
put("ros1_bag", "invalid_truncated.bag", tiny_bag[: len(tiny_bag) * 2 // 3])
def ros1_record(fields, data):
    h = b"".join(struct.pack("<I", len(k) + 1 + len(v)) + k + b"=" + v for k, v in fields)
    return struct.pack("<I", len(h)) + h + struct.pack("<I", len(data)) + data
MAGIC1 = b"#ROSBAG V2.0\n"
put("ros1_bag", "invalid_huge_header.bag", MAGIC1 + struct.pack("<I", 0xFFFFFFF0) + b"op=\x03")
put("ros1_bag", "invalid_bz2_chunk.bag", MAGIC1 + ros1_record([(b"op", b"\x05"), (b"compression", b"bz2"), (b"size", struct.pack("<I", 4))], b"BZh9"))
put("ros1_bag", "invalid_huge_chunk.bag", MAGIC1 + ros1_record([(b"op", b"\x05"), (b"compression", b"lz4"), (b"size", struct.pack("<I", 0xFFFFFFFF))], b"\x04\x22\x4d\x18"))
put("ros1_bag", "invalid_lz4_chunk.bag", MAGIC1 + ros1_record([(b"op", b"\x05"), (b"compression", b"lz4"), (b"size", struct.pack("<I", 64))], b"\x04\x22\x4d\x18garbage-not-lz4-frames"))

# CDR messages: the first byte picks the type (0 Odometry, 1 TFMessage, 2 LaserScan, 3 Image,
# 4 CameraInfo, 5 Detection3DArray, see fuzz/parsers.rs), the rest is the message.
from rosbags.typesys import Stores, get_typestore, get_types_from_msg
ts = get_typestore(Stores.ROS2_HUMBLE)
ts.register({
    **get_types_from_msg("string class_id\nfloat64 score\n", "vision_msgs/msg/ObjectHypothesis"),
    **get_types_from_msg("vision_msgs/ObjectHypothesis hypothesis\ngeometry_msgs/PoseWithCovariance pose\n", "vision_msgs/msg/ObjectHypothesisWithPose"),
    **get_types_from_msg("geometry_msgs/Pose center\ngeometry_msgs/Vector3 size\n", "vision_msgs/msg/BoundingBox3D"),
    **get_types_from_msg("std_msgs/Header header\nvision_msgs/ObjectHypothesisWithPose[] results\nvision_msgs/BoundingBox3D bbox\nstring id\n", "vision_msgs/msg/Detection3D"),
    **get_types_from_msg("std_msgs/Header header\nvision_msgs/Detection3D[] detections\n", "vision_msgs/msg/Detection3DArray"),
})
import numpy as np
T = lambda name: ts.types[name]
Time_ = T("builtin_interfaces/msg/Time")
Hdr = lambda frame: T("std_msgs/msg/Header")(stamp=Time_(sec=12, nanosec=500000000), frame_id=frame)
Pt = T("geometry_msgs/msg/Point"); Q = T("geometry_msgs/msg/Quaternion"); V3 = T("geometry_msgs/msg/Vector3")
Pose_ = lambda: T("geometry_msgs/msg/Pose")(position=Pt(x=1.0, y=2.0, z=0.0), orientation=Q(x=0.0, y=0.0, z=0.2, w=0.98))
PoseCov = lambda: T("geometry_msgs/msg/PoseWithCovariance")(pose=Pose_(), covariance=np.arange(36, dtype=np.float64))
Twist = T("geometry_msgs/msg/Twist")(linear=V3(x=0.1, y=0.0, z=0.0), angular=V3(x=0.0, y=0.0, z=0.05))
odom = T("nav_msgs/msg/Odometry")(header=Hdr("odom"), child_frame_id="base_link", pose=PoseCov(),
    twist=T("geometry_msgs/msg/TwistWithCovariance")(twist=Twist, covariance=np.zeros(36)))
tf = T("tf2_msgs/msg/TFMessage")(transforms=[T("geometry_msgs/msg/TransformStamped")(header=Hdr("base_link"), child_frame_id="laser",
    transform=T("geometry_msgs/msg/Transform")(translation=V3(x=0.2, y=0.0, z=0.3), rotation=Q(x=0.0, y=0.0, z=0.0, w=1.0)))])
scan = T("sensor_msgs/msg/LaserScan")(header=Hdr("laser"), angle_min=-1.5, angle_max=1.5, angle_increment=0.75, time_increment=0.0,
    scan_time=0.1, range_min=0.1, range_max=30.0, ranges=np.array([1.0, 2.0, 3.0, 4.0, 5.0], dtype=np.float32), intensities=np.zeros(0, dtype=np.float32))
depth = T("sensor_msgs/msg/Image")(header=Hdr("camera"), height=2, width=3, encoding="16UC1", is_bigendian=0, step=6,
    data=np.frombuffer(struct.pack("<6H", 1000, 1200, 0, 900, 65535, 1500), dtype=np.uint8))
RoI = T("sensor_msgs/msg/RegionOfInterest")
info = T("sensor_msgs/msg/CameraInfo")(header=Hdr("camera"), height=2, width=3, distortion_model="plumb_bob", d=np.zeros(5),
    k=np.array([2.0, 0, 1.5, 0, 2.0, 1.0, 0, 0, 1.0]), r=np.eye(3).ravel(), p=np.array([2.0, 0, 1.5, 0, 0, 2.0, 1.0, 0, 0, 0, 1.0, 0]),
    binning_x=0, binning_y=0, roi=RoI(x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))
det = T("vision_msgs/msg/Detection3DArray")(header=Hdr("camera"), detections=[T("vision_msgs/msg/Detection3D")(header=Hdr("camera"),
    results=[T("vision_msgs/msg/ObjectHypothesisWithPose")(hypothesis=T("vision_msgs/msg/ObjectHypothesis")(class_id="chair_a", score=0.9), pose=PoseCov())],
    bbox=T("vision_msgs/msg/BoundingBox3D")(center=Pose_(), size=V3(x=0.5, y=0.5, z=0.9)), id="7")])
for k, (name, m) in enumerate([("odometry", odom), ("tf", tf), ("laser_scan", scan), ("image", depth), ("camera_info", info), ("detections", det)]):
    cdr = bytes(ts.serialize_cdr(m, m.__msgtype__))
    put("cdr", "valid_%s" % name, bytes([k]) + cdr)
    put("cdr", "invalid_%s_cut" % name, bytes([k]) + cdr[: len(cdr) - 3])
put("cdr", "invalid_big_endian", bytes([0, 0, 0, 0, 0]) + bytes(200))
# A LaserScan whose ranges claim 2^31 floats.
cut = bytes(ts.serialize_cdr(scan, scan.__msgtype__))
at = cut.index(struct.pack("<I", 5) + struct.pack("<f", 1.0))
put("cdr", "invalid_huge_ranges", bytes([2]) + cut[:at] + struct.pack("<I", 1 << 31) + cut[at + 4:])
put("cdr", "invalid_empty", b"")
