# SPDX-License-Identifier: BSD-3-Clause
"""Teaching, the whole path with the real processes (issue 19): tools/teach moves the simulated
arm through joint-space waypoints and records it, dmp-learn learns the recording into a model
file, the planner runs the model with an obstacle the demonstration never saw (tools/launch
--lockstep --isolated), and tools/replay --check re-runs that log to the same commands. Exit
code 77 (skipped) without network namespaces."""

import json
import os
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(os.environ.get("DMPFIELD_ROOT") or Path(__file__).resolve().parents[2])
BIN = Path(os.environ.get("DMPFIELD_BIN") or ROOT / "build" / "bin")
SKIPPED = 77

WAYPOINTS = """# q1..q7 (rad): a reach from the simulator's start pose, through one waypoint
0.3, 0.6, 0.0, -1.0, 0.0, 0.9, 0.2
0.5, 0.7, 0.1, -0.9, 0.1, 1.0, 0.3
"""


def run(*command: str | Path, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(c) for c in command], capture_output=True, text=True, check=False, timeout=timeout
    )


def test_whole_path(tmp_path: Path) -> None:
    waypoints = tmp_path / "waypoints.txt"
    waypoints.write_text(WAYPOINTS)
    demo = tmp_path / "demo.lcm"
    taught = run(
        ROOT / "tools" / "netns-run",
        ROOT / "tools" / "teach",
        "--waypoints",
        waypoints,
        "--log",
        demo,
    )
    if taught.returncode == SKIPPED:
        pytest.skip(taught.stderr.strip())
    assert taught.returncode == 0, taught.stderr[-2000:]
    assert "from the last waypoint" in taught.stderr

    model = tmp_path / "model.json"
    learned = run(BIN / "dmp-learn", demo, "--out", model, "--mode", "pose")
    assert learned.returncode == 0, learned.stderr
    report = json.loads(learned.stdout.strip().splitlines()[-1])
    print("dmp-learn:", report)
    assert report["rmse_m"] < 2e-3 and report["goal_error_m"] < 1e-3

    # A sphere 6 cm beside the taught path's middle, which the demonstration never saw.
    path = np.array(json.loads(model.read_text())["demonstration"]["position"]["value"])
    middle = path[len(path) // 2]
    centre = middle + np.array([0.0, 0.0, 0.06])
    config = tmp_path / "taught.yaml"
    config.write_text(
        f"dmp: {{model: {model}}}\n"
        "obstacles:\n"
        f"  - {{position: [{centre[0]:.6f}, {centre[1]:.6f}, {centre[2]:.6f}], radius: 0.03, "
        "field: modulation}\n"
        "planner:\n"
        "  mode: pose\n"
        f"  urdf: {ROOT / 'config' / 'robots' / 'iiwa14.urdf'}\n"
    )
    log = tmp_path / "run.lcm"
    launched = run(
        ROOT / "tools" / "launch",
        config,
        "--lockstep",
        "--isolated",
        "--log",
        log,
        "--timeout",
        "300",
    )
    if launched.returncode == SKIPPED:
        pytest.skip(launched.stderr.strip())
    summary = json.loads(launched.stdout.strip().splitlines()[-1])
    print("launch:", summary)
    assert launched.returncode == 0, launched.stderr[-2000:]
    assert summary["state"] == "done"
    assert summary["contacts"] == 0
    assert summary["goal_position_error_m"] <= 2e-3
    assert summary["min_clearance_m"] > 0.0

    replayed = run(ROOT / "tools" / "replay", log, "--config", config, "--check")
    print("replay:", replayed.stdout[-500:])
    assert replayed.returncode == 0, replayed.stdout[-2000:] + replayed.stderr[-2000:]


def joint_demo_csv(path: Path) -> None:
    """A 7-joint min-jerk reach (0.5 s rest, 3 s move, 0.5 s rest) at 100 Hz, `type: csv` rows."""
    start = np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0])
    end = np.array([0.6, 0.7, 0.2, -0.9, 0.1, 1.0, 0.3])
    lines = ["t,q1,q2,q3,q4,q5,q6,q7"]
    for k in range(401):
        t = k / 100.0
        u = min(max((t - 0.5) / 3.0, 0.0), 1.0)
        s = u**3 * (10 - 15 * u + 6 * u * u)
        q = start + s * (end - start)
        lines.append(",".join(f"{v:.9f}" for v in [t, *q]))
    path.write_text("\n".join(lines) + "\n")


