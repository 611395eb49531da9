#!/usr/bin/env python3
"""A segmented frame as an Open3D point cloud, coloured by object (grey: the rest), written to a PLY.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/to_open3d.py \
        data/samples/tabletop_0000_depth.png data/samples/tabletop_0000_camera.json frame.ply
"""
import sys

import numpy as np
import open3d as o3d

import tablegrasp as tg


def main(depth_file, camera_file, out_file):
    camera = tg.Camera.from_file(camera_file)
    pipeline = tg.Pipeline()
    r = pipeline.segment(tg.read_depth_png(depth_file), camera)
    points = pipeline.cloud().reshape(-1, 3)  # base frame, NaN where no depth
    labels = r.labels.reshape(-1)
    valid = np.isfinite(points).all(axis=1)
    palette = np.random.default_rng(0).uniform(0.2, 1.0, size=(len(r.objects) + 1, 3))
    colours = np.where(labels[:, None] > 0, palette[labels], 0.5)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points[valid].astype(np.float64)))
    cloud.colors = o3d.utility.Vector3dVector(colours[valid])
    o3d.io.write_point_cloud(out_file, cloud)
    print(f"{out_file}: {valid.sum()} points, {len(r.objects)} objects coloured")


if __name__ == "__main__":
    main(*sys.argv[1:4])
