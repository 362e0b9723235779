# SPDX-License-Identifier: BSD-3-Clause
"""Tests of tools/plot (the launcher of dmpfield_tools.plot), one ctest test per test function
(tests/plot/tests.cmake):

  test_rollout: dmp-rollout CSVs (2-D with a point obstacle, 6-DOF with a sphere) into PNGs; the
                clearances tools/plot computes equal dmp-rollout's --json ones, and a block-style
                obstacles list gives the same plot summary as the flow-style file;
  test_log:     a synthetic LCM log (PLANNER_STATE + IIWA_STATUS written with lcm.EventLog) into a
                PNG, with the summary's duration, clearance, velocity ratio, contacts and timing;
  test_errors:  a missing or malformed CSV, a missing or non-LCM log, a bad mode: exit 2, one line;
  test_shapes:  one obstacle of each shape (tests/plot/shape_obstacles.py) in a config and in a
                synthetic log: the rollout's and the log's top, side and 3-D outlines lie on
                each solid (the box's rotated rectangle and edges are its corners,
                the capsule's points at its radius from its axis, the plane's trace and square in
                the plane), the rollout's clearance to the box, standing and moving at
                0.05 m/s, equals a brute-force sampling of its surface; a log with OBSTACLES
                only draws those (not a refused entry); bad shape keys exit 2 naming the file,
                key, value and expectation.

Environment (tests/plot/tests.cmake): DMPFIELD_ROOT the repository, DMPFIELD_BIN the build's bin/
(dmp-rollout), DMPFIELD_BUILD the build (python/ holds the LCM types). Skipped when the
repository's .venv is missing.
"""

import json
import os
import re
import struct
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("DMPFIELD_ROOT") or Path(__file__).resolve().parents[2])
PLOT = ROOT / "tools" / "plot"
PYTHON = ROOT / ".venv" / "bin" / "python"

pytestmark = pytest.mark.skipif(
    not PYTHON.is_file(), reason=f"{PYTHON} is missing (tools/setup creates the .venv)"
)


def plot(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(PLOT), *map(str, args)], capture_output=True, text=True, check=False, timeout=120
    )


def check_png(path: Path) -> None:
    """A PNG (signature, IHDR first) of at least 1000 x 600 pixels and more than 20 kB."""
    assert path.is_file(), f"{path} was not written"
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    assert data[12:16] == b"IHDR", f"{path}: no IHDR chunk first"
    width, height = struct.unpack(">II", data[16:24])
    assert width >= 1000 and height >= 600, f"{path}: {width} x {height} pixels"
    assert len(data) > 20000, f"{path}: {len(data)} bytes, expected more than 20000"


def expect_error(*args: str | Path) -> str:
    """Exit code 2 and exactly one line on stderr starting with "plot: "; returns that line."""
    run = plot(*args)
    assert run.returncode == 2, f"{args}: exit code {run.returncode}, expected 2: {run.stderr}"
    lines = run.stderr.splitlines()
    assert len(lines) == 1, f"{args}: stderr is not one line: {run.stderr}"
    assert lines[0].startswith("plot: "), f"{args}: stderr: {run.stderr}"
    return lines[0]


def summary_number(pattern: str, text: str) -> float:
    found = re.search(pattern, text)
    assert found, f"no match for {pattern!r} in:\n{text}"
    return float(found.group(1))