def colour_pixels(png: Path, rgb: tuple[float, float, float]) -> int:
    """How many pixels of the PNG are within 0.03 of the colour in every channel."""
    import matplotlib.image

    image = matplotlib.image.imread(str(png))[:, :, :3]
    return int(np.sum(np.all(np.abs(image - np.array(rgb)) < 0.03, axis=2)))


@pytest.mark.parametrize("mode", ["pose", "joint"])
def test_learn_plot(tmp_path: Path, mode: str) -> None:
    """dmp-learn --plot: a PNG (signature, IHDR, nonzero size) drawn by tools/plot with the
    rollout's (tab:blue) and the demonstration's (grey 0.35) curves, from the csv beside it whose
    rollout follows the demonstration (the fit's RMSE)."""
    demo = tmp_path / "demo.csv"
    joint_demo_csv(demo)
    figure = tmp_path / "fit.png"
    learned = run(
        BIN / "dmp-learn", demo, "--out", tmp_path / "m.json", "--mode", mode, "--plot", figure
    )
    assert learned.returncode == 0, learned.stderr
    report = json.loads(learned.stdout.strip().splitlines()[-1])
    assert report["plot"] == str(figure)
    data = figure.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", "not a PNG"
    width, height = struct.unpack(">II", data[16:24])
    assert width > 0 and height > 0 and len(data) > 20000, (width, height, len(data))
    # The demonstration's dashed grey curves: the same csv without its demo_ columns, drawn by
    # tools/plot, has fewer grey pixels (legend, axes and text are grey in both).
    with (tmp_path / "fit.csv").open() as csv:
        rows = [line.rstrip("\n").split(",") for line in csv]
    keep = [i for i, name in enumerate(rows[0]) if not name.startswith("demo_")]
    bare = tmp_path / "bare.csv"
    bare.write_text("\n".join(",".join(row[i] for i in keep) for row in rows) + "\n")
    drawn = run(ROOT / "tools" / "plot", "rollout", bare, "--out", tmp_path / "bare.png")
    assert drawn.returncode == 0, drawn.stderr
    rollout_pixels = colour_pixels(figure, (0.122, 0.467, 0.706))
    demo_pixels = colour_pixels(figure, (0.35, 0.35, 0.35))
    bare_demo_pixels = colour_pixels(tmp_path / "bare.png", (0.35, 0.35, 0.35))
    print(
        f"{mode}: {width} x {height}, rollout {rollout_pixels} px, grey {demo_pixels} px "
        f"({bare_demo_pixels} px without the demonstration)"
    )
    assert rollout_pixels > 1000
    assert demo_pixels > bare_demo_pixels + 200
    # The csv it plotted: dmp-rollout's columns, the rollout within the fit of the demonstration.
    with (tmp_path / "fit.csv").open() as csv:
        header = csv.readline().strip().split(",")
    table = np.loadtxt(tmp_path / "fit.csv", delimiter=",", skiprows=1)
    dims = 3 if mode == "pose" else 7
    y = table[:, [header.index(f"y{i}") for i in range(1, dims + 1)]]
    demo_y = table[:, [header.index(f"demo_y{i}") for i in range(1, dims + 1)]]
    samples = report["samples"]
    rmse = np.sqrt(np.mean(np.sum((y[:samples] - demo_y[:samples]) ** 2, axis=1)))
    key = "rmse_m" if mode == "pose" else "rmse_rad"
    assert abs(rmse - report[key]) < 1e-6, (rmse, report[key])
    if mode == "pose":
        assert "qw" in header and "demo_qw" in header


def flange_pose(q: np.ndarray) -> np.ndarray:
    """[x, y, z, qw, qx, qy, qz] of the flange at q, by iiwa-kin fk."""
    done = run(BIN / "iiwa-kin", "fk", "--q", ",".join(f"{v:.12g}" for v in q), "--json")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    return np.array(result["position"] + result["orientation_wxyz"])


