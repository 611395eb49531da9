"""Plays a bag through tablegrasp_node on a roscore of its own and prints what the node publishes:
per frame the table and the tracks, then the grasps the ~plan_grasps service plans on the last
frame, and the node's own figures. Used by scripts/ros-demo.

    PYTHONPATH=build/ros/python /usr/bin/python3 ros/tools/replay.py BAG [name:=value ...]

name:=value pairs are the node's private parameters (robot:=single_arm, support_plane/max_tilt_deg:=15).
"""
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ros_live import Node, Recorder, Roscore, play, statistics  # noqa: E402


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(sys.argv) >= 2 else 2
    bag = Path(sys.argv[1])
    if not bag.is_file():
        print(f"replay.py: error: {bag}: no such bag", file=sys.stderr)
        return 2
    params = dict(p.split(":=", 1) for p in sys.argv[2:])
    import rosbag
    with rosbag.Bag(str(bag)) as b:
        topics = b.get_type_and_topic_info().topics
        frames = max((t.message_count for name, t in topics.items() if name != "/tf"), default=0)

    with Roscore():
        import rospy
        from tablegrasp_msgs.msg import Table, TrackArray
        from tablegrasp_msgs.srv import PlanGrasps
        node = Node(Path(tempfile.mkdtemp(prefix="tablegrasp_replay_")) / "node.log", **params)
        recorder = Recorder({"/tablegrasp/tracks": TrackArray, "/tablegrasp/table": Table})
        try:
            node.wait_ready()
            recorder.wait_connected()
            play(bag)
            recorder.wait_count("/tablegrasp/tracks", frames, timeout=5)
            grasps = rospy.ServiceProxy("/tablegrasp/plan_grasps", PlanGrasps)(-1)
        finally:
            log = node.stop()
            recorder.close()

    start = None
    for table, tracks in zip(recorder.messages["/tablegrasp/table"], recorder.messages["/tablegrasp/tracks"]):
        t = table.header.stamp.to_sec()
        start = t if start is None else start
        surface = f"table at {table.height_m:.3f} m" if table.found else f"no table ({table.reason})"
        shown = [f"{k.id}:{k.status[:4]}({k.position.x:.2f},{k.position.y:.2f},{k.position.z:.2f})"
                 for k in tracks.tracks if k.status != "tentative"]
        print(f"t {t - start:6.2f} s  {surface}; tracks {' '.join(shown) or 'none'}")
    print(f"grasps on the last frame ({'planned' if grasps.success else grasps.message}):")
    for o in grasps.grasps.objects:
        if o.grasps:
            g = o.grasps[0]
            print(f"  object {o.object_id} (track {o.track_id}): {g.type} grasp, {g.arm} arm, width "
                  f"{g.width_m:.3f} m, score {g.score:.2f}, at ({g.pose.position.x:.3f}, {g.pose.position.y:.3f}, "
                  f"{g.pose.position.z:.3f}); {len(o.grasps)} feasible")
        else:
            print(f"  object {o.object_id} (track {o.track_id}): no grasp: {o.reason}")
    print(statistics(log)[1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
