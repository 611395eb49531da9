"""A real roscore for the node's tests, once per session (ros/tools/ros_live.py)."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from ros_live import Roscore  # noqa: E402


@pytest.fixture(scope="session")
def roscore():
    with Roscore() as core:
        yield core
