# Shared fixtures: the repository's sample frames and the CLI built beside the module.
import os
import pathlib

import pytest

ROOT = pathlib.Path(os.environ.get("TABLEGRASP_ROOT", pathlib.Path(__file__).resolve().parents[2]))
SAMPLES = ROOT / "data" / "samples"
CLI = os.environ.get("TABLEGRASP_CLI", str(ROOT / "build" / "apps" / "tablegrasp"))
SAMPLE_NAMES = sorted(p.name[: -len("_depth.png")] for p in SAMPLES.glob("*_depth.png"))


@pytest.fixture(scope="session")
def tg():
    import tablegrasp

    return tablegrasp


def sample(tg, name):
    camera = tg.Camera.from_file(str(SAMPLES / f"{name}_camera.json"))
    depth = tg.read_depth_png(str(SAMPLES / f"{name}_depth.png"))
    return camera, depth
