#!/usr/bin/python3
"""Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/) from the sample files and
from small generated scenes: `tests/fuzz/make_corpus.py TABLEGRASP_CLI`. The corpora are
committed; this script says where each seed comes from and makes them again."""
import json
import os
import struct
import subprocess
import sys
import tempfile
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")
SAMPLES = os.path.join(ROOT, "data", "samples")


def write(target, name, data):
    os.makedirs(os.path.join(CORPUS, target), exist_ok=True)
    with open(os.path.join(CORPUS, target, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def png(width, height, bit_depth, colour_type, rows):
    """A PNG with filter type 0 on every row; rows: bytes per row."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def read_png16(path):
    """The pixels of a 16-bit grey PNG (our writer's: any filter type), row-major."""
    data = open(path, "rb").read()
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        (length,), kind = struct.unpack(">I", data[pos:pos + 4]), data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height = struct.unpack(">II", body[:8])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride, bpp = zlib.decompress(idat), width * 2, 2
    rows, prev = [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if kind == 1: line[i] = (line[i] + a) & 255
            elif kind == 2: line[i] = (line[i] + b) & 255
            elif kind == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    pixels = []
    for r in rows:
        pixels += [struct.unpack(">H", r[2 * i:2 * i + 2])[0] for i in range(width)]
    return width, height, pixels


def pcd(kind, width, height, points):
    header = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
              f"WIDTH {width}\nHEIGHT {height}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {width * height}\nDATA {kind}\n")
    if kind == "ascii":
        return (header + "".join(f"{x} {y} {z}\n" for x, y, z in points)).encode()
    if kind == "binary":
        return header.encode() + b"".join(struct.pack("<fff", *p) for p in points)
    # binary_compressed: fields one after another, LZF as literal runs only (valid LZF).
    raw = b"".join(struct.pack("<" + "f" * len(points), *[p[k] for p in points]) for k in range(3))
    lzf = b"".join(bytes([len(raw[i:i + 32]) - 1]) + raw[i:i + 32] for i in range(0, len(raw), 32))
    return header.encode() + struct.pack("<II", len(lzf), len(raw)) + lzf


def pipeline_seed(width, height, camera, depth, pose):
    """fuzz_pipeline's layout: width-1, height-1, flags, fx fy cx cy (float), [pose 9 bytes], depth."""
    k = camera
    flags = 2 | (1 if pose else 0)  # 2: depth scale 1 mm
    out = bytes([(width - 1) % 64, (height - 1) % 48, flags]) + struct.pack("<ffff", k["fx"], k["fy"], k["cx"], k["cy"])
    if pose:
        out += bytes(pose)
    return out + struct.pack("<" + "H" * len(depth), *depth)


def main():
    cli = sys.argv[1]
    # png: 16-bit and 8-bit greys, a label image of the samples, a truncated one.
    write("png", "gray16_8x6.png", png(8, 6, 16, 0, [struct.pack(">8H", *range(y * 1000, y * 1000 + 8)) for y in range(6)]))
    write("png", "gray8_4x4.png", png(4, 4, 8, 0, [bytes([16 * y + x for x in range(4)]) for y in range(4)]))
    write("png", "rgb8_2x2.png", png(2, 2, 8, 2, [bytes(6), bytes(range(6))]))
    write("png", "labels_160.png", open(os.path.join(SAMPLES, "tabletop160_0000_label.png"), "rb").read())
    write("png", "truncated.png", png(8, 6, 16, 0, [bytes(16)] * 6)[:60])
    # pcd: a 4 x 3 organized cloud in each encoding, with a NaN point.
    points = [(0.1 * (u - 2), 0.1 * (v - 1), 1.0 + 0.01 * u) for v in range(3) for u in range(4)]
    points[5] = (float("nan"),) * 3
    for kind in ("ascii", "binary", "binary_compressed"):
        write("pcd", f"organized_{kind}.pcd", pcd(kind, 4, 3, points))
    # camera: the samples' camera JSON, one without a pose, a ROS camera_info YAML.
    camera_text = open(os.path.join(SAMPLES, "tabletop_0000_camera.json")).read()
    write("camera", "camera.json", camera_text)
    no_pose = json.loads(camera_text)
    no_pose.pop("T_base_camera", None)
    write("camera", "camera_no_pose.json", json.dumps(no_pose))
    write("camera", "camera_info.yaml",
          "image_width: 640\nimage_height: 480\ncamera_name: depth\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
          "  data: [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0]\ndistortion_model: plumb_bob\n"
          "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n")
    # params: the defaults as JSON and YAML (first byte: 0 YAML, 1 JSON, 2 --set lines).
    defaults_json = subprocess.run([cli, "params", "--dump-params"], check=True, capture_output=True, text=True).stdout
    write("params", "defaults.json", "\1" + defaults_json)
    write("params", "tablegrasp.yaml", "\0" + open(os.path.join(ROOT, "ros", "config", "tablegrasp.yaml")).read())
    write("params", "sets.txt", "\2objects.min_points=12\nsupport_plane.seed=7\nrobot.gripper.max_opening_m=0.09")
    with tempfile.TemporaryDirectory() as tmp:
        # sequence: a generated sequence's list.
        subprocess.run([cli, "synth", "--sequence", "--count", "1", "--out", tmp, "--size", "64x48",
                        "--set", "synth.sequence.frames=3"], check=True, capture_output=True)
        write("sequence", "sequence.json", open(os.path.join(tmp, "sequence_000", "sequence.json")).read())
        write("sequence", "tum_like.json", '{"frames": [{"depth": "d.png", "camera": "c.json", "time_s": 0.5}]}')
        # pipeline: small generated frames of each family, with the pose and without.
        for family in ("tabletop", "clutter", "shelf", "article"):
            out = os.path.join(tmp, family)
            subprocess.run([cli, "synth", "--family", family, "--out", out, "--size", "64x48"], check=True,
                           capture_output=True)
            name = sorted(f for f in os.listdir(out) if f.endswith("_depth.png"))[0][:-len("_depth.png")]
            camera = json.load(open(os.path.join(out, name + "_camera.json")))
            width, height, depth = read_png16(os.path.join(out, name + "_depth.png"))
            write("pipeline", f"{family}_unknown_pose", pipeline_seed(width, height, camera, depth, None))
            # A camera 1.2 m up, pitched down (the angles as fuzz_pipeline maps bytes to them).
            write("pipeline", f"{family}_posed", pipeline_seed(width, height, camera, depth,
                                                               [128, 170, 43, 128, 128, 200]))


if __name__ == "__main__":
    main()
