# SPDX-License-Identifier: BSD-3-Clause
"""Tests of the tools' reading of the LCM messages (tools/dmpfield_tools/messages.py), one ctest
test per test function (tests/messages/tests.cmake):

  test_obstacle_solids: obstacle-send publishes a box, a capsule, a plane and a sphere into an LCM
                        log (LCM's file:// provider); each OBSTACLES message decodes with the
                        generated Python types and solid_of_message() (the tools' one reader of
                        the shape fields, dmpfield_tools.plot.shapes) gives the solid asked for:
                        the rotation of --rpy (computed here from its definition), the capsule's
                        ends, the plane's normalised normal, the fields a shape does not use zero.

Environment (tests/messages/tests.cmake): DMPFIELD_ROOT the repository, DMPFIELD_BIN the build's
bin/ (obstacle-send), DMPFIELD_BUILD the build (python/ holds the LCM types). Skipped when the
repository's .venv is missing.
"""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(os.environ.get("DMPFIELD_ROOT") or Path(__file__).resolve().parents[2])
BIN = Path(os.environ.get("DMPFIELD_BIN") or ROOT / "build" / "bin")
PYTHON = ROOT / ".venv" / "bin" / "python"
# This checkout's tools (the .venv may hold another checkout's dmpfield_tools).
sys.path.insert(0, str(ROOT / "tools"))

pytestmark = pytest.mark.skipif(
    not PYTHON.is_file(), reason=f"{PYTHON} is missing (tools/setup creates the .venv)"
)


def sent(tmp_path: Path, *args: str) -> object:
    """The one obstacle_t entry obstacle-send with args publishes, decoded from its LCM log."""
    import lcm

    from dmpfield_tools.messages import lcm_types

    log_path = tmp_path / f"sent_{len(list(tmp_path.iterdir()))}.lcmlog"
    run = subprocess.run(
        [str(BIN / "obstacle-send"), *args, "--lcm-url", f"file://{log_path}?mode=w"],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert run.returncode == 0, run.stderr
    events = list(lcm.EventLog(str(log_path), "r"))
    assert len(events) == 1
    assert events[0].channel == "OBSTACLES"
    message = lcm_types().obstacles_t.decode(events[0].data)
    assert message.num_obstacles == 1
    return message.obstacles[0]


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll): the fixed-axes x, y, z rotation of URDF's rpy."""

    def about(axis: int, angle: float) -> np.ndarray:
        c, s = math.cos(angle), math.sin(angle)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        m = np.eye(3)
        m[i, i] = m[j, j] = c
        m[i, j], m[j, i] = -s, s
        return m

    return about(2, yaw) @ about(1, pitch) @ about(0, roll)


def test_obstacle_solids(tmp_path: Path) -> None:
    from dmpfield_tools.messages import shape_name
    from dmpfield_tools.plot.shapes import solid_of_message

    box = solid_of_message(
        sent(
            tmp_path,
            "--id",
            "1",
            "--position",
            "0.6,0.1,0.3",
            "--shape",
            "box",
            "--half-extents",
            "0.1,0.2,0.05",
            "--rpy",
            "0.3,-0.2,1.1",
        )
    )
    assert box.kind == "box"
    np.testing.assert_allclose(box.rotation, rpy_matrix(0.3, -0.2, 1.1), atol=1e-12)
    np.testing.assert_allclose(box.half_extents, [0.1, 0.2, 0.05])
    assert box.radius == 0.0 and box.half_length == 0.0
    # Each corner is |half_extents| from the centre.
    corners = box.core_points()
    np.testing.assert_allclose(
        np.linalg.norm(corners - box.centre, axis=1), np.linalg.norm([0.1, 0.2, 0.05]), atol=1e-12
    )

    capsule = solid_of_message(
        sent(
            tmp_path,
            "--id",
            "2",
            "--position",
            "0.4,-0.3,0.5",
            "--shape",
            "capsule",
            "--radius",
            "0.04",
            "--half-length",
            "0.15",
            "--rpy",
            "0.5,0,0",
        )
    )
    assert capsule.kind == "capsule" and capsule.radius == 0.04
    a, b = capsule.core_points()
    np.testing.assert_allclose(np.linalg.norm(b - a), 0.3, atol=1e-12)
    np.testing.assert_allclose(
        capsule.rotation[:, 2], [0.0, -math.sin(0.5), math.cos(0.5)], atol=1e-12
    )
    np.testing.assert_array_equal(capsule.half_extents, np.zeros(3))

    plane = solid_of_message(
        sent(
            tmp_path,
            "--id",
            "3",
            "--position",
            "0,0,0.02",
            "--shape",
            "plane",
            "--normal",
            "0,-3,4",
        )
    )
    assert plane.kind == "plane"
    np.testing.assert_allclose(plane.normal, [0.0, -0.6, 0.8], atol=1e-15)
    np.testing.assert_array_equal(plane.rotation, np.eye(3))

    sphere_entry = sent(tmp_path, "--id", "4", "--position", "0.5,0,0.4", "--radius", "0.1")
    sphere = solid_of_message(sphere_entry)
    assert sphere.kind == "sphere" and sphere.radius == 0.1
    assert list(sphere_entry.orientation) == [0.0] * 4
    assert shape_name(sphere_entry.shape) == "sphere"
    assert shape_name(9) == "9"
