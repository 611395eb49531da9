"""tablegrasp_node against a real roscore: replayed bags of generated sequences give the CLI's
segmentation, tracks and grasps; corrupt messages are skipped with the node alive."""
import json
import math
import subprocess
import time
from copy import deepcopy
from pathlib import Path

import numpy
import pytest
import rosbag
import rospy
import yaml
from sensor_msgs.msg import CameraInfo, Image
from tablegrasp_msgs.msg import GraspArray, ObjectArray, Table, TrackArray
from tablegrasp_msgs.srv import PlanGrasps
from visualization_msgs.msg import MarkerArray

from ros_live import NODE, ROOT, Node, Recorder, clear_node_params, cli, play, replay, stop

TOPICS = {"/tablegrasp/tracks": TrackArray, "/tablegrasp/table": Table, "/tablegrasp/objects": ObjectArray}
FRAMES = 24  # frame 8 is the generator's blank frame (no depth at all)
TOL = 1e-6


def close(a, b, tol=TOL):
    return all(math.isclose(x, y, abs_tol=tol) for x, y in zip(a, b)) and len(a) == len(b)


def xyz(p):
    return [p.x, p.y, p.z]


@pytest.fixture(scope="module")
def sequence(tmp_path_factory):
    out = tmp_path_factory.mktemp("sequence")
    cli("synth", "--sequence", "--count", 1, "--seed", 11, "--out", out, "--set", f"synth.sequence.frames={FRAMES}")
    folder = out / "sequence_000"
    bag = out / "sequence.bag"
    cli("to-bag", "--dir", folder, "--out", bag)
    cli("to-bag", "--dir", folder, "--out", out / "cloud.bag", "--cloud")
    return folder, bag


def run_node(tmp_path, bag, expected_frames, **params):
    return replay(bag, tmp_path / "node.log", TOPICS, expected_frames, **params)


def good_frames(folder):
    """Indices of the frames with depth, and their times."""
    entries = json.loads((folder / "sequence.json").read_text())["frames"]
    frames = []
    for k, e in enumerate(entries):
        info = cli("info", "--depth", folder / e["depth"], "--camera", folder / e["camera"])
        if "valid pixels:  0 of" not in info:
            frames.append((k, e))
    return frames


def check_segmentation(table, objects, expected):
    assert table.found == expected["plane"]["found"]
    assert math.isclose(table.height_m, expected["plane"]["height_m"], abs_tol=TOL)
    assert close(xyz(table.normal), expected["plane"]["normal"])
    assert len(table.hull) == len(expected["plane"]["hull"])
    for p, q in zip(table.hull, expected["plane"]["hull"]):
        assert close(xyz(p), q)
    assert [o.id for o in objects.objects] == [o["id"] for o in expected["objects"]]
    for o, e in zip(objects.objects, expected["objects"]):
        assert o.num_points == e["num_points"]
        assert close(xyz(o.centroid), e["centroid"])
        assert close(xyz(o.size), e["extent_m"])
        assert close(xyz(o.pose.position), e["box"]["position"])
        assert math.isclose(o.height_m, e["height_m"], abs_tol=1e-5)  # float32 in the message
        assert math.isclose(o.base_m, e["base_m"], abs_tol=1e-5)
        assert o.surface == e["surface"]
    assert [s.num_inliers for s in objects.surfaces] == [e["num_inliers"] for e in expected["planes"]]
    for s, e in zip(objects.surfaces, expected["planes"]):
        assert math.isclose(s.height_m, e["height_m"], abs_tol=TOL)
    assert [(r.reason, r.num_points) for r in objects.rejected] == [
        (e["reason"], e["num_points"]) for e in expected["rejected"]]
    for r, e in zip(objects.rejected, expected["rejected"]):
        assert close(xyz(r.centroid), e["centroid"])


