#!/usr/bin/env python3
"""Plan grasps for a frame and draw the chosen ones on the depth image (matplotlib).

    PYTHONPATH=build/python /usr/bin/python3 python/examples/plot_grasps.py \
        data/samples/clutter_0003_depth.png data/samples/clutter_0003_camera.json grasps.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import tablegrasp as tg  # noqa: E402


def project(camera, T_base_camera, points_base):
    """Pixel (u, v) of base-frame points."""
    T_camera_base = np.linalg.inv(T_base_camera)
    p = (T_camera_base[:3, :3] @ np.asarray(points_base).T).T + T_camera_base[:3, 3]
    return np.stack([camera.fx * p[:, 0] / p[:, 2] + camera.cx, camera.fy * p[:, 1] / p[:, 2] + camera.cy], axis=1)


def main(depth_file, camera_file, out_file):
    camera = tg.Camera.from_file(camera_file)
    depth = tg.read_depth_png(depth_file)
    r = tg.Pipeline().segment(depth, camera)
    plans = tg.GraspPlanner().plan(r)
    fig, ax = plt.subplots(figsize=(8, 6))
    ax.imshow(np.where(depth > 0, depth, np.nan), cmap="viridis")
    ax.contour(r.labels > 0, levels=[0.5], colors="white", linewidths=0.8)
    for plan in plans:
        g = plan.chosen
        obj = next(o for o in r.objects if o.id == plan.object_id)
        (u, v), = project(camera, r.T_base_camera, [obj.centroid])
        if g is None:
            ax.annotate(f"{plan.object_id}: no grasp", (u, v), color="red", fontsize=8)
            continue
        approach = g.pose[:3, 0]  # the gripper's x axis
        ends = project(camera, r.T_base_camera, [g.position - 0.08 * approach, g.position])
        ax.annotate("", xy=ends[1], xytext=ends[0], arrowprops=dict(color="yellow", arrowstyle="->", lw=2))
        ax.annotate(f"{plan.object_id}: {g.type} {g.width_m * 100:.1f} cm", ends[1], color="yellow", fontsize=8)
    ax.set_title(f"{len(r.objects)} objects, {sum(p.chosen is not None for p in plans)} grasps")
    ax.axis("off")
    fig.savefig(out_file, dpi=100, bbox_inches="tight")
    print(f"{out_file}: {sum(p.chosen is not None for p in plans)} of {len(plans)} objects with a grasp")


if __name__ == "__main__":
    main(*sys.argv[1:4])
