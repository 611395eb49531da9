# The Python module against the CLI and the core's contracts: same results as `tablegrasp plan`,
# no copy of the input, both depth encodings, every bad input a typed error, the GIL released,
# parameters round-tripping.
import json
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from conftest import CLI, SAMPLES, SAMPLE_NAMES, sample


def cli_plan(name, tmp_path):
    out = tmp_path / f"{name}.json"
    subprocess.run([CLI, "plan", "--depth", str(SAMPLES / f"{name}_depth.png"), "--camera",
                    str(SAMPLES / f"{name}_camera.json"), "--json", str(out)], check=True, capture_output=True)
    return json.loads(out.read_text())


@pytest.mark.parametrize("name", SAMPLE_NAMES)
def test_results_equal_the_cli(tg, name, tmp_path):
    expected = cli_plan(name, tmp_path)
    camera, depth = sample(tg, name)
    r = tg.Pipeline().segment(depth, camera)
    plane = expected["plane"]
    assert r.plane.found == plane["found"]
    if r.plane.found:
        np.testing.assert_array_equal(r.plane.normal, plane["normal"])
        assert r.plane.offset == plane["offset"]
        assert r.plane.height_m == plane["height_m"]
        np.testing.assert_array_equal(r.plane.hull, np.array(plane["hull"]))
        assert r.plane.hull_edge_open == plane["hull_edge_open"]
    assert [o.id for o in r.objects] == [o["id"] for o in expected["objects"]]
    for o, e in zip(r.objects, expected["objects"]):
        assert o.num_points == e["num_points"]
        np.testing.assert_array_equal(o.centroid, e["centroid"])
        np.testing.assert_array_equal(o.extent_m, e["extent_m"])
        assert o.base_m == e["base_m"]
        np.testing.assert_array_equal(o.box_pose[:3, 3], e["box"]["position"])
    assert [(s["reason"], s["num_points"]) for s in r.rejected] == [(e["reason"], e["num_points"])
                                                                     for e in expected["rejected"]]
    for s, e in zip(r.rejected, expected["rejected"]):
        np.testing.assert_array_equal(s["centroid"], e["centroid"])
    assert r.pose_estimated == expected["camera"]["pose_estimated"]
    np.testing.assert_array_equal(r.T_base_camera[:3, 3], expected["camera"]["T_base_camera"]["position"])
    assert r.labels.shape == (camera.height, camera.width)
    for o in r.objects:
        assert (r.labels == o.id).sum() == o.num_points

    plans = tg.GraspPlanner().plan(r)
    grasps = [g for g in expected["grasps"]]
    assert [p.object_id for p in plans] == [e["object"] for e in expected["grasp_planning"]]
    for p, e in zip(plans, expected["grasp_planning"]):
        assert len(p.ranked) == e["num_feasible"]
        assert p.rejected == e["rejected"]
        mine = [g for g in grasps if g["object"] == p.object_id]
        for rank, (g, want) in enumerate(zip(p.ranked, mine)):
            assert want["rank"] == rank
            np.testing.assert_array_equal(g.position, want["position"])
            np.testing.assert_array_equal(g.orientation_wxyz, want["orientation"])
            np.testing.assert_array_equal(g.pre_grasp_position, want["pre_grasp_position"])
            assert g.width_m == want["width"] and g.score == want["score"]
            assert g.type == want["type"] and g.arm == want["arm"]
            assert [w[0] for w in g.waypoints] == [w["name"] for w in want["waypoints"]]
            np.testing.assert_array_equal(g.waypoints[-2][1][:3, 3], want["waypoints"][-2]["position"])
        if p.chosen is None:
            assert p.reason == e["reason"]


def test_the_input_array_is_read_in_place(tg):
    camera, depth = sample(tg, "tabletop_0000")
    r = tg.Pipeline().segment(depth, camera)
    assert r.depth_address == depth.ctypes.data
    metres = (depth * camera.depth_scale_m).astype(np.float32)
    metres.setflags(write=False)  # read-only arrays are fine: nothing is written
    r = tg.Pipeline().segment(metres, camera)
    assert r.depth_address == metres.ctypes.data


def test_float32_and_uint16_agree(tg):
    camera, depth = sample(tg, "clutter_0003")
    a = tg.Pipeline().segment(depth, camera)
    metres = (depth.astype(np.float64) * camera.depth_scale_m).astype(np.float32)
    metres[depth == 0] = np.nan
    b = tg.Pipeline().segment(metres, camera)
    # The uint16 path scales in float (as back-projection does), numpy here in double: the same depths
    # to a float's last bits.
    np.testing.assert_allclose(a.plane.normal, b.plane.normal, atol=1e-6)
    assert abs(a.plane.height_m - b.plane.height_m) < 1e-5
    assert len(a.objects) == len(b.objects)
    assert (a.labels == b.labels).mean() > 0.999