def test_replayed_sequence_equals_cli(roscore, sequence, tmp_path):
    folder, bag = sequence
    frames = good_frames(folder)
    assert len(frames) == FRAMES - 1  # the blank frame is skipped, like the CLI does
    messages, log, alive = run_node(tmp_path, bag, len(frames))
    assert alive, log
    tracks, tables, objects = (messages[t] for t in TOPICS)
    assert len(tables) == len(objects) == len(tracks) == len(frames), log
    assert "processed 23, skipped 1" in log

    track_dir = tmp_path / "tracks"
    cli("track", "--dir", folder, "--out", track_dir)
    start = tables[0].header.stamp.to_sec()
    for (k, entry), table, objs, trks in zip(frames, tables, objects, tracks):
        assert table.header.stamp == objs.header.stamp == trks.header.stamp
        assert table.header.frame_id == "base_link"
        assert math.isclose(table.header.stamp.to_sec() - start, entry["time_s"] - frames[0][1]["time_s"], abs_tol=1e-6)
        segment = tmp_path / f"segment_{k:03d}.json"
        cli("segment", "--depth", folder / entry["depth"], "--camera", folder / entry["camera"], "--json", segment)
        check_segmentation(table, objs, json.loads(segment.read_text()))

        expected = json.loads((track_dir / f"frame_{k:03d}.json").read_text())["tracks"]
        reported = [t for t in trks.tracks if t.status != "tentative"]
        assert [t.id for t in reported] == [t["id"] for t in expected], f"frame {k}: {trks.tracks} vs {expected}"
        for t, e in zip(reported, expected):
            assert t.status == e["status"]
            assert t.object == (-1 if e["object"] is None else e["object"])
            assert close(xyz(t.position), e["position"]), f"frame {k} track {t.id}"
            assert close(xyz(t.velocity), e["velocity"])
        by_object = {t.object: t.id for t in trks.tracks if t.object >= 0}
        assert [o.track_id for o in objs.objects] == [by_object.get(o.id, -1) for o in objs.objects]


def replay_generated(tmp_path, family, seed, frames, cli_set=(), **params):
    """A generated sequence of `family` replayed through the node (with `params`): per frame the
    node's table and objects, checked against `tablegrasp segment` (with `cli_set`)."""
    out = tmp_path / family
    cli("synth", "--sequence", "--family", family, "--count", 1, "--seed", seed, "--out", out,
        "--set", f"synth.sequence.frames={frames}", "--set", "synth.sequence.blank_frame=false")
    folder, bag = out / "sequence_000", out / f"{family}.bag"
    cli("to-bag", "--dir", folder, "--out", bag)
    good = good_frames(folder)
    messages, log, alive = run_node(tmp_path, bag, len(good), **params)
    assert alive, log
    tables, objects = messages["/tablegrasp/table"], messages["/tablegrasp/objects"]
    assert len(objects) == len(good), log
    for (k, entry), table, objs in zip(good, tables, objects):
        segment = tmp_path / f"segment_{k:03d}.json"
        sets = [arg for s in cli_set for arg in ("--set", s)]
        cli("segment", "--depth", folder / entry["depth"], "--camera", folder / entry["camera"], "--json", segment,
            *sets)
        check_segmentation(table, objs, json.loads(segment.read_text()))
    return objects


def test_walls_are_published_as_rejected(roscore, tmp_path):
    """A desk against a wall: the wall is no object; the node publishes it in `rejected`, with the
    CLI's reason, points and centroid."""
    objects = replay_generated(tmp_path, "against_wall", 3, 6)
    assert any(objs.rejected for objs in objects)


def test_side_table_is_a_second_surface(roscore, tmp_path):
    """With support_plane.max_surfaces 2, a side table beside the table is a second surface: the node
    publishes it in `surfaces`, and the objects on it with `surface` 1, as the CLI finds them."""
    objects = replay_generated(tmp_path, "side_table", 5, 4, cli_set=["support_plane.max_surfaces=2"],
                               **{"support_plane/max_surfaces": 2})
    assert all(len(objs.surfaces) == 2 for objs in objects)
    assert any(o.surface == 1 for objs in objects for o in objs.objects)