def test_pose_waypoints(tmp_path: Path) -> None:
    """tools/teach --waypoints with `pose` lines: each pose goes through IK from the previous
    waypoint's joints (--print-joints shows them) and the flange reaches it; an unreachable pose is
    refused, exit 2, naming the line and the IK's errors."""
    q1 = np.array([0.3, 0.6, 0.0, -1.0, 0.0, 0.9, 0.2])
    q2 = np.array([0.5, 0.7, 0.1, -0.9, 0.1, 1.0, 0.3])
    q3 = np.array([0.6, 0.5, 0.2, -1.1, 0.0, 1.1, 0.1])
    p2, p3 = flange_pose(q2), flange_pose(q3)
    waypoints = tmp_path / "waypoints.txt"
    waypoints.write_text(
        "# a joint waypoint, then two flange poses (m, quaternion w x y z)\n"
        + ", ".join(f"{v}" for v in q1)
        + "\n"
        + "pose "
        + " ".join(f"{v:.12g}" for v in p2)
        + "\npose "
        + " ".join(f"{v:.12g}" for v in p3)
        + "  # the last\n"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT / "tools"))
    done = subprocess.run(
        [str(ROOT / "tools" / "teach"), "--waypoints", str(waypoints), "--print-joints"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
        env=env,
    )
    assert done.returncode == 0, done.stderr
    joints = np.array([[float(v) for v in line.split()] for line in done.stdout.splitlines()])
    assert joints.shape == (3, 7)
    assert np.allclose(joints[0], q1)
    for row, target in zip(joints[1:], (p2, p3), strict=True):
        reached = flange_pose(row)
        position_error = np.linalg.norm(reached[:3] - target[:3])
        angle = 2 * np.arccos(min(1.0, abs(float(reached[3:] @ target[3:]))))
        print(f"pose waypoint: {position_error:.2e} m, {angle:.2e} rad")
        assert position_error < 1e-4 and angle < 1e-3
    # Seeded from the previous waypoint: the IK stays near the joints the poses came from.
    assert np.abs(joints[1] - q2).max() < 0.5 and np.abs(joints[2] - q3).max() < 0.5

    far = tmp_path / "far.txt"
    far.write_text(", ".join(f"{v}" for v in q1) + "\npose 2.5 0 0.4 1 0 0 0\n")
    refused = subprocess.run(
        [str(ROOT / "tools" / "teach"), "--waypoints", str(far), "--print-joints"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
        env=env,
    )
    assert refused.returncode == 2, refused.stdout + refused.stderr
    assert f"{far}:2: unreachable pose" in refused.stderr, refused.stderr
    assert "position error" in refused.stderr


def test_jog(tmp_path: Path) -> None:
    """tools/teach --jog driven by a script on stdin (a pipe): joint 4 one step up, the flange one
    step along +x, then joint 2 down until its limit refuses; `r` prints the joints. The joint step
    moves only joint 4 by speed * limit * step / 1.875; the flange step moves the flange 13.3 mm
    along x (to 5 %) and less than 1 mm across; the refused steps leave joint 2 within its limit
    less the margin; the log holds the motion, every joint below its velocity limit."""
    from dmpfield_tools.arm import load_arm

    log = tmp_path / "jog.lcm"
    script = "# joint 4 up, record\n4 + r\nx + r  # the flange along +x\n2 - - - - - - - r\nq\n"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "tools"))
    done = subprocess.run(
        [str(ROOT / "tools" / "netns-run"), str(ROOT / "tools" / "teach"), "--jog"]
        + ["--log", str(log), "--speed", "1.0", "--jog-step", "0.5", "--hold", "1.0"],
        input=script,
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
        env=env,
    )
    if done.returncode == SKIPPED:
        pytest.skip(done.stderr.strip())
    assert done.returncode == 0, done.stderr[-2000:]
    print(done.stderr[-1500:])
    recorded = np.array(
        [[float(v) for v in line.split(",")] for line in done.stdout.splitlines() if "," in line]
    )
    assert recorded.shape == (3, 7), done.stdout
    arm = load_arm(ROOT / "config" / "robots" / "iiwa14.urdf")
    limits = arm.velocity_limits()
    lower = np.array([j.lower for j in arm.moving_joints()])
    initial = np.array(
        [-1.379052, -0.184313, 0.617667, -1.653402, -1.535101, -0.764581, 1.168875]
    )  # config/sim.yaml's initial_q
    step = limits[3] * 0.5 / 1.875
    moved = recorded[0] - initial
    print(f"joint step: {moved[3]:.6f} rad (expected {step:.6f})")
    assert abs(moved[3] - step) < 1e-6 and np.abs(np.delete(moved, 3)).max() < 1e-9
    before = arm.link_poses(recorded[0])["iiwa_link_ee"][:3, 3]
    after = arm.link_poses(recorded[1])["iiwa_link_ee"][:3, 3]
    shift = after - before
    print(f"flange step: {shift} m (expected [0.01333, 0, 0])")
    assert abs(shift[0] - 0.05 * 0.5 / 1.875) < 0.05 * 0.0133
    assert np.abs(shift[1:]).max() < 1e-3
    assert "jog - refused: joint 2" in done.stderr
    assert recorded[2][1] >= lower[1] + 0.05 - 1e-9
    assert recorded[2][1] < lower[1] + 0.05 + 0.4  # it went down to the limit's margin

    import lcm

    from dmpfield_tools.messages import lcm_types

    types = lcm_types()
    speeds, last = [], None
    for event in lcm.EventLog(str(log), "r"):
        if event.channel == "IIWA_STATUS":
            status = types.iiwa_status_t.decode(event.data)
            speeds.append(np.abs(status.joint_velocity_estimated) / limits)
            last = np.array(status.joint_position_measured)
    assert len(speeds) > 1000
    print(f"largest |qd| / limit: {np.max(speeds):.3f}; end {np.abs(last - recorded[2]).max():.2e}")
    assert np.max(speeds) < 1.0
    assert np.abs(last - recorded[2]).max() < 1e-3


