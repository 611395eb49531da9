# The examples in python/examples run on the sample frames and write what they say.
import os
import subprocess
import sys

from conftest import ROOT, SAMPLES

EXAMPLES = ROOT / "python" / "examples"


def run(script, *args):
    return subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)], check=True, capture_output=True,
                          text=True, env=os.environ).stdout


def test_segment_folder_prints_a_row_per_frame():
    out = run("segment_folder.py", SAMPLES)
    assert len(out.strip().splitlines()) == 1 + len(list(SAMPLES.glob("*_depth.png")))


def test_plot_grasps_writes_a_picture(tmp_path):
    out = run("plot_grasps.py", SAMPLES / "clutter_0003_depth.png", SAMPLES / "clutter_0003_camera.json",
              tmp_path / "grasps.png")
    assert (tmp_path / "grasps.png").stat().st_size > 10000 and "objects with a grasp" in out


def test_open3d_cloud_coloured_by_object(tmp_path):
    import open3d as o3d

    run("to_open3d.py", SAMPLES / "tabletop_0000_depth.png", SAMPLES / "tabletop_0000_camera.json", tmp_path / "f.ply")
    cloud = o3d.io.read_point_cloud(str(tmp_path / "f.ply"))
    assert len(cloud.points) > 100000 and cloud.has_colors()
