"""A real roscore for the node's tests: 127.0.0.1, a free port of its own, a temporary ROS_HOME;
started once per session and stopped at the end. Helpers to run the node, play bags and collect
what the node publishes."""
import os
import signal
import socket
import subprocess
import tempfile
import time
import xmlrpc.client
from pathlib import Path

import pytest

CLI = os.environ.get("TABLEGRASP_CLI", "tablegrasp")
NODE = os.environ.get("TABLEGRASP_NODE", "tablegrasp_node")
ROOT = Path(os.environ.get("TABLEGRASP_ROOT", Path(__file__).resolve().parents[2]))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(process, timeout=10):
    """SIGINT (as Ctrl-C), then SIGKILL if it does not end."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


@pytest.fixture(scope="session")
def roscore():
    home = tempfile.mkdtemp(prefix="tablegrasp_ros_home_")
    port = free_port()
    os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOME=home,
                      ROS_LOG_DIR=os.path.join(home, "log"))
    os.environ.pop("ROS_HOSTNAME", None)
    log = open(os.path.join(home, "roscore.log"), "w")
    core = subprocess.Popen(["roscore", "-p", str(port)], stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    master = xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"])
    deadline = time.time() + 30
    while True:
        try:
            master.getSystemState("/tablegrasp_test")
            master.setParam("/tablegrasp_test", "/use_sim_time", True)  # the bags bring the clock
            break
        except (ConnectionError, OSError):
            if time.time() > deadline or core.poll() is not None:
                stop(core)
                pytest.fail("roscore did not start: " + open(log.name).read()[-2000:])
            time.sleep(0.2)
    import rospy  # after ROS_MASTER_URI is set
    rospy.init_node("tablegrasp_test", anonymous=True, disable_signals=True)
    yield master
    rospy.signal_shutdown("tests done")
    os.killpg(core.pid, signal.SIGINT)
    try:
        core.wait(15)
    except subprocess.TimeoutExpired:
        os.killpg(core.pid, signal.SIGKILL)
        core.wait()


class Node:
    """tablegrasp_node with private parameters `params` (name: value), its output in a log file."""

    def __init__(self, tmp_path, **params):
        self.log_path = tmp_path / "node.log"
        args = [NODE] + [f"_{name}:={value}" for name, value in params.items()]
        self.process = subprocess.Popen(args, stdout=open(self.log_path, "w"), stderr=subprocess.STDOUT)

    def wait_ready(self, timeout=20):
        import rospy
        try:
            rospy.wait_for_service("/tablegrasp/plan_grasps", timeout)
        except rospy.ROSException:
            pytest.fail("the node did not come up: " + self.log())

    def alive(self):
        return self.process.poll() is None

    def stop(self):
        stop(self.process)
        return self.log()

    def log(self):
        return self.log_path.read_text()


class Recorder:
    """Collects the messages of the node's output topics."""

    def __init__(self, topics):
        import rospy
        self.messages = {topic: [] for topic in topics}
        self.subscribers = [rospy.Subscriber(topic, kind, self.messages[topic].append, queue_size=1000)
                            for topic, kind in topics.items()]

    def wait_connected(self, timeout=10):
        deadline = time.time() + timeout
        while any(s.get_num_connections() == 0 for s in self.subscribers):
            if time.time() > deadline:
                pytest.fail("the test could not connect to the node's topics")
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
    """rosbag play in real time with its clock, once the node listens on every topic of the bag."""
    subprocess.run(["rosbag", "play", "-q", "--clock", "--wait-for-subscribers", str(bag)], check=True,
                   timeout=timeout, stdout=subprocess.DEVNULL)


def cli(*args):
    return subprocess.run([CLI, *map(str, args)], check=True, capture_output=True, text=True).stdout
