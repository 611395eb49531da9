"""The node's own cost over the library, live: a generated 640x480 sequence played as a 30 Hz bag
through a real roscore and tablegrasp_node. Prints, per configuration, the frames received,
processed and dropped, and the node's median milliseconds per frame: the library (segmentation and
tracking, planning too with plan_every_frame) and the node's own part (conversion, tf lookups,
filling and publishing the messages).

    PYTHONPATH=build/ros/python /usr/bin/python3 ros/tools/bench_node.py [--frames 150]
"""
import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ros_live import Roscore, cli, replay, statistics  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=150)
    parser.add_argument("--rate", type=float, default=30.0, help="frames per second of the bag")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="tablegrasp_bench_node_"))
    cli("synth", "--sequence", "--count", 1, "--seed", 5, "--out", work, "--set",
        f"synth.sequence.frames={args.frames}")
    bag = work / "sequence.bag"
    cli("to-bag", "--dir", work / "sequence_000", "--out", bag, "--frame-rate", args.rate)
    cloud_bag = work / "cloud.bag"
    cli("to-bag", "--dir", work / "sequence_000", "--out", cloud_bag, "--frame-rate", args.rate, "--cloud")

    from sensor_msgs.msg import Image
    from tablegrasp_msgs.msg import GraspArray, ObjectArray, Table, TrackArray
    from visualization_msgs.msg import MarkerArray
    outputs = {"/tablegrasp/tracks": TrackArray, "/tablegrasp/table": Table, "/tablegrasp/objects": ObjectArray}
    everything = dict(outputs, **{"/tablegrasp/grasps": GraspArray, "/tablegrasp/markers": MarkerArray,
                                  "/tablegrasp/labels": Image})
    configurations = [("depth image: tracks, table, objects", bag, outputs, {}),
                      ("depth image: + grasps every frame, markers, labels", bag, everything,
                       {"plan_every_frame": "true"}),
                      ("organized PointCloud2: tracks, table, objects", cloud_bag, outputs, {"input": "cloud"})]
    with Roscore():
        for name, played, topics, params in configurations:
            _, log, alive = replay(played, work / "node.log", topics, args.frames - 1, **params)
            s, _ = statistics(log)
            dropped = args.frames - int(s["received"])
            print(f"bench ros_node [{name}] 640x480 at {args.rate:g} Hz: {args.frames} frames, received "
                  f"{int(s['received'])}, processed {int(s['processed'])}, skipped {int(s['skipped'])} (the "
                  f"generator's blank frame), dropped {dropped}; median ms: library {s['library_ms']:.2f}, "
                  f"node overhead {s['overhead_cpu_ms']:.3f} CPU, {s['overhead_ms']:.3f} wall (tf {s['tf_ms']:.3f}, conversion {s['conversion_ms']:.3f}, "
                  f"messages {s['messages_ms']:.3f}, publishing {s['publish_ms']:.3f}); alive {alive}")


if __name__ == "__main__":
    main()
