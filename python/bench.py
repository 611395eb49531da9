#!/usr/bin/env python3
"""The Python module's per-frame cost over the C++ pipeline at 640x480 (a benchmark, not a test).

    PYTHONPATH=build/python /usr/bin/python3 python/bench.py [DEPTH.png CAMERA.json] [--cli build/apps/tablegrasp]

Per call of Pipeline.segment from numpy: the wall time in Python, the pipeline's own time inside
that same call (SegmentationResult.timing_ms['total']), and their difference, the overhead
(argument checks, the result copied out, the GIL); medians over the runs. Then the C++ CLI's
`tablegrasp bench` on the same frame, in the same run, for the C++ figure.
"""
import argparse
import pathlib
import statistics
import subprocess
import time

import tablegrasp as tg

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("depth", nargs="?", default=str(ROOT / "data/samples/tabletop_0000_depth.png"))
    ap.add_argument("camera", nargs="?", default=str(ROOT / "data/samples/tabletop_0000_camera.json"))
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--cli", default=str(ROOT / "build/apps/tablegrasp"))
    args = ap.parse_args()
    camera = tg.Camera.from_file(args.camera)
    depth = tg.read_depth_png(args.depth)
    pipeline = tg.Pipeline()
    for _ in range(20):
        pipeline.segment(depth, camera)  # warm: buffers allocated, caches filled
    wall, inside = [], []
    for _ in range(args.runs):
        start = time.perf_counter()
        r = pipeline.segment(depth, camera)
        wall.append((time.perf_counter() - start) * 1e3)
        inside.append(r.timing_ms["total"])
    overhead = [w - i for w, i in zip(wall, inside)]
    print(f"python: {depth.shape[1]}x{depth.shape[0]}, {args.runs} runs")
    print(f"python segment median {statistics.median(wall):.3f} ms")
    print(f"python pipeline inside the call median {statistics.median(inside):.3f} ms")
    print(f"python overhead median {statistics.median(overhead):.3f} ms (target <= 0.2 ms)")
    cli = subprocess.run([args.cli, "bench", "--depth", args.depth, "--camera", args.camera], capture_output=True,
                         text=True)
    for line in cli.stdout.splitlines():
        if line.startswith("total_ms_median"):
            print(f"c++ tablegrasp bench total median {float(line.split()[1]):.3f} ms")


if __name__ == "__main__":
    main()