def rollout_case(name: str, work: Path) -> str:
    """dmp-rollout on config/NAME.yaml, tools/plot rollout --config on its CSV; the clearances
    and deviation tools/plot prints equal dmp-rollout's --json ones. Returns tools/plot's output.
    """
    config = ROOT / "config" / f"{name}.yaml"
    csv = work / f"{name}.csv"
    rollout = subprocess.run(
        [str(Path(os.environ["DMPFIELD_BIN"]) / "dmp-rollout"), str(config)]
        + ["--csv", str(csv), "--json"],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    summary = json.loads(rollout.stdout.splitlines()[-1])
    run = plot("rollout", csv, "--config", config, "--out", work / f"{name}.png")
    assert run.returncode == 0, run.stderr
    print(run.stdout)
    check_png(work / f"{name}.png")
    pairs = [
        (r"min clearance ([-0-9.e]+) at", "min_clearance"),
        (r"\(demonstration ([-0-9.e]+)\)", "demo_min_clearance"),
        (r"max \|y - y_demo\| ([-0-9.e]+) at", "max_deviation_from_demo"),
    ]
    for pattern, key in pairs:
        assert summary_number(pattern, run.stdout) == pytest.approx(summary[key], abs=1e-3), key
    return run.stdout


@pytest.mark.skipif("DMPFIELD_BIN" not in os.environ, reason="DMPFIELD_BIN names no build")
def test_rollout(tmp_path: Path) -> None:
    on_path = rollout_case("seed_2d_obstacle_on_path", tmp_path)
    six_dof = rollout_case("seed_6dof_obstacle", tmp_path)
    assert "max angle to demo" in six_dof
    block = tmp_path / "block.yaml"
    block.write_text(
        "# The obstacle of config/seed_2d_obstacle_on_path.yaml as a block map.\n"
        "obstacles:\n"
        "  - position: [-0.5,\n"
        "               0]   # a flow list over two lines\n"
        "    radius: 0.0\n"
        "    field: dynamic\n"
        "rollout: {dt: 0.001}\n",
        encoding="utf-8",
    )
    csv = tmp_path / "seed_2d_obstacle_on_path.csv"
    run = plot("rollout", csv, "--config", block, "--out", tmp_path / "block.png")
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[0] == on_path.splitlines()[0], "block-style obstacles"
    check_png(tmp_path / "block.png")


def write_synthetic_log(path: Path) -> None:
    """200 ticks of 1 ms from utime 1 s: joint 4 at half its limit at tick 100, the planner's
    clearance 0.05 m at tick 120, the simulator's flange clearance +inf (no obstacle) for 10
    ticks then 0.04 m at tick 130, the arm's always +inf, contacts in ticks 150..152, tracking
    2 mm; the planner holding in ticks 180..189."""
    import lcm

    from dmpfield_tools.messages import lcm_types

    types = lcm_types()
    log = lcm.EventLog(str(path), "w", overwrite=True)
    contacts_total = 0
    for k in range(200):
        utime = 1_000_000 + 1000 * k
        status = types.iiwa_status_t()
        status.utime = utime
        status.num_joints = 7
        status.joint_position_measured = [0.0] * 7
        joint_4 = -0.6545 * (1 - abs(k - 100) / 100)  # rad/s, limit 1.309
        status.joint_velocity_estimated = [0.0, 0.0, 0.0, joint_4, 0.0, 0.0, 0.1]
        status.joint_velocity_commanded = [0.0] * 7
        status.joint_torque_measured = [0.0] * 7
        status.num_contacts = 1 if 150 <= k < 153 else 0
        contacts_total += status.num_contacts
        status.contacts_total = contacts_total
        status.num_obstacles = 1
        status.sim_time = 1.0 + 0.001 * k
        status.flange_clearance = float("inf") if k < 10 else 0.04 + 0.002 * abs(k - 130)
        status.arm_clearance = float("inf")
        state = types.planner_state_t()
        state.utime = utime
        planner_state_t = types.planner_state_t
        state.state = planner_state_t.APPROACHING if k < 20 else planner_state_t.RUNNING
        if 180 <= k < 190:
            state.state = planner_state_t.HOLDING
        state.desired_position = [0.001 * k, 0.0, 0.5]
        state.desired_orientation = [1.0, 0.0, 0.0, 0.0]
        state.measured_position = [0.001 * k, 0.002, 0.5]
        state.measured_orientation = [1.0, 0.0, 0.0, 0.0]
        state.min_clearance = 0.05 + 0.001 * abs(k - 120)
        state.goal_position_error = 0.2 * (1 - k / 200)
        state.goal_orientation_error = 0.1 * (1 - k / 200)
        state.num_obstacles = 1
        state.tick_compute_us = 105.0 if k == 50 else 5.0
        state.commands_sent = k
        log.write_event(utime, "IIWA_STATUS", status.encode())
        log.write_event(utime, "PLANNER_STATE", state.encode())
    log.close()


def test_log(tmp_path: Path) -> None:
    log = tmp_path / "synthetic.lcmlog"
    write_synthetic_log(log)
    run = plot("log", log, "--out", tmp_path / "synthetic.png")
    assert run.returncode == 0, run.stderr
    print(run.stdout)
    check_png(tmp_path / "synthetic.png")
    for line in [
        "400 events (IIWA_STATUS 200, PLANNER_STATE 200)",
        "duration: 0.199 s",
        "approaching from 0.000 s, running from 0.020 s, holding from 0.180 s, "
        "running from 0.190 s",
        "planner flange 0.0500 m at 0.12 s",
        "sim flange 0.0400 m at 0.13 s",
        "sim arm no obstacle",
        "max velocity ratio |qd_i|/limit_i: 0.500 (joint 4 at 0.10 s)",
        "max tracking error |p_desired - p_measured| 2 mm",
        "contacts: 3 statuses with contacts (contacts_total 3)",
        "max 105.0 us",
    ]:
        assert line in run.stdout, f"expected {line!r} in the output:\n{run.stdout}"
    # The limits are the URDF's: with joint 4's halved, the same speeds reach it.
    urdf = (ROOT / "config" / "robots" / "iiwa14.urdf").read_text(encoding="utf-8")
    slow_text = re.sub(r'velocity="1\.309[0-9]*"', 'velocity="0.6545"', urdf)
    assert 'velocity="0.6545"' in slow_text, "slow.urdf: joint 4's limit not replaced"
    slow = tmp_path / "slow.urdf"
    slow.write_text(slow_text, encoding="utf-8")
    run = plot("log", log, "--urdf", slow, "--out", tmp_path / "slow.png")
    assert run.returncode == 0, run.stderr
    assert "max velocity ratio |qd_i|/limit_i: 1.000 (joint 4 at 0.10 s)" in run.stdout
    expect_error("log", log, "--urdf", tmp_path / "missing.urdf")


def test_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text("t,y1,y2\n0,1,2\n0.001,1,x\n", encoding="utf-8")
    text_log = tmp_path / "text.lcmlog"
    text_log.write_text("not a log\n", encoding="utf-8")
    expect_error("rollout", tmp_path / "missing.csv")
    assert "bad.csv:3: y2 = 'x'" in expect_error("rollout", bad), "no file:line"
    good = tmp_path / "good.csv"
    good.write_text("t,y1,y2\n0,0,0\n0.1,1,1\n", encoding="utf-8")
    expect_error("rollout", good, "--config", tmp_path / "missing.yaml")
    three = tmp_path / "three.yaml"
    three.write_text("obstacles:\n  - {position: [1, 2, 3]}\n", encoding="utf-8")
    expect_error("rollout", good, "--config", three)
    expect_error("log", tmp_path / "missing.lcmlog")
    expect_error("log", text_log)
    expect_error("draw", bad)
    expect_error()
    run = plot("--help")
    assert run.returncode == 0
    assert "tools/plot rollout CSV [--config YAML] [--out PNG]" in run.stdout
    assert "tools/plot log LCMLOG [--out PNG]" in run.stdout
    assert "tools/plot sweep JSON [--out PNG]" in run.stdout
    assert not (tmp_path / "bad.png").exists(), "a PNG was written for a bad CSV"


def test_sweep(tmp_path: Path) -> None:
    """dmp-bench --sweep's JSON line into a PNG: every curve drawn beside the code it replaced,
    the rows' values on the lines; a malformed sweep exits 2 with one line."""
    from dmpfield_tools.plot.sweep import read_sweep, sweep_figure

    def dmp_rows(xs: list[int]) -> list[list]:
        return [[x, 0.1 + 1e-3 * x, 0.5 * x, 0.6 * x, None if x > 1000 else x, 0.2 * x] for x in xs]

    data = {
        "columns": ["x", "step_us", "fit_ms", "learn_ms", "dense_fit_ms", "dense_step_us"],
        "N": dmp_rows([10, 100, 1000, 2000]),
        "dimensions": dmp_rows([1, 7, 30]),
        "samples": dmp_rows([1001, 10001]),
        "obstacles": [[0, 1.2, 1.5], [16, 8.1, 20.5], [64, 14.7, 41.0]],
    }
    sweep = tmp_path / "sweep.json"
    sweep.write_text("dmp-bench: a table line\n" + json.dumps(data) + "\n", encoding="utf-8")
    out = tmp_path / "sweep.png"
    run = plot("sweep", sweep, "--out", out)
    assert run.returncode == 0, run.stderr
    assert "curves: N 4, dimensions 3, samples 2, obstacles 3 points" in run.stdout
    check_png(out)
    figure = sweep_figure(read_sweep(sweep))
    axes = figure.axes
    assert len(axes) == 8  # 4 columns, the tick's lower panel empty
    top_n, top_tick = axes[0], axes[3]
    labels = [line.get_label() for line in top_n.get_lines()]
    assert labels == ["step", "step, all N activations (before)"]
    assert list(top_n.get_lines()[1].get_ydata()) == [2.0, 20.0, 200.0, 400.0]
    bottom_n = axes[4]
    assert [line.get_label() for line in bottom_n.get_lines()] == [
        "fit, banded",
        "learning (fit + targets)",
        "fit, dense LDL^T (before)",
    ]
    assert list(bottom_n.get_lines()[2].get_xdata()) == [10, 100, 1000]  # null left out
    assert [line.get_label() for line in top_tick.get_lines()] == [
        "tick",
        "reference path (before)",
    ]
    assert list(top_tick.get_lines()[1].get_ydata()) == [1.5, 20.5, 41.0]
    broken = tmp_path / "broken.json"
    broken.write_text('{"N": [[10, 0.1, 0.5]]}\n', encoding="utf-8")
    assert "N[0]" in expect_error("sweep", broken)
    empty = tmp_path / "empty.json"
    empty.write_text('{"columns": []}\n', encoding="utf-8")
    assert "no curve" in expect_error("sweep", empty)
    text = tmp_path / "text.json"
    text.write_text("not json\n", encoding="utf-8")
    expect_error("sweep", text)
    expect_error("sweep", tmp_path / "missing.json")
    assert not (tmp_path / "broken.png").exists(), "a PNG was written for a bad sweep"


def segment_distance(points: object, a: object, b: object) -> object:
    """(n,) distance of each point to the segment [a, b] (any dimension)."""
    import numpy as np

    points, a, b = np.atleast_2d(points), np.asarray(a), np.asarray(b)
    s = np.clip((points - a) @ (b - a) / max(float((b - a) @ (b - a)), 1e-300), 0.0, 1.0)
    return np.linalg.norm(points - (a + s[:, None] * (b - a)), axis=1)


def same_points(a: object, b: object, tolerance: float = 1e-9) -> bool:
    """The two point sets are equal (each point of one within tolerance of one of the other)."""
    import numpy as np

    a, b = np.unique(np.round(a, 9), axis=0), np.unique(np.round(b, 9), axis=0)
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return bool(d.min(axis=1).max() < tolerance and d.min(axis=0).max() < tolerance)


def artists(ax: object, gid: str) -> list:
    return [
        a for a in list(ax.lines) + list(ax.patches) + list(ax.collections) if a.get_gid() == gid
    ]


def check_wireframes(ax: object, sphere_centre: list) -> None:
    """The 3-D artists of the four obstacles of shape_obstacles on `ax` lie on their solids."""
    import numpy as np
    import shape_obstacles as shapes

    def points(gid: str) -> object:
        found = artists(ax, gid)
        assert found, f"no artist {gid!r}"
        chunks = []
        for artist in found:
            if hasattr(artist, "get_data_3d"):
                chunks.append(np.column_stack(artist.get_data_3d()))
            else:  # plot_wireframe's Line3DCollection
                chunks += [np.asarray(segment) for segment in artist._segments3d]
        return np.vstack(chunks)

    ball = points("obstacle 1")
    distance = np.linalg.norm(ball - sphere_centre, axis=1)
    assert distance == pytest.approx(shapes.SPHERE["radius"], abs=1e-9), "the sphere's wireframe"
    box = points("obstacle 2")
    assert same_points(box, shapes.box_corners()), "the box's edges do not join its corners"
    capsule = points("obstacle 3")
    centre, axis = np.array(shapes.CAPSULE["position"]), shapes.capsule_axis()
    h = shapes.CAPSULE["half_length"]
    distance = segment_distance(capsule, centre - h * axis, centre + h * axis)
    assert distance == pytest.approx(shapes.CAPSULE["radius"], abs=1e-9), "the capsule's points"
    plane = points("obstacle 4")
    heights = plane @ np.array(shapes.PLANE["normal"]) - shapes.PLANE["radius"]
    # The square (and the normal's tick, up to 0.1 m above it) in the plane moved by its radius.
    assert np.sum(np.abs(heights) < 1e-12) >= 4 and heights.min() > -1e-12, "the plane's square"


def check_views(top: object, side: object, sphere_centre: list) -> None:
    """The top (x-y) and side (x-z) views' outlines of the four obstacles of shape_obstacles."""
    import numpy as np
    import shape_obstacles as shapes

    for ax, axes in ((top, [0, 1]), (side, [0, 2])):
        (ball,) = artists(ax, "obstacle 1")
        distance = np.linalg.norm(ball.get_xy() - np.array(sphere_centre)[axes], axis=1)
        assert distance == pytest.approx(shapes.SPHERE["radius"], abs=1e-9), "the sphere"
        (capsule,) = artists(ax, "obstacle 3")
        centre, axis = np.array(shapes.CAPSULE["position"]), shapes.capsule_axis()
        ends = [(centre + s * shapes.CAPSULE["half_length"] * axis)[axes] for s in (-1, 1)]
        distance = segment_distance(capsule.get_xy(), *ends)
        assert distance == pytest.approx(shapes.CAPSULE["radius"], abs=1e-9), "the capsule"
    (box,) = artists(top, "obstacle 2")
    rectangle = box.get_xy()[:-1]  # closed: the first vertex repeated
    assert len(rectangle) == 4, f"the box's outline in x-y has {len(rectangle)} corners"
    assert same_points(rectangle, shapes.box_corners()[:, :2]), "not the rotated rectangle"
    print(f"the box's rectangle in x-y: {np.round(rectangle, 4).tolist()}")
    (box,) = artists(side, "obstacle 2")
    assert same_points(box.get_xy()[:-1], _hull_x_z(shapes.box_corners())), "the box in x-z"
    (trace,) = artists(side, "obstacle 4")
    z = shapes.PLANE["position"][2] + shapes.PLANE["radius"]
    assert trace.get_ydata() == pytest.approx([z, z]), "the table's trace in x-z is not z = 0.01"
    (mark,) = artists(top, "obstacle 4")
    assert "parallel" in mark.get_label(), "the table is parallel to the top view"


def test_shapes(tmp_path: Path) -> None:
    import numpy as np

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import shape_obstacles as shapes

    from dmpfield_tools.plot.config_obstacles import read_config_obstacles
    from dmpfield_tools.plot.lcm_log import lcm_log_figure, read_lcm_log
    from dmpfield_tools.plot.rollout import read_rollout_csv, rollout_figure

    config = tmp_path / "shapes.yaml"
    config.write_text(shapes.config_text(), encoding="utf-8")
    # A straight path along x at y = 0, z = 0.35: the box (y from 0.157 m) is the nearest.
    csv = tmp_path / "line.csv"
    xs = np.linspace(0.3, 0.8, 201)
    rows = [f"{0.01 * k:.2f},{float(x)!r},0,0.35" for k, x in enumerate(xs)]
    csv.write_text("t,y1,y2,y3\n" + "\n".join(rows) + "\n", encoding="utf-8")
    run = plot("rollout", csv, "--config", config, "--out", tmp_path / "line.png")
    assert run.returncode == 0, run.stderr
    print(run.stdout)
    check_png(tmp_path / "line.png")
    # The box's surface sampled every 1 mm: the nearest sample to the path.
    half = np.array(shapes.BOX["half_extents"])
    grids = [np.linspace(-h, h, int(round(2 * h / 0.001)) + 1) for h in half]
    faces = []
    for axis in range(3):
        others = [grids[k] for k in range(3) if k != axis]
        a, b = np.meshgrid(*others, indexing="ij")
        for sign in (-1, 1):
            face = np.zeros((a.size, 3))
            face[:, axis] = sign * half[axis]
            face[:, [k for k in range(3) if k != axis]] = np.column_stack([a.ravel(), b.ravel()])
            faces.append(face)
    surface = np.vstack(faces) @ shapes.box_rotation().T + np.array(shapes.BOX["position"])
    path = np.column_stack([xs, np.zeros_like(xs), np.full_like(xs, 0.35)])
    sampled = min(np.linalg.norm(surface - p, axis=1).min() for p in path)
    printed = summary_number(r"min clearance ([-0-9.e]+) at", run.stdout)
    print(f"clearance to the box: tools/plot {printed:.5f} m, sampled surface {sampled:.5f} m")
    assert sampled - 0.001 <= printed <= sampled + 1e-9, "the clearance is not the box's"
    # The same box moving at 0.05 m/s along -y toward the path, whole: the clearance is to where
    # it is at each row's time.
    moving = tmp_path / "moving.yaml"
    b = shapes.BOX
    moving.write_text(
        f"obstacles:\n  - {{shape: box, position: {b['position']}, velocity: [0, -0.05, 0],"
        f" half_extents: {b['half_extents']}, rpy: [0, 0, {float(b['yaw'])!r}]}}\n",
        encoding="utf-8",
    )
    run = plot("rollout", csv, "--config", moving, "--out", tmp_path / "moving.png")
    assert run.returncode == 0, run.stderr
    times = 0.01 * np.arange(len(xs))
    sampled = min(
        np.linalg.norm(surface + [0.0, -0.05 * t, 0.0] - p, axis=1).min()
        for t, p in zip(times, path, strict=True)
    )
    printed = summary_number(r"min clearance ([-0-9.e]+) at", run.stdout)
    print(f"clearance to the moving box: tools/plot {printed:.5f} m, sampled {sampled:.5f} m")
    assert sampled - 0.001 <= printed <= sampled + 1e-9, "the clearance is not the moving box's"

    obstacles = read_config_obstacles(config)
    assert [o.solid.kind for o in obstacles] == ["sphere", "box", "capsule", "plane"]
    fig, _ = rollout_figure(read_rollout_csv(csv), obstacles)
    three_d = [ax for ax in fig.axes if ax.name == "3d"]
    assert len(three_d) == 1, "no 3-D path panel"
    check_wireframes(three_d[0], shapes.SPHERE["position"])
    panels = {ax.get_title(): ax for ax in fig.axes}
    check_views(panels["Top view (x-y)"], panels["Side view (x-z)"], shapes.SPHERE["position"])

    # The log: its top, side and 3-D views.
    log = tmp_path / "shapes.lcmlog"
    shapes.write_shapes_log(log)
    run = plot("log", log, "--out", tmp_path / "shapes.png")
    assert run.returncode == 0, run.stderr
    assert "obstacles: 4 (1 box, 1 capsule, 1 plane, 1 sphere) from PLANNER_OBSTACLES" in run.stdout
    check_png(tmp_path / "shapes.png")
    fig = lcm_log_figure(read_lcm_log(log, ROOT / "config" / "robots" / "iiwa14.urdf"))
    panels = {ax.get_title(): ax for ax in fig.axes}
    top, side = panels["Top view (x-y)"], panels["Side view (x-z)"]
    sphere_end = [0.5, -0.3 + shapes.SPHERE_TRAVEL, 0.4]  # the last message's
    check_wireframes(panels["Workspace in 3-D"], sphere_end)
    check_views(top, side, sphere_end)

    # A log without PLANNER_OBSTACLES: the obstacles sent on OBSTACLES, without an entry the
    # nodes would refuse (a flat box, NaN in a capsule) and a removed one.
    import lcm

    from dmpfield_tools.messages import lcm_types

    types = lcm_types()
    sent = tmp_path / "sent.lcmlog"
    source, target = lcm.EventLog(str(log), "r"), lcm.EventLog(str(sent), "w", overwrite=True)
    for event in source:
        channel = "OBSTACLES" if event.channel == "PLANNER_OBSTACLES" else event.channel
        target.write_event(event.timestamp, channel, event.data)
    message = types.obstacles_t()
    message.obstacles = shapes.entries(types, 9)[1:3]
    message.obstacles[0].id, message.obstacles[0].half_extents = 7, [0.1, 0.0, 0.1]
    message.obstacles[1].id, message.obstacles[1].half_length = 8, float("nan")
    gone = types.obstacle_t()
    gone.id, gone.action = 9, types.obstacle_t.REMOVE
    message.obstacles.append(gone)
    message.num_obstacles = len(message.obstacles)
    target.write_event(2_000_000, "OBSTACLES", message.encode())
    source.close()
    target.close()
    run = plot("log", sent, "--out", tmp_path / "sent.png")
    assert run.returncode == 0, run.stderr
    assert "obstacles: 4 (1 box, 1 capsule, 1 plane, 1 sphere) from OBSTACLES" in run.stdout
    data = read_lcm_log(sent, ROOT / "config" / "robots" / "iiwa14.urdf")
    assert [o.id for o in data.obstacles] == [1, 2, 3, 4], "the refused entries are drawn"
    panels = {ax.get_title(): ax for ax in lcm_log_figure(data).axes}
    check_views(panels["Top view (x-y)"], panels["Side view (x-z)"], sphere_end)

    # Bad shape keys: exit 2 naming the file, the key, the value and the expectation.
    good = tmp_path / "good.csv"
    good.write_text("t,y1,y2,y3\n0,0,0,0\n0.1,1,1,1\n", encoding="utf-8")
    box = "shape: box, position: [1, 2, 3], half_extents: [0.1, 0.1, 0.1]"
    for entry, expected in [
        ("{shape: cube, position: [1, 2, 3]}", "obstacles[0].shape = cube: expected one of"),
        ("{shape: box, position: [1, 2, 3]}", "obstacles[0].half_extents: missing (expected"),
        (
            "{shape: box, position: [1, 2, 3], half_extents: [0.1, -0.2, 0.1]}",
            "obstacles[0].half_extents = [0.1, -0.2, 0.1]: expected 3 numbers [a, b, c], each > 0",
        ),
        ("{" + box + ", rpy: [0, 1]}", "obstacles[0].rpy = [0.0, 1.0]: expected 3 numbers"),
        ("{" + box + ", normal: [0, 0, 1]}", "obstacles[0].normal = [0, 0, 1]: expected only"),
        (
            "{shape: box, position: [1, 2], half_extents: [0.1, 0.1, 0.1]}",
            "obstacles[0].position = [1.0, 2.0]: expected 3 numbers (x, y, z) with shape: box",
        ),
        (
            "{shape: capsule, position: [1, 2, 3], half_length: 0.2}",
            "obstacles[0].radius = 0.0: expected a number > 0 with shape: capsule",
        ),
        (
            "{shape: capsule, position: [1, 2, 3], radius: 0.1, half_length: -1}",
            "obstacles[0].half_length = -1: expected a number >= 0",
        ),
        (
            "{shape: plane, position: [0, 0, 0], normal: [0, 0, 0]}",
            "obstacles[0].normal = [0.0, 0.0, 0.0]: expected 3 numbers [nx, ny, nz], not all 0",
        ),
        ("{shape: plane, position: [0, 0, 0]}", "obstacles[0].normal: missing"),
        (
            "{position: [0, 0, 0], half_length: 0.1}",
            "obstacles[0].half_length = 0.1: expected only with shape: capsule",
        ),
    ]:
        bad = tmp_path / "bad.yaml"
        bad.write_text(f"obstacles:\n  - {entry}\n", encoding="utf-8")
        line = expect_error("rollout", good, "--config", bad)
        assert f"{bad}: {expected}" in line, f"{entry}: {line}"


def _hull_x_z(corners: object) -> object:
    """The corners of the box's outline in x-z: its projected corners that are extreme."""
    import numpy as np

    from dmpfield_tools.plot.shapes import convex_hull

    return convex_hull(np.asarray(corners)[:, [0, 2]])
