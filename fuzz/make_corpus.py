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