def test_organized_cloud_input(roscore, sequence, tmp_path):
    """~input: cloud, from the same frames as organized PointCloud2s: the segmentation of the depth images."""
    folder, bag = sequence
    frames = good_frames(folder)
    messages, log, alive = run_node(tmp_path, bag.parent / "cloud.bag", len(frames), input="cloud")
    assert alive, log
    objects = messages["/tablegrasp/objects"]
    assert len(objects) == len(frames), log
    for (k, entry), objs in list(zip(frames, objects))[::4]:
        segment = tmp_path / f"segment_{k:03d}.json"
        cli("segment", "--depth", folder / entry["depth"], "--camera", folder / entry["camera"], "--json", segment)
        expected = json.loads(segment.read_text())["objects"]
        assert [o.num_points for o in objs.objects] == [e["num_points"] for e in expected], f"frame {k}"
        for o, e in zip(objs.objects, expected):
            assert close(xyz(o.centroid), e["centroid"], 1e-4)


def corrupt_copies(good_image, good_info):
    """(why, image, camera_info) triples that the node must refuse."""
    copy = deepcopy
    variants = []
    image, info = copy(good_image), copy(good_info)
    image.encoding = "rgb8"
    variants.append(("encoding", image, info))
    image, info = copy(good_image), copy(good_info)
    info.width, info.height = good_info.width // 2, good_info.height // 2
    variants.append(("size", image, info))
    image, info = copy(good_image), copy(good_info)
    info.K = [float("nan")] * 9
    variants.append(("nan camera_info", image, info))
    image, info = copy(good_image), copy(good_info)
    image.data = bytes(len(good_image.data))
    variants.append(("all invalid", image, info))
    image, info = copy(good_image), copy(good_info)
    image.data = good_image.data[: len(good_image.data) // 3]
    variants.append(("truncated", image, info))
    image, info = copy(good_image), copy(good_info)
    image.header.frame_id = info.header.frame_id = "nowhere"
    variants.append(("missing tf", image, info))
    return variants


def test_corrupt_messages_are_skipped(roscore, sequence, tmp_path):
    folder, bag = sequence
    frames = good_frames(folder)
    mixed = tmp_path / "mixed.bag"
    with rosbag.Bag(str(bag)) as source, rosbag.Bag(str(mixed), "w") as out:
        by_stamp = {}
        for topic, message, t in source.read_messages():
            out.write(topic, message, t)
            if topic != "/tf":
                by_stamp.setdefault(message.header.stamp, {})[topic] = message
        stamps = sorted(by_stamp)
        corrupt = 0
        for i in (0, 6, 12):  # three rounds of every kind, each alone between two good frames
            pair = by_stamp[stamps[i]]
            for k, (why, image, info) in enumerate(corrupt_copies(pair["/camera/depth/image_raw"],
                                                                   pair["/camera/depth/camera_info"])):
                stamp = stamps[i + k] + rospy.Duration(0.05)
                image.header.stamp = info.header.stamp = stamp
                out.write("/camera/depth/camera_info", info, stamp)
                out.write("/camera/depth/image_raw", image, stamp)
                corrupt += 1
    messages, log, alive = run_node(tmp_path, mixed, len(frames))
    assert alive, log
    assert len(messages["/tablegrasp/table"]) == len(frames), log
    assert f"processed {len(frames)}, skipped {corrupt + 1}" in log, log  # + the generator's blank frame
    for problem in ("encoding 'rgb8'", "camera_info says", "camera_info: camera.fx = nan", "no valid pixel", "too few",
                    "no transform base_link <- nowhere"):
        assert problem in log, problem
    # The skipped frames left the tracker alone: the tracks are those of the clean bag.
    track_dir = tmp_path / "tracks"
    cli("track", "--dir", folder, "--out", track_dir)
    for (k, _), trks in zip(frames, messages["/tablegrasp/tracks"]):
        expected = json.loads((track_dir / f"frame_{k:03d}.json").read_text())["tracks"]
        assert [t.id for t in trks.tracks if t.status != "tentative"] == [t["id"] for t in expected]


def test_service_returns_the_cli_plan(roscore, tmp_path):
    folder, bag = one_frame_bag(tmp_path, "clutter_0000")
    node = Node(tmp_path / "node.log")
    recorder = Recorder(dict(TOPICS, **{"/tablegrasp/grasps": GraspArray}))
    try:
        node.wait_ready()
        recorder.wait_connected()
        play(bag)
        tracks = recorder.wait_count("/tablegrasp/tracks", 1)
        assert len(tracks) == 1
        plan = rospy.ServiceProxy("/tablegrasp/plan_grasps", PlanGrasps)
        every = plan(-1)
        one_track = tracks[0].tracks[0]
        one = plan(one_track.id)
        missing = plan(9999)
        published = recorder.wait_count("/tablegrasp/grasps", 2, timeout=5)  # the answers, on ~grasps too
        assert [len(g.objects) for g in published] == [len(every.grasps.objects), 1]
        assert node.alive()
    finally:
        log = node.stop()
        recorder.close()
    assert every.success, every.message + log
    expected_file = tmp_path / "plan.json"
    cli("plan", "--depth", folder / "depth.png", "--camera", folder / "camera.json", "--json", expected_file)
    expected = json.loads(expected_file.read_text())
    ranked = {}  # object -> its feasible grasps, best first
    for g in sorted(expected["grasps"], key=lambda g: g["rank"]):
        ranked.setdefault(g["object"], []).append(g)
    assert [o.object_id for o in every.grasps.objects] == [p["object"] for p in expected["grasp_planning"]]
    for o in every.grasps.objects:
        e = ranked.get(o.object_id, [])
        assert len(o.grasps) == len(e), f"object {o.object_id}"
        for g, ge in zip(o.grasps, e):
            assert close(xyz(g.pose.position), ge["position"])
            assert close(xyz(g.pre_grasp.position), ge["pre_grasp_position"])
            assert [w.name for w in g.waypoints] == [w["name"] for w in ge["waypoints"]]
            assert math.isclose(g.width_m, ge["width"], abs_tol=TOL)
            assert math.isclose(g.score, ge["score"], abs_tol=TOL)
            assert g.type == ge["type"] and g.arm == ge["arm"]
        assert bool(o.grasps) == (not o.reason)
    assert any(o.grasps for o in every.grasps.objects)
    assert one.success and [o.object_id for o in one.grasps.objects] == [one_track.object]
    assert not missing.success and "no track 9999" in missing.message


def one_frame_bag(tmp_path, sample, strip_pose=False):
    """A sample frame as a one-frame sequence and its bag; without the camera pose when asked."""
    folder = tmp_path / "one_frame"
    folder.mkdir()
    source = ROOT / "data" / "samples"
    (folder / "depth.png").write_bytes((source / f"{sample}_depth.png").read_bytes())
    camera = json.loads((source / f"{sample}_camera.json").read_text())
    if strip_pose:
        camera.pop("T_base_camera")
    (folder / "camera.json").write_text(json.dumps(camera))
    (folder / "sequence.json").write_text(json.dumps({"frames": [{"depth": "depth.png", "camera": "camera.json",
                                                                  "time_s": 0.0}]}))
    bag = tmp_path / "one.bag"
    cli("to-bag", "--dir", folder, "--out", bag)
    return folder, bag


def test_without_camera_pose_it_is_estimated_rviz_gets_markers_and_labels(roscore, tmp_path):
    folder, plain = one_frame_bag(tmp_path, "tabletop_0000", strip_pose=True)
    bag = tmp_path / "distorted.bag"  # a camera_info with lens distortion: warned about, K used
    with rosbag.Bag(str(plain)) as source, rosbag.Bag(str(bag), "w") as out:
        for topic, message, t in source.read_messages():
            if topic == "/camera/depth/camera_info":
                message.D = [0.05, 0.0, 0.0, 0.0, 0.0]
            out.write(topic, message, t)
    topics = dict(TOPICS, **{"/tablegrasp/markers": MarkerArray, "/tablegrasp/labels": Image})
    messages, log, alive = replay(bag, tmp_path / "node.log", topics, 1, plan_every_frame="true")
    assert alive and "the camera pose is estimated from the scene" in log, log
    assert "has lens distortion" in log
    assert "the tracker assumes the robot stands still" in log  # no odom frame in this bag
    segment = tmp_path / "segment.json"
    cli("segment", "--depth", folder / "depth.png", "--camera", folder / "camera.json", "--json", segment)
    expected = json.loads(segment.read_text())
    assert expected["camera"]["pose_estimated"]
    check_segmentation(messages["/tablegrasp/table"][0], messages["/tablegrasp/objects"][0], expected)
    markers = messages["/tablegrasp/markers"][0].markers
    assert markers[0].action == markers[0].DELETEALL
    namespaces = {m.ns for m in markers[1:]}
    assert {"table", "objects", "track_ids", "grasps"} <= namespaces, namespaces
    assert sum(m.ns == "objects" for m in markers) == len(expected["objects"])
    labels = messages["/tablegrasp/labels"][0]
    assert (labels.encoding, labels.width, labels.height) == ("mono16", 640, 480)
    values = numpy.frombuffer(labels.data, dtype=numpy.uint16)
    assert set(numpy.unique(values)) == {0} | {o["id"] for o in expected["objects"]}


def test_images_without_camera_info_are_reported(roscore, tmp_path):
    _, bag = one_frame_bag(tmp_path, "tabletop_0000")
    images_only = tmp_path / "images_only.bag"
    with rosbag.Bag(str(bag)) as source, rosbag.Bag(str(images_only), "w") as out:
        for topic, message, t in source.read_messages():
            if topic != "/camera/depth/camera_info":
                out.write(topic, message, t)
    node = Node(tmp_path / "node.log")
    try:
        node.wait_ready()
        play(images_only)
        deadline = time.time() + 15
        while "none with a camera_info of the same stamp" not in node.log() and time.time() < deadline:
            time.sleep(0.2)
        assert node.alive()
    finally:
        log = node.stop()
    assert "1 images on /camera/depth/image_raw but none with a camera_info of the same stamp" in log, log


def test_bad_parameter_stops_the_node_with_its_name(roscore, tmp_path):
    clear_node_params()
    result = subprocess.run([NODE, "_support_plane/max_tilt_deg:=-5"], capture_output=True, text=True, timeout=30)
    assert result.returncode == 2
    assert "support_plane.max_tilt_deg" in result.stdout + result.stderr
    result = subprocess.run([NODE, "_support_plane/max_tilt_dge:=5"], capture_output=True, text=True, timeout=30)
    assert result.returncode == 2 and "unknown parameter 'support_plane.max_tilt_dge'" in result.stdout + result.stderr
    clear_node_params()


def test_roslaunch_starts_the_node_with_the_parameter_file(roscore, tmp_path):
    """source build/ros/devel/setup.bash; roslaunch tablegrasp tablegrasp.launch: found by name."""
    clear_node_params()
    setup = Path(NODE).parent / "devel" / "setup.bash"
    env = dict(line.split("=", 1) for line in subprocess.run(
        ["bash", "-c", f"source {setup} && env -0"], capture_output=True, text=True, check=True).stdout.split("\0")
        if "=" in line)
    log = open(tmp_path / "roslaunch.log", "w")
    launch = subprocess.Popen(["roslaunch", "tablegrasp", "tablegrasp.launch", "robot:=single_arm"], env=env,
                              stdout=log, stderr=subprocess.STDOUT)
    try:
        rospy.wait_for_service("/tablegrasp/plan_grasps", 30)
        # Every section of config/tablegrasp.yaml (the library's defaults) is on the server as written.
        loaded = yaml.safe_load((ROOT / "ros" / "config" / "tablegrasp.yaml").read_text())
        for section in ("normals", "support_plane", "objects", "tracker", "grasping"):
            assert rospy.get_param(f"/tablegrasp/{section}") == loaded[section], section
        assert rospy.get_param("/tablegrasp/robot") == "single_arm"
    finally:
        stop(launch, 20)
        clear_node_params()
    assert "tablegrasp_node: frames received 0" in (tmp_path / "roslaunch.log").read_text()


def test_default_parameter_file_is_generated_from_the_library():
    generated = subprocess.run([NODE, "--print-params"], capture_output=True, text=True, check=True).stdout
    assert (ROOT / "ros" / "config" / "tablegrasp.yaml").read_text() == generated, \
        "regenerate: tablegrasp_node --print-params > ros/config/tablegrasp.yaml"
