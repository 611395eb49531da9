#!/usr/bin/env python3
"""Segment every frame of a folder (NAME_depth.png with NAME_camera.json) and print a table.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/segment_folder.py data/samples
"""
import pathlib
import sys

import tablegrasp as tg


def main(folder):
    pipeline = tg.Pipeline()  # one for all frames: it reuses its buffers
    print(f"{'frame':<22} {'plane':>8} {'objects':>7} {'ms':>6}  heights of the objects (m)")
    for depth_file in sorted(pathlib.Path(folder).glob("*_depth.png")):
        name = depth_file.name[: -len("_depth.png")]
        camera = tg.Camera.from_file(str(depth_file.with_name(f"{name}_camera.json")))
        r = pipeline.segment(tg.read_depth_png(str(depth_file)), camera)
        plane = f"{r.plane.height_m:.3f}" if r.plane.found else "none"
        heights = " ".join(f"{o.height_m:.3f}" for o in r.objects)
        print(f"{name:<22} {plane:>8} {len(r.objects):>7} {r.timing_ms['total']:>6.1f}  {heights}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "data/samples")