def test_learn_rhythmic(tmp_path: Path) -> None:
    """dmp-learn with a `dmp: {type: rhythmic, period}` configuration: three periods of a circle
    of flange positions (a csv, position mode) learn into a version 2 model of type rhythmic whose
    rollout follows the demonstration (RMSE below 1 mm; the loading and the same rollout as
    learning are tests/config/model_file_test.cpp's)."""
    rows = ["t,x,y,z"]
    for k in range(751):
        t = k / 100
        angle = 2 * np.pi * 0.4 * t
        rows.append(f"{t},{0.56 + 0.12 * np.sin(angle)},{0.12 * np.cos(angle)},0.3")
    demo = tmp_path / "circle.csv"
    demo.write_text("\n".join(rows) + "\n")
    config = tmp_path / "rhythmic.yaml"
    config.write_text("dmp: {type: rhythmic, period: 2.5}\nplanner: {mode: position}\n")
    model = tmp_path / "circle.json"
    learned = run(
        BIN / "dmp-learn", demo, "--out", model, "--mode", "position", "--config", config,
        "--from", "0", "--to", "7.5",
    )  # fmt: skip
    assert learned.returncode == 0, learned.stderr
    report = json.loads(learned.stdout.strip().splitlines()[-1])
    print("dmp-learn:", report)
    assert report["type"] == "rhythmic" and report["period_s"] == 2.5
    assert report["rmse_m"] < 1e-3
    document = json.loads(model.read_text())
    assert document["version"] == 2 and document["type"] == "rhythmic"
    assert document["parameters"] is None and document["position"] is None
    assert np.allclose(document["rhythmic"]["anchor"]["value"], [0.56, 0.0, 0.3], atol=1e-3)
    # Joint mode takes no rhythmic model.
    refused = run(
        BIN / "dmp-learn", demo, "--out", model, "--mode", "joint", "--config", config,
        "--from", "0", "--to", "7.5",
    )  # fmt: skip
    assert refused.returncode == 2 and "rhythmic" in refused.stderr, refused.stderr
