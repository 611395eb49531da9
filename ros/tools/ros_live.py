"""Running tablegrasp_node for real, for the tests, the demo and the benchmark: a roscore on
127.0.0.1 with a free port of its own and a temporary ROS_HOME, the node, bags played with their
clock, and the node's output topics collected. Everything started here is stopped here."""
import os
import signal
import socket
import subprocess
import tempfile
import time
import xmlrpc.client
from pathlib import Path

ROOT = Path(os.environ.get("TABLEGRASP_ROOT", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("TABLEGRASP_CLI", str(ROOT / "build" / "apps" / "tablegrasp"))
NODE = os.environ.get("TABLEGRASP_NODE", str(ROOT / "build" / "ros" / "tablegrasp_node"))


def stop(process, timeout=10):
    """SIGINT (as Ctrl-C), then SIGKILL if it does not end."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


class Roscore:
    """roscore for this process (and the processes it starts): sets ROS_MASTER_URI and friends,
    /use_sim_time (the bags bring the clock), and makes this process a rospy node."""

    def __init__(self, timeout=30):
        self.home = tempfile.mkdtemp(prefix="tablegrasp_ros_home_")
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOME=self.home,
                          ROS_LOG_DIR=os.path.join(self.home, "log"))
        os.environ.pop("ROS_HOSTNAME", None)
        self.log = os.path.join(self.home, "roscore.log")
        self.process = subprocess.Popen(["roscore", "-p", str(port)], stdout=open(self.log, "w"),
                                        stderr=subprocess.STDOUT, start_new_session=True)
        master = xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"])
        deadline = time.time() + timeout
        while True:
            try:
                master.getSystemState("/tablegrasp_live")
                master.setParam("/tablegrasp_live", "/use_sim_time", True)
                break
            except (ConnectionError, OSError):
                if time.time() > deadline or self.process.poll() is not None:
                    self.stop()
                    raise RuntimeError("roscore did not start: " + Path(self.log).read_text()[-2000:])
                time.sleep(0.2)
        import rospy  # after ROS_MASTER_URI is set
        rospy.init_node("tablegrasp_live", anonymous=True, disable_signals=True)

    def stop(self):
        try:
            import rospy
            rospy.signal_shutdown("done")
        except ImportError:
            pass
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGINT)
            try:
                self.process.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()

    def __enter__(self):
        return self

    def __exit__(self, *_):
        self.stop()


def clear_node_params():
    """Private parameters given as _name:=value stay on the server after a node ends: start clean."""
    master = xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"])
    if master.hasParam("/tablegrasp_live", "/tablegrasp")[2]:
        master.deleteParam("/tablegrasp_live", "/tablegrasp")


class Node:
    """tablegrasp_node with private parameters `params` (name: value), its output in `log_path`."""

    def __init__(self, log_path, **params):
        self.log_path = Path(log_path)
        clear_node_params()
        args = [NODE] + [f"_{name}:={value}" for name, value in params.items()]
        self.process = subprocess.Popen(args, stdout=open(self.log_path, "w"), stderr=subprocess.STDOUT)

    def wait_ready(self, timeout=20):
        import rospy
        try:
            rospy.wait_for_service("/tablegrasp/plan_grasps", timeout)
        except rospy.ROSException:
            raise RuntimeError("the node did not come up: " + self.log())

    def alive(self):
        return self.process.poll() is None

    def stop(self):
        stop(self.process)
        return self.log()

    def log(self):
        return self.log_path.read_text()


class Recorder:
    """Collects the messages of topics ({name: message class})."""

    def __init__(self, topics):
        import rospy
        self.messages = {topic: [] for topic in topics}
        self.subscribers = [rospy.Subscriber(topic, kind, self.messages[topic].append, queue_size=1000)
                            for topic, kind in topics.items()]

    def wait_connected(self, timeout=10):
        deadline = time.time() + timeout
        while any(s.get_num_connections() == 0 for s in self.subscribers):
            if time.time() > deadline:
                raise RuntimeError("could not connect to the node's topics")
            time.sleep(0.05)

    def wait_count(self, topic, count, timeout=20):
        """Until `count` messages came on `topic`, or nothing new for `timeout` seconds."""
        last, changed = -1, time.time()
        while len(self.messages[topic]) < count and time.time() - changed < timeout:
            if len(self.messages[topic]) != last:
                last, changed = len(self.messages[topic]), time.time()
            time.sleep(0.05)
        return self.messages[topic]

    def close(self):
        for s in self.subscribers:
            s.unregister()


def play(bag, timeout=120):
    """rosbag play in real time with its clock, once every topic of the bag has a subscriber."""
    subprocess.run(["rosbag", "play", "-q", "--clock", "--wait-for-subscribers", str(bag)], check=True,
                   timeout=timeout, stdout=subprocess.DEVNULL)


def cli(*args):
    """The tablegrasp command; its standard output."""
    return subprocess.run([CLI, *map(str, args)], check=True, capture_output=True, text=True).stdout


def replay(bag, log_path, topics, expected_frames, **params):
    """Starts the node, plays `bag` through it, collects `topics` until `expected_frames` messages
    came on the first; returns (messages per topic, the node's log, whether it was alive at the end)."""
    node = Node(log_path, **params)
    recorder = Recorder(topics)
    try:
        node.wait_ready()
        recorder.wait_connected()
        play(bag)
        recorder.wait_count(next(iter(topics)), expected_frames)
        alive = node.alive()
    finally:
        log = node.stop()
        recorder.close()
    return recorder.messages, log, alive


def statistics(log):
    """The node's closing statistics line, parsed: counts and median milliseconds."""
    import re
    line = next(l for l in log.splitlines() if l.startswith("tablegrasp_node: frames"))
    numbers = [float(x) for x in re.findall(r"[-+]?\d*\.?\d+(?:e[-+]?\d+)?", line)]
    keys = ["received", "processed", "skipped", "library_ms", "overhead_cpu_ms", "overhead_ms", "tf_ms",
            "conversion_ms", "messages_ms", "publish_ms"]
    return dict(zip(keys, numbers)), line