def test_views_cloud_and_labels(tg):
    camera, depth = sample(tg, "tabletop_0000")
    p = tg.Pipeline()
    r = p.segment(depth, camera)
    cloud = p.cloud()
    assert cloud.shape == (camera.height, camera.width, 3) and cloud.dtype == np.float32
    assert np.isnan(cloud[depth == 0]).all() and np.isfinite(cloud[depth > 0]).all()
    o = r.objects[0]
    np.testing.assert_array_equal(o.pixels, r.pixels(o.id))
    rows, cols = o.pixels.T
    np.testing.assert_allclose(cloud[rows, cols].mean(axis=0), o.centroid, atol=1e-5)
    assert r.plane_mask.shape == depth.shape and r.plane_mask.dtype == np.uint8
    assert (r.plane_mask > 0).sum() == r.plane.num_inliers  # objects' feet may be on it too
    with pytest.raises(ValueError):
        r.labels[0, 0] = 7  # read-only


def test_bad_inputs_raise_typed_errors(tg, tmp_path):
    camera, depth = sample(tg, "tabletop_0000")
    p = tg.Pipeline()
    with pytest.raises(ValueError, match="uint16 .* or float32"):
        p.segment(depth.astype(np.float64), camera)
    with pytest.raises(ValueError, match="C-contiguous"):
        p.segment(depth[:, ::2], camera)
    with pytest.raises(ValueError, match="2-D"):
        p.segment(depth[None], camera)
    with pytest.raises(ValueError, match="640x480"):
        p.segment(depth[:240].copy(), camera)
    with pytest.raises(ValueError, match="positive"):
        p.segment(np.zeros((0, 0), np.uint16), camera)
    with pytest.raises(ValueError, match="implausible"):
        p.segment((depth // 100).astype(np.uint16), tg.Camera(640, 480, 525, 525, 319.5, 239.5, depth_scale_m=1e-5))
    r = p.segment(np.zeros_like(depth), camera)  # no depth at all: a result, not an error
    assert not r.plane.found and r.plane.reason and r.objects == []
    with pytest.raises(tg.InvalidArgument):
        tg.Camera(640, 480, float("nan"), 525, 319.5, 239.5)
    with pytest.raises(ValueError, match="camera size 0x480"):
        tg.Camera(0, 480, 525, 525, 319.5, 239.5)
    with pytest.raises(ValueError, match="4x4"):
        tg.Camera(640, 480, 525, 525, 319.5, 239.5, T_base_camera=np.eye(3))
    with pytest.raises(ValueError, match="rotation|rigid"):
        tg.Camera(640, 480, 525, 525, 319.5, 239.5, T_base_camera=2 * np.eye(4))
    with pytest.raises(OSError, match="nope.png"):
        tg.read_depth_png(str(tmp_path / "nope.png"))
    truncated = tmp_path / "truncated.png"
    truncated.write_bytes((SAMPLES / "tabletop_0000_depth.png").read_bytes()[:2000])
    with pytest.raises(tg.IoError):
        tg.read_depth_png(str(truncated))
    with pytest.raises(OSError):
        tg.Camera.from_file(str(tmp_path / "missing.json"))
    with pytest.raises(ValueError, match="support_plane.bogus"):
        tg.Pipeline({"support_plane": {"bogus": 1}})
    with pytest.raises(ValueError, match="inlier_distance_m"):
        tg.Pipeline({"support_plane": {"inlier_distance_m": -0.01}})
    with pytest.raises(ValueError, match="max_tilt_deg"):
        tg.Pipeline({"support_plane": {"max_tilt_deg": "steep"}})
    with pytest.raises(ValueError, match="dict"):
        tg.Pipeline([1, 2])
    with pytest.raises(ValueError, match="cosero, single_arm"):
        tg.GraspPlanner(robot="pr2")
    with pytest.raises(ValueError, match="grasping|cone_opening_deg"):
        tg.GraspPlanner(params={"cone_opening_deg": 500})
    with pytest.raises(ValueError, match="T_prev_curr"):
        tg.Tracker().update(r, T_prev_curr=np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="backwards"):
        tg.Tracker().update(r, dt_s=-1.0)


def test_planning_needs_the_pipelines_current_frame(tg):
    camera, depth = sample(tg, "clutter_0003")
    p = tg.Pipeline()
    first = p.segment(depth, camera)
    g = tg.GraspPlanner()
    one = g.plan(first, object_id=first.objects[0].id)
    assert len(one) == 1 and one[0].object_id == first.objects[0].id
    with pytest.raises(ValueError, match="no such object"):
        g.plan(first, object_id=99)
    p.segment(depth, camera)
    with pytest.raises(ValueError, match="segmented another frame"):
        g.plan(first)


def test_tracker_follows_the_objects(tg):
    camera, depth = sample(tg, "tabletop_0000")
    p = tg.Pipeline()
    t = tg.Tracker()
    r = p.segment(depth, camera)
    t.update(r, camera=camera)
    tracks = t.update(p.segment(depth, camera), T_prev_curr=np.eye(4), dt_s=1 / 30, camera=camera)
    assert sorted(x.object for x in tracks) == sorted(o.id for o in r.objects)
    assert all(x.status == "confirmed" for x in tracks)
    by_object = {o.id: o for o in r.objects}
    for x in tracks:
        np.testing.assert_allclose(x.position, by_object[x.object].box_pose[:3, 3], atol=0.01)


def test_several_surfaces_as_the_cli(tg, tmp_path):
    """support_plane.max_surfaces 2 on a table with a side table: both surfaces in `planes`, each object's
    `surface` as the CLI's; planning an object of the side table plans it on that surface."""
    subprocess.run([CLI, "synth", "--family", "side_table", "--seed", "2026", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    stem = tmp_path / "side_table_0000"
    out = tmp_path / "cli.json"
    subprocess.run([CLI, "segment", "--depth", f"{stem}_depth.png", "--camera", f"{stem}_camera.json", "--json",
                    str(out), "--set", "support_plane.max_surfaces=2"], check=True, capture_output=True)
    expected = json.loads(out.read_text())
    camera = tg.Camera.from_file(f"{stem}_camera.json")
    r = tg.Pipeline({"support_plane": {"max_surfaces": 2}}).segment(tg.read_depth_png(f"{stem}_depth.png"), camera)
    assert len(r.planes) == len(expected["planes"]) == 2
    assert [p.height_m for p in r.planes] == [e["height_m"] for e in expected["planes"]]
    assert r.planes[0].height_m == r.plane.height_m
    assert [o.surface for o in r.objects] == [o["surface"] for o in expected["objects"]]
    side = [o.id for o in r.objects if o.surface == 1]
    assert side
    (plan,) = tg.GraspPlanner().plan(r, object_id=side[0])
    assert plan.object_id == side[0]


def test_params_round_trip(tg):
    defaults = tg.default_params()
    # The core's defaults, as the CLI reports them: every pipeline section, value for value.
    cli_defaults = json.loads(subprocess.run([CLI, "params", "--dump-params"], capture_output=True, text=True,
                                             check=True).stdout)
    assert defaults and defaults == {k: cli_defaults[k] for k in defaults}
    p = tg.Pipeline({"support_plane": {"max_tilt_deg": 15.0}, "objects": {"min_points": 12}})
    params = p.params()
    assert params["support_plane"]["max_tilt_deg"] == 15.0 and params["objects"]["min_points"] == 12
    assert tg.Pipeline(params).params() == params
    assert params["normals"] == defaults["normals"]
    g = tg.GraspPlanner(robot="single_arm", params={"side_bias": 2.0})
    assert g.robot == "single_arm" and g.params()["grasping"]["side_bias"] == 2.0
    assert tg.GraspPlanner(robot=g.params()["robot"]).params()["robot"] == g.params()["robot"]


def test_the_gil_is_released(tg):
    # With a switch interval far longer than the loop, a thread holding the GIL keeps it through
    # the loop: the other thread runs only while segment() or plan() has released it in C++.
    camera, depth = sample(tg, "clutter_0003")
    pipeline, planner = tg.Pipeline(), tg.GraspPlanner()
    planner.plan(pipeline.segment(depth, camera))  # warm
    ticks, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.0002)  # releases the GIL: the main thread gets it back at once

    interval = sys.getswitchinterval()
    sys.setswitchinterval(10.0)
    counter = threading.Thread(target=count)
    try:
        counter.start()
        while ticks[0] == 0:
            time.sleep(0.001)
        seen = {}
        for name, call in [("segment", lambda: pipeline.segment(depth, camera)),
                           ("plan", lambda: planner.plan(result))]:
            result = pipeline.segment(depth, camera)
            before = ticks[0]
            for _ in range(20):
                call()
            seen[name] = ticks[0] - before
    finally:
        stop.set()
        counter.join()
        sys.setswitchinterval(interval)
    assert all(n > 0 for n in seen.values()), f"the other thread ran {seen} times during the calls"


def test_docstrings(tg):
    assert "C-contiguous" in tg.Pipeline.segment.__doc__
    for name in ["Camera", "Pipeline", "GraspPlanner", "Tracker", "read_depth_png", "default_params"]:
        assert getattr(tg, name).__doc__


def test_a_frame_segmented_elsewhere_plans_like_the_pipelines(tg):
    camera, depth = sample(tg, "clutter_0003")
    p = tg.Pipeline()
    r = p.segment(depth, camera)
    frame = tg.Frame(p.cloud(), r.labels, r.plane.normal, r.plane.offset, r.plane.height_m)
    assert [o.id for o in frame.objects] == [o.id for o in r.objects]
    mine, theirs = tg.GraspPlanner().plan(frame), tg.GraspPlanner().plan(r)
    for a, b in zip(mine, theirs):
        assert (a.chosen is None) == (b.chosen is None)
        if a.chosen is not None:
            np.testing.assert_allclose(a.chosen.position, b.chosen.position, atol=1e-9)
    with pytest.raises(ValueError, match="HxWx3"):
        tg.Frame(depth, r.labels, r.plane.normal, r.plane.offset)
    with pytest.raises(ValueError, match="pointing up"):
        tg.Frame(p.cloud(), r.labels, [1.0, 0.0, 0.0], 0.0)
